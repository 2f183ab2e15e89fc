"""Resource limits of the concept loader, each with an error naming the file and field.

A concept file is untrusted input: it must not exhaust memory or time before the
loader can say what is wrong with it. Every limit is written here once and documented
in docs/limits.md:

* the file: at most :data:`MAX_FILE_BYTES`, and a regular file (not a device or pipe);
  a solved case's JSON (``show --result``) at most :data:`MAX_RESULT_BYTES`;
* its structure: nesting depth, entries per table, items per list, string length;
* numbers: finite values within ±:data:`MAX_MAGNITUDE` (squares of such values stay
  finite in double precision, so derived quantities such as bore² cannot overflow);
* physical quantities: each field's value in SI within ±:data:`MAX_SI` of its kind
  (a 1e99 mm circle or a 1e90 MPa cylinder is refused: products of such values, the
  energies and forces, would overflow to inf), and a contact exponent at most
  :data:`MAX_CONTACT_EXPONENT`;
* expressions (see :mod:`.expressions`): length, operations and magnitude;
* the static multistart: grid points examined and starts kept.
"""
from __future__ import annotations

import math
import os
import stat
import tomllib
from pathlib import Path
from typing import Any, Callable

__all__ = ["MAX_FILE_BYTES", "MAX_NESTING", "MAX_TABLE_ENTRIES", "MAX_LIST_ITEMS", "MAX_STRING_LENGTH",
           "MAX_MAGNITUDE", "MAX_EXPRESSION_LENGTH", "MAX_EXPRESSION_OPERATIONS", "MAX_GRID_POINTS",
           "MAX_STARTS", "MAX_RETRIES", "MAX_CASES", "MAX_RESULT_BYTES", "MAX_JOBS", "MAX_SEED", "MAX_EVALUATIONS",
           "MAX_SI", "MAX_CONTACT_EXPONENT", "MAX_BEAM_SEGMENTS", "si_magnitude_problem",
           "MAX_ROM_STATES", "MAX_FRAMES", "MAX_FPS", "MAX_FRAME_PIXELS", "MIN_FRAME_SIZE", "MAX_FORCE_SCALE",
           "MAX_ESCAPE_DIRECTIONS",
           "whole_number", "bounded_number", "read_limited", "parse_toml", "check_structure", "magnitude_problem"]

MAX_FILE_BYTES = 1 << 20          # 1 MiB; the shipped exemplary is ~20 kB
MAX_NESTING = 16                  # tables/lists inside each other; the exemplary needs 5
MAX_TABLE_ENTRIES = 1000          # keys in one table (bodies, points, parameters, ...)
MAX_LIST_ITEMS = 1000             # items in one list (outline points, keep rules, ...)
MAX_STRING_LENGTH = 10_000        # characters in one string (descriptions included)
MAX_MAGNITUDE = 1e100             # |x| of any finite number read or computed
MAX_EXPRESSION_LENGTH = 500       # characters in one expression string
MAX_EXPRESSION_OPERATIONS = 1000  # operations (tree nodes) of one expression; evaluation has no loops
MAX_GRID_POINTS = 10_000          # multistart grid points examined (x values * y values)
MAX_STARTS = 1000                 # multistart starts kept after the keep rules
MAX_RETRIES = 100                 # dynamic.max_retries
MAX_CASES = 1_000_000             # cases of one study ([study] grid x series) or sweep plan
MAX_RESULT_BYTES = 16 << 20       # a solved case's JSON; a study's case files are ~0.1 MB

# The largest |value| in SI of a field of each quantity kind: far beyond any hand or gripper,
# small enough that the kernel's products of them (energies, forces, inertias) stay finite.
MAX_SI = {
    "length": 1e3,                 # m
    "angle": 1e4,                  # rad (about 1600 turns)
    "mass": 1e6,                   # kg
    "inertia": 1e9,                # kg*m^2
    "time": 1e6,                   # s
    "force": 1e9,                  # N
    "pressure": 1e12,              # Pa
    "torsional_stiffness": 1e12,   # N*m/rad
    "torsional_damping": 1e12,     # N*m*s/rad
    "linear_stiffness": 1e15,      # N/m
    "linear_damping": 1e15,        # N*s/m
    "velocity": 1e3,               # m/s
    "energy": 1e12,                # J
    "contact_stiffness": 1e30,     # N/m^n
    "density": 1e6,                # kg/m^3
    "torque": 1e12,                # N*m (a torque actuator)
}
MAX_BEAM_SEGMENTS = 100          # [beams.<name>] segments: links of one pseudo-rigid-body chain
MAX_CONTACT_EXPONENT = 10.0       # n of a contact law: K_c delta^n stays finite for delta <= MAX_SI length

# Numeric options of the commands (each flag also has its API argument; docs/limits.md)
MAX_JOBS = 256                    # --jobs: threads solving cases at once
MAX_SEED = 2**63 - 1              # --seed: numpy's default_rng takes any integer 0..2**63-1 here
MAX_EVALUATIONS = 100_000         # optimize --max-evaluations, per start
MAX_ROM_STATES = 10_000           # rom: states per direction (stroke range / step)
MAX_FRAMES = 3000                 # animate --frames
MAX_FPS = 120                     # animate --fps (at least 1)
MAX_FRAME_PIXELS = 3840 * 2160    # animate --size: width x height (4K UHD)
MIN_FRAME_SIZE = (200, 150)       # animate --size: the smallest frame that still shows the hand
MAX_ESCAPE_DIRECTIONS = 3600      # escape --directions: pull directions round the object
MAX_FORCE_SCALE = 1000.0          # animate --force-scale, mm per N (> 0)

Raise = Callable[[str, str], Exception]  # (field path, reason) -> the error to raise


def read_limited(path: Path, fail: Raise, max_bytes: int = MAX_FILE_BYTES) -> str:
    """The text of a regular file of at most `max_bytes` (MAX_FILE_BYTES), read with that cap
    (a file growing while read cannot get past it; a FIFO or device is refused before it is
    opened, so nothing blocks); ``fail("", reason)`` builds the error."""
    try:
        info = os.stat(path)
    except OSError as exc:
        raise fail("", f"cannot read the file: {exc.strerror}") from None
    except ValueError:  # e.g. a NUL character in the path
        raise fail("", "cannot read the file: not a valid path") from None
    if not stat.S_ISREG(info.st_mode):
        raise fail("", "not a regular file (devices, pipes and directories are not read)")
    if info.st_size > max_bytes:
        raise fail("", f"file of {info.st_size} bytes exceeds the limit of {max_bytes} bytes")
    try:  # opened without blocking and checked again (the path may have changed since the stat)
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as f:
            if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):
                raise fail("", "not a regular file (devices, pipes and directories are not read)")
            data = f.read(max_bytes + 1)
    except OSError as exc:
        raise fail("", f"cannot read the file: {exc.strerror}") from None
    if len(data) > max_bytes:
        raise fail("", f"file exceeds the limit of {max_bytes} bytes")
    return decode(data, fail)


def decode(data: bytes, fail: Raise) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise fail("", "not a UTF-8 text file") from None


def parse_toml(text: str, fail: Raise) -> dict:
    """tomllib.loads with the size limit; nesting beyond the parser's recursion is an error."""
    if len(text) > MAX_FILE_BYTES:  # text given directly (not from a file)
        raise fail("", f"text of {len(text)} characters exceeds the limit of {MAX_FILE_BYTES}")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise fail("", f"malformed TOML: {exc}") from None
    except RecursionError:
        raise fail("", f"nested too deeply (the limit is {MAX_NESTING} levels)") from None
    except ValueError as exc:  # not a TOMLDecodeError: an integer literal of more than 4300 digits
        raise fail("", f"malformed TOML: {exc}") from None


def check_structure(data: Any, fail: Raise) -> None:
    """Depth, table sizes, list lengths, string lengths and integer sizes of parsed TOML data."""
    stack = [(data, "", 0)]
    while stack:
        value, path, depth = stack.pop()
        if depth > MAX_NESTING:
            raise fail(path, f"nested deeper than {MAX_NESTING} levels")
        if isinstance(value, dict):
            if len(value) > MAX_TABLE_ENTRIES:
                raise fail(path, f"table of {len(value)} entries exceeds the limit of {MAX_TABLE_ENTRIES}")
            for key, item in value.items():
                if len(key) > MAX_STRING_LENGTH:
                    raise fail(path, f"key of {len(key)} characters exceeds the limit of {MAX_STRING_LENGTH}")
                stack.append((item, f"{path}.{key}" if path else key, depth + 1))
        elif isinstance(value, list):
            if len(value) > MAX_LIST_ITEMS:
                raise fail(path, f"list of {len(value)} items exceeds the limit of {MAX_LIST_ITEMS}")
            stack.extend((item, f"{path}[{i}]", depth + 1) for i, item in enumerate(value))
        elif isinstance(value, str) and len(value) > MAX_STRING_LENGTH:
            raise fail(path, f"string of {len(value)} characters exceeds the limit of {MAX_STRING_LENGTH}")
        elif isinstance(value, int) and not isinstance(value, bool) and magnitude_problem(value):
            raise fail(path, magnitude_problem(value))  # TOML integers have no size limit in tomllib


def magnitude_problem(x: float) -> str:
    """Why the number x is not acceptable ('' when it is): NaN, or finite beyond
    ±MAX_MAGNITUDE. Infinities pass (fields that must be finite say so themselves).
    Integers of any size are compared exactly (no conversion that could overflow)."""
    if type(x) is float and -MAX_MAGNITUDE <= x <= MAX_MAGNITUDE:  # the common case (NaN fails it)
        return ""
    if isinstance(x, int):
        if abs(x) > MAX_MAGNITUDE:
            return f"magnitude about 1e{int(abs(x).bit_length() * 0.30103)} exceeds the limit of {MAX_MAGNITUDE:g}"
        return ""
    if math.isnan(x):
        return "is NaN"
    if math.isfinite(x) and abs(x) > MAX_MAGNITUDE:
        return f"magnitude {x:.3g} exceeds the limit of {MAX_MAGNITUDE:g}"
    return ""


def si_magnitude_problem(x: float, kind: str, si_unit: str) -> str:
    """Why the SI value x of quantity `kind` is out of its physical bound ('' when it is
    within ±MAX_SI[kind], or the kind has no bound, or x is an infinite open bound)."""
    bound = MAX_SI.get(kind)
    if bound is None or not math.isfinite(x) or abs(x) <= bound:
        return ""
    return f"{x:.3g} {si_unit} is beyond the bound of ±{bound:g} {si_unit} for a {kind.replace('_', ' ')}"


def whole_number(value: Any, name: str, lo: int, hi: int) -> int:
    """`value` as an int in lo..hi, or a ValueError naming `name` (a flag or field): a bool,
    a fraction (1.7) or a non-finite number is not a whole number."""
    ok = isinstance(value, int) and not isinstance(value, bool)
    if isinstance(value, float) and math.isfinite(value) and value == int(value):
        ok, value = True, int(value)
    if not ok:
        raise ValueError(f"{name}: expected a whole number in {lo}..{hi}, got {value!r}")
    if not lo <= value <= hi:
        raise ValueError(f"{name}: {value} is outside {lo}..{hi}")
    return int(value)


def bounded_number(value: Any, name: str, lo: float, hi: float, *, lo_open: bool = False) -> float:
    """`value` as a finite float in [lo, hi] ((lo, hi] with lo_open), or a ValueError naming `name`."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        raise ValueError(f"{name}: expected a finite number, got {value!r}")
    x = float(value)
    if not ((lo < x) if lo_open else (lo <= x)) or not x <= hi:
        raise ValueError(f"{name}: {x:g} is outside {'(' if lo_open else '['}{lo:g}, {hi:g}]")
    return x
