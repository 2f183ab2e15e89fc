"""Fuzz test of the concept loader and model builder (hypothesis).

Each example takes a shipped concept and applies one to three structural mutations:
delete, duplicate, retype or rename keys and tables, swap references (a string value
replaced by another string of the file), extreme numbers (±1e308, denormals, ±inf,
NaN, huge integers), long strings, deep nesting, mangled expressions, or line edits of
the TOML text, sometimes with parameter overrides (as `--set` gives them). It then loads
the concept and builds both model kinds (no solving).

Every example must end in one of two ways, within a time limit:
* loaded and built, or
* a clean ConceptError (GeometryError included) or ModelError; any other exception,
  a hang or the death of the interpreter is a failure.
Mutations that cannot change the meaning (a number written as an expression, tables
reordered) must load and resolve to exactly the unmutated concept.

The examples run in a child interpreter so that a crash (a signal) is reported as a
failure with the input that caused it instead of ending the test run. The default run
tries ORTHOGRASP_FUZZ_EXAMPLES = 500 examples.
"""
from __future__ import annotations

import copy
import faulthandler
import json
import math
import os
import subprocess
import sys
import tomllib
from importlib import resources
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import orthograsp as og
from guards import Hang, no_hang
from orthograsp.concepts import ConceptError, MODEL_KINDS, build, load_concept, shipped_concepts
from orthograsp.concepts.expressions import ExpressionError, evaluate
from orthograsp.concepts.schema import concept_from_data

EXAMPLES = int(os.environ.get("ORTHOGRASP_FUZZ_EXAMPLES", "500"))
EXAMPLE_LIMIT_S = 30.0  # per example: a hang guard, generous for a loaded machine
LAST_INPUT = os.environ.get("ORTHOGRASP_FUZZ_LAST_INPUT")  # the child writes each input here first
CLEAN = (ConceptError, og.ModelError)

SHIPPED = {name: resources.files("orthograsp.concepts").joinpath(f"{name}.toml").read_text(encoding="utf-8")
           for name in shipped_concepts()}
PARSED = {name: tomllib.loads(text) for name, text in SHIPPED.items()}
def where(name: str) -> str:
    return f"{name} (mutated)"


RESOLVED = {name: {kind: concept_from_data(copy.deepcopy(data), where(name)).resolve(kind) for kind in MODEL_KINDS}
            for name, data in PARSED.items()}


# ---- navigating the parsed data -------------------------------------------------------------
def locations(data, prefix=()):
    """Every (path of keys/indices) to a value inside data, tables and lists included."""
    out = []
    items = data.items() if isinstance(data, dict) else enumerate(data) if isinstance(data, list) else ()
    for key, value in items:
        out.append(prefix + (key,))
        out.extend(locations(value, prefix + (key,)))
    return out


def container(data, path):
    for key in path[:-1]:
        data = data[key]
    return data


def strings_in(data):
    if isinstance(data, dict):
        return [s for v in data.values() for s in strings_in(v)]
    if isinstance(data, list):
        return [s for v in data for s in strings_in(v)]
    return [data] if isinstance(data, str) else []


EXTREMES = [0, -0.0, 1e308, -1e308, 1.7976931348623157e308, 1e-308, 5e-324, -5e-324, math.inf, -math.inf,
            math.nan, 1e100, 1e101, -1e101, 2**63, -(2**63), 2**64 - 1, 10**400, -(10**4000), -1, 1e16, 3e9, 0.5]
toml_scalars = st.one_of(
    st.integers(min_value=-(2**63), max_value=2**63 - 1), st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(), st.text(max_size=30), st.sampled_from(EXTREMES),
    st.dates(), st.datetimes(), st.times(),
)
toml_values = st.recursive(toml_scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                                  st.dictionaries(st.text(max_size=8), inner, max_size=4)),
                           max_leaves=12)


# ---- mutations: each changes data in place and returns (description, keeps_meaning) --------
def m_delete(draw, data, path):
    del container(data, path)[path[-1]]
    return f"delete {path}", False


def m_duplicate(draw, data, path):
    c = container(data, path)
    value = copy.deepcopy(c[path[-1]])
    if isinstance(c, dict):
        key = draw(st.one_of(st.sampled_from(sorted(map(str, c))), st.text(min_size=1, max_size=10)))
        c[key] = value
        return f"duplicate {path} as {key!r}", False
    c.insert(path[-1], value)
    return f"duplicate list item {path}", False


def m_retype(draw, data, path):
    value = draw(toml_values)
    container(data, path)[path[-1]] = value
    return f"set {path} = {value!r:.80}", False


def m_swap_reference(draw, data, path):
    value = draw(st.sampled_from(strings_in(data) or ["x"]))
    container(data, path)[path[-1]] = value
    return f"set {path} = {value!r:.80} (another string of the file)", False


def m_extreme(draw, data, path):
    value = draw(st.sampled_from(EXTREMES))
    container(data, path)[path[-1]] = value
    return f"set {path} = {value!r}", False


def m_long_string(draw, data, path):
    n = draw(st.integers(100, 30_000))
    value = draw(st.sampled_from(["x" * n, "1+" * (n // 2) + "1", "(" * n + "1" + ")" * n, "a" * n + "/b"]))
    container(data, path)[path[-1]] = value
    return f"set {path} = a string of {len(value)} characters", False


def m_deep(draw, data, path):
    depth = draw(st.integers(1, 60))
    c = container(data, path)
    value = c[path[-1]]
    for _ in range(depth):
        value = [value] if draw(st.booleans()) else {"a": value}
    c[path[-1]] = value
    return f"nest {path} {depth} levels deep", False


def m_rename(draw, data, path):
    c = container(data, path)
    if not isinstance(c, dict):
        return m_delete(draw, data, path)
    names = sorted({k for p in locations(data) for k in p if isinstance(k, str)})
    new = draw(st.one_of(st.sampled_from(names), st.text(max_size=12)))
    c[new] = c.pop(path[-1])
    return f"rename {path} to {new!r}", False


def m_expression(draw, data, path):
    c = container(data, path)
    value = c[path[-1]]
    text = value if isinstance(value, str) else repr(value)
    edit = draw(st.sampled_from([f"({text}) ** 400", f"({text}) / 0", f"-({text})", f"({text}) * 1e300",
                                 f"sqrt(-1 - abs({text}))", f"{text} +", f"log(0 * ({text}))",
                                 f"({text}) if 1 else 1e400", f"min()", f"({text}) // 0.0",
                                 f"{text}.real", f"__import__('os')", f"({text}) ** 0.5 ** -1"]))
    c[path[-1]] = edit
    return f"set {path} = {edit!r:.80}", False


GEOMETRY = ("derived", "bodies", "joints", "springs", "actuators", "shapes", "contact_law", "contacts",
            "inequalities", "holds", "start")
REFERENCES = ("type", "a", "b", "joint", "point", "body", "circle", "segment", "group", "law", "dynamic_profile",
              "contact", "p1", "p2", "p3", "role", "colour")
NAMES = {k: 1.0 for r in RESOLVED.values() for kind in MODEL_KINDS for k in r[kind].variables}


def is_expression(text: str) -> bool:
    """text evaluates over the shipped concepts' parameter and derived names (so it is not
    a reference, a choice or a colour)."""
    try:
        evaluate(text, NAMES)
        return True
    except ExpressionError:
        return False


def numeric_field(path, value) -> bool:
    """A number, or an expression in a numeric field (not a reference or a choice)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)) or path[0] not in GEOMETRY:
        return False
    return not isinstance(value, str) or (path[-1] not in REFERENCES and is_expression(value))


def m_number_as_expression(draw, data, path):
    """Keeps the meaning: a number (or an expression) written as an equivalent expression."""
    c = container(data, path)
    value = c[path[-1]]
    c[path[-1]] = f"1 * ({value})" if isinstance(value, str) else f"({value!r}) * 1"
    return f"write {path} as {c[path[-1]]!r}", True


def m_reorder(draw, data, path):
    """Keeps the meaning: a table's entries in another order ([derived] is ordered)."""
    c = container(data, path)
    value = c[path[-1]]
    keys = draw(st.permutations(list(value)))
    c[path[-1]] = {k: value[k] for k in keys}
    return f"reorder {path}", True


def anywhere(path, value) -> bool:
    return True


def leaf(path, value) -> bool:
    return not isinstance(value, (dict, list))


def reorderable(path, value) -> bool:
    return isinstance(value, dict) and len(value) > 1 and path != ("derived",)


# (mutation, where it applies)
MUTATIONS = [(m_delete, anywhere), (m_duplicate, anywhere), (m_retype, anywhere), (m_swap_reference, leaf),
             (m_extreme, leaf), (m_long_string, leaf), (m_deep, anywhere), (m_rename, anywhere),
             (m_expression, leaf), (m_number_as_expression, numeric_field), (m_reorder, reorderable)]


def value_at(data, path):
    return container(data, path)[path[-1]]


@st.composite
def mutated_data(draw):
    name = draw(st.sampled_from(sorted(PARSED)))
    data = copy.deepcopy(PARSED[name])
    log, keeps = [], True
    for _ in range(draw(st.integers(1, 3))):
        # choices by a hypothesis-driven Random: uniform over mutations and locations (sampled_from
        # favours the first items, i.e. deleting the first table)
        rnd = draw(st.randoms(use_true_random=False))
        mutation, applies = rnd.choice(MUTATIONS)
        candidates = [p for p in locations(data) if applies(p, value_at(data, p))]
        if not candidates:
            continue
        path = rnd.choice(candidates)
        what, same = mutation(draw, data, path)
        log.append(what)
        keeps = keeps and same
    overrides = {}
    if draw(st.integers(0, 4)) == 0:  # parameter overrides, as --set or a study gives them
        names = sorted(PARSED[name].get("parameters", {})) + ["no_such_parameter"]
        overrides = draw(st.dictionaries(st.sampled_from(names), st.one_of(st.sampled_from(EXTREMES), st.floats(),
                                                                          st.text(max_size=10), st.booleans()),
                                         max_size=3))
        log.append(f"overrides {overrides!r:.120}")
        keeps = keeps and not overrides
    return {"concept": name, "data": data, "overrides": overrides, "mutations": log, "keeps_meaning": keeps}


HOSTILE_LINES = ["x = 1" + "0" * 5000, "x = " + "[" * 5000 + "1" + "]" * 5000, "x = " + "{a = " * 3000 + "1" + "}" * 3000,
                 'x = "' + "y" * 20000 + '"', "x = nan", "x = -inf", "x = 1979-05-27T07:32:00Z", "[x]", "[[x]]",
                 "mass = 1e308", 'mass = "((((10**64)**64)**64)**64)**64"', "\x00", "x = 0x7fffffffffffffff"]


@st.composite
def mutated_text(draw):
    name = draw(st.sampled_from(sorted(SHIPPED)))
    lines = SHIPPED[name].splitlines(keepends=True)
    log = []
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(lines) - 1))
        op = draw(st.sampled_from(["delete", "duplicate", "swap", "insert", "truncate"]))
        if op == "delete":
            del lines[i]
        elif op == "duplicate":
            lines.insert(i, lines[i])
        elif op == "swap":
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "insert":
            lines.insert(i, draw(st.one_of(st.text(max_size=40), st.sampled_from(HOSTILE_LINES))) + "\n")
        else:
            lines = lines[:i]
        log.append(f"{op} line {i}")
        if not lines:
            lines = ["\n"]
    return {"concept": name, "text": "".join(lines), "mutations": log, "keeps_meaning": False}


# ---- one example -------------------------------------------------------------------------------
def _record(case) -> None:
    if LAST_INPUT:
        Path(LAST_INPUT).write_text(json.dumps({"concept": case["concept"], "mutations": case["mutations"]}))


def check_case(case, counts) -> None:
    _record(case)
    # two guards: SIGALRM raises in Python code; the faulthandler watchdog also ends a hang
    # inside the kernel (C++), printing the stacks, which the parent reports with the input
    faulthandler.dump_traceback_later(2 * EXAMPLE_LIMIT_S, exit=True)
    try:
        _check_case(case, counts)
    finally:
        faulthandler.cancel_dump_traceback_later()


def _check_case(case, counts) -> None:
    with no_hang(EXAMPLE_LIMIT_S, "loading and building one mutated concept"):
        try:
            if "text" in case:
                concept = load_concept(case["text"])
            else:
                concept = concept_from_data(case["data"], where(case["concept"]), case.get("overrides"))
        except CLEAN as exc:
            assert not case["keeps_meaning"], f"a mutation that keeps the meaning was rejected: {exc}"
            assert str(exc), "an error without a message"
            counts["rejected at load"] += 1
            return
        if case["keeps_meaning"]:
            for kind in MODEL_KINDS:
                assert concept.resolve(kind) == RESOLVED[case["concept"]][kind], case["mutations"]
        for kind in MODEL_KINDS:
            try:
                build(concept, kind)
                counts[f"built {kind}"] += 1
            except CLEAN as exc:
                assert not case["keeps_meaning"], f"a mutation that keeps the meaning failed to build: {exc}"
                counts[f"rejected at build ({kind})"] += 1
        counts["loaded"] += 1


COUNTS = {k: 0 for k in ("examples", "loaded", "rejected at load", "built static", "built dynamic",
                         "rejected at build (static)", "rejected at build (dynamic)")}


@settings(max_examples=EXAMPLES, deadline=None, database=None, print_blob=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much,
                                 HealthCheck.large_base_example])
@given(st.one_of(mutated_data(), mutated_data(), mutated_data(), mutated_text()))
def fuzz_loader(case):
    """Not collected by pytest: test_loader_fuzz runs it in a child interpreter."""
    COUNTS["examples"] += 1
    check_case(case, COUNTS)


def _child_main() -> None:
    fuzz_loader()
    print("FUZZ-COUNTS " + json.dumps(COUNTS))


# ---- the test: the examples in a child interpreter ------------------------------------------------
def test_loader_fuzz(tmp_path):
    last = tmp_path / "last_input.json"
    env = dict(os.environ, ORTHOGRASP_FUZZ_LAST_INPUT=str(last), PYTHONFAULTHANDLER="1")
    env["PYTHONPATH"] = os.pathsep.join([str(Path(__file__).parent)] + [p for p in sys.path if p])
    code = "import test_loader_fuzz as t; t._child_main()"
    try:
        proc = subprocess.run([sys.executable, "-c", code], env=env, cwd=tmp_path, capture_output=True, text=True,
                              timeout=max(900.0, 3.0 * EXAMPLES))  # ~0.05 s per example unloaded
    except subprocess.TimeoutExpired as exc:
        raise Hang(f"the fuzz run did not finish; last input: {last.read_text() if last.exists() else '?'}") from exc
    tail = (proc.stdout[-4000:] + "\n" + proc.stderr[-4000:]).strip()
    if proc.returncode < 0:
        raise AssertionError(f"the interpreter died by signal {-proc.returncode} on input "
                             f"{last.read_text() if last.exists() else '?'}\n{tail}")
    if "Timeout (" in proc.stderr:  # the faulthandler watchdog ended a hang
        raise Hang(f"an example hung (watchdog); input {last.read_text() if last.exists() else '?'}\n{tail}")
    assert proc.returncode == 0, tail
    line = [x for x in proc.stdout.splitlines() if x.startswith("FUZZ-COUNTS ")][-1]
    counts = json.loads(line.split(" ", 1)[1])
    print("loader fuzz:", counts)
    assert counts["examples"] >= EXAMPLES
    # the mutations reach both outcomes, and the builder is exercised
    assert counts["loaded"] > 0 and counts["rejected at load"] > 0 and counts["built dynamic"] > 0


def test_check_case_flags_a_non_clean_error(monkeypatch):
    """The oracle itself: an exception other than ConceptError/ModelError fails the example."""
    def broken(*args, **kwargs):
        raise KeyError("z")

    monkeypatch.setattr(sys.modules[__name__], "concept_from_data", broken)
    case = {"concept": "exemplary", "data": copy.deepcopy(PARSED["exemplary"]), "mutations": [], "keeps_meaning": False}
    try:
        check_case(case, {k: 0 for k in COUNTS})
    except KeyError:
        pass
    else:
        raise AssertionError("a KeyError passed as a clean outcome")


def test_check_case_accepts_the_unmutated_concepts():
    counts = {k: 0 for k in COUNTS}
    for name in PARSED:
        check_case({"concept": name, "data": copy.deepcopy(PARSED[name]), "mutations": [], "keeps_meaning": True},
                   counts)
    assert counts["loaded"] == len(PARSED) and counts["built static"] == len(PARSED)
