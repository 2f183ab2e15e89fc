"""A hang guard for tests: a block that runs longer than a generous limit fails.

It is not a timing assertion (no test depends on how fast it runs): it turns a hang
into a failure instead of a stuck test run. Main thread only (SIGALRM)."""
import contextlib
import signal


class Hang(AssertionError):
    """The guarded block did not finish within its limit."""


@contextlib.contextmanager
def no_hang(seconds: float, what: str = "the block"):
    def on_alarm(signum, frame):
        raise Hang(f"{what} did not finish within {seconds} s (a hang)")

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
