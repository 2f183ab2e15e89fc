"""Fuzz test of the Python API entry points (hypothesis; properties in api_fuzz_properties.py).

The properties run in a child interpreter so that a crash (segfault, abort) fails this test
with the child's signal and traceback instead of killing the whole test run, and a hang
ends at the child's per-example watchdog (faulthandler) or, at the latest, at the overall
timeout here. ORTHOGRASP_FUZZ_EXAMPLES scales the example counts (default 100: about 860
examples over the six properties).
"""
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).parent
MIN_TOTAL = 500


def test_api_entry_points_survive_fuzzing():
    examples = int(os.environ.get("ORTHOGRASP_FUZZ_EXAMPLES", "100"))
    env = dict(os.environ, ORTHOGRASP_FUZZ_EXAMPLES=str(examples), PYTHONFAULTHANDLER="1")
    try:
        child = subprocess.run([sys.executable, str(HERE / "api_fuzz_properties.py")], cwd=HERE, env=env,
                               capture_output=True, text=True, timeout=900)
    except subprocess.TimeoutExpired as e:
        raise AssertionError(f"API fuzz hung (no result after {e.timeout} s):\n{e.stderr}") from None
    if child.returncode < 0:
        raise AssertionError(f"API fuzz crashed with {signal.Signals(-child.returncode).name}:\n"
                             f"{child.stdout[-4000:]}\n{child.stderr[-8000:]}")
    assert child.returncode == 0, f"API fuzz failed:\n{child.stdout[-4000:]}\n{child.stderr[-8000:]}"
    summary = json.loads(child.stdout.strip().splitlines()[-1])
    print("API fuzz:", summary)  # shown with -s; the counts go into docs/reliability.md
    assert all(n > 0 for n in summary["examples"].values())
    if examples >= 100:
        assert summary["total"] >= MIN_TOTAL, summary
