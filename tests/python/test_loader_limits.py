"""Regression tests of the loader's and the CLI's hostile-input findings: each input that used to crash,
hang, exhaust memory or fail late now gives a clean ConceptError (or CLI message) that
names the file and the field, at load, before any solving. Limits: docs/limits.md."""
import re
import subprocess
import sys
from importlib import resources

import pytest

from guards import no_hang
from orthograsp import cli
from orthograsp.concepts import ConceptError, build, exemplary, limits, load_concept
from orthograsp.concepts.expressions import ExpressionError, evaluate

GUARD_S = 60  # generous: a hang fails, a slow loaded machine does not


def shipped_text():
    return resources.files("orthograsp.concepts").joinpath("exemplary.toml").read_text()


def variant(tmp_path, old, new, name="variant.toml"):
    text = shipped_text()
    assert old in text, old
    p = tmp_path / name
    p.write_text(text.replace(old, new, 1))
    return p


def set_fields(text, section, **fields):
    """text with `key = value` lines of [section] replaced (or added): value is TOML source."""
    lines = text.splitlines()
    head = next(i for i, line in enumerate(lines) if re.match(rf"\[{re.escape(section)}\]\s*(#.*)?$", line))
    end = next((i for i in range(head + 1, len(lines)) if lines[i].startswith("[")), len(lines))
    for key, value in fields.items():
        at = [i for i in range(head + 1, end) if re.match(rf"{re.escape(key)}\s*=", lines[i])]
        if at:
            lines[at[0]] = f"{key} = {value}"
        else:
            lines.insert(head + 1, f"{key} = {value}")
            end += 1
    return "\n".join(lines) + "\n"


def edited(tmp_path, section, text=None, **fields):
    """A copy of the shipped concept with fields of one section set (TOML source values)."""
    p = tmp_path / "edited.toml"
    p.write_text(set_fields(text or shipped_text(), section, **fields))
    return p




def load_error(source, *needles, overrides=None):
    """The ConceptError of loading source; every needle must be in its message."""
    with no_hang(GUARD_S, f"loading {str(source)[:60]}"):
        with pytest.raises(ConceptError) as info:
            load_concept(source, overrides)
    msg = str(info.value)
    for needle in needles:
        assert needle in msg, (needle, msg)
    return info.value


# ---- resource limits ----------------------------------------------------------------------
def test_dev_zero_is_not_read():
    err = load_error("/dev/zero", "/dev/zero", "not a regular file")
    assert err.source == "/dev/zero"


def test_cli_solve_dev_zero_fails_at_once():
    proc = subprocess.run([sys.executable, "-m", "orthograsp", "solve", "/dev/zero", "--json"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1 and proc.stdout == ""
    assert "/dev/zero: not a regular file" in proc.stderr


def test_fifo_is_not_read(tmp_path):
    import os
    fifo = tmp_path / "concept.toml"
    os.mkfifo(fifo)  # opening it for reading would block forever
    load_error(fifo, str(fifo), "not a regular file")


def test_directory_is_not_read(tmp_path):
    d = tmp_path / "dir.toml"
    d.mkdir()
    load_error(d, "not a regular file")


def test_52_mb_outline_is_refused_by_the_size_cap(tmp_path):
    points = ", ".join(f"[{i % 97}.125, {i % 89}.5]" for i in range(3_500_000))  # ~52 MB
    p = edited(tmp_path, "bodies.barrel", outline=f"[{points}]")
    assert p.stat().st_size > 50e6
    load_error(p, str(p), f"exceeds the limit of {limits.MAX_FILE_BYTES} bytes")


def test_sparse_huge_file_is_refused_without_reading(tmp_path):
    p = tmp_path / "huge.toml"
    with open(p, "wb") as f:
        f.truncate(20 * limits.MAX_FILE_BYTES)
    load_error(p, "exceeds the limit")


def test_long_outline_within_the_size_cap(tmp_path):
    n = limits.MAX_LIST_ITEMS + 1
    points = ", ".join("[1, 2]" for _ in range(n))
    p = edited(tmp_path, "bodies.barrel", outline=f"[{points}]")
    load_error(p, "bodies.barrel.outline", f"list of {n} items exceeds the limit of {limits.MAX_LIST_ITEMS}")


def test_toml_text_too_long():
    load_error("x = 1\n" + "#" * (limits.MAX_FILE_BYTES + 1), "exceeds the limit")


@pytest.mark.parametrize("opening, closing", [("[", "]"), ("{a = ", "}")])
def test_nesting_1e5_deep_is_a_clean_error(tmp_path, opening, closing):
    depth = 100_000
    p = edited(tmp_path, "concept", deep=f"{opening * depth}1{closing * depth}")
    load_error(p, str(p), "nested too deeply")


def test_nesting_beyond_the_structure_limit(tmp_path):
    depth = limits.MAX_NESTING + 2
    p = edited(tmp_path, "concept", deep=f'{"[" * depth}1{"]" * depth}')
    load_error(p, "concept.deep", f"nested deeper than {limits.MAX_NESTING} levels")


def test_long_string(tmp_path):
    p = edited(tmp_path, "concept", name=f'"{"x" * (limits.MAX_STRING_LENGTH + 1)}"')
    err = load_error(p, "concept.name", "characters exceeds the limit")
    assert len(str(err)) < 1000  # the message does not repeat the input


def test_nested_power_fails_in_a_field(tmp_path):
    p = edited(tmp_path, "bodies.PP", mass='"((((10**64)**64)**64)**64)**64"')
    load_error(p, str(p), "bodies.PP.mass", "power too large")


def test_nested_power_evaluator():
    with no_hang(GUARD_S, "the nested power"):
        with pytest.raises(ExpressionError, match="power too large"):
            evaluate("((((10**64)**64)**64)**64)**64", {})


@pytest.mark.parametrize("text, needle", [
    ("1e99 * 1e99", "exceeds the limit"), ("10 ** 101", "power too large"), ("0.5 ** -400", "power too large"),
    ("(-8) ** 0.5", "not a real number"), ("abs((-8) ** 0.5)", "not a real number"),
    ("inf - inf", "NaN"), ("1e400", "literal beyond"), ("exp(1000)", "range"),
    ("(" * 240 + "1" + ")" * 240, "nested"),
])
def test_evaluator_magnitude_and_nesting(text, needle):
    with pytest.raises(ExpressionError, match=needle.replace("(", r"\(").replace("*", r"\*")):
        evaluate(text, {})


def test_evaluator_limits_pass_reasonable_values():
    assert evaluate("-" * 499 + "1", {}) == -1.0  # as deep as 500 characters allow: no RecursionError
    assert evaluate("10 ** 100", {}) == 1e100
    assert evaluate("2 ** -300", {}) == 2.0**-300
    assert evaluate("-inf", {}) == float("-inf")


def test_evaluator_operation_budget(monkeypatch):
    from orthograsp.concepts import expressions
    text = " + ".join(["1"] * 50)  # 99 operations
    assert evaluate(text, {}) == 50
    monkeypatch.setattr(expressions, "MAX_EXPRESSION_OPERATIONS", 98)
    with pytest.raises(ExpressionError, match=r"more than 98 operations \(99\)"):
        evaluate(text, {})


def test_multistart_grid_of_1e8_starts(tmp_path):
    p = edited(tmp_path, "static.multistart", x="[0, 9999, 1]", y="[0, -9999, -1]")
    load_error(p, "static.multistart", "10000 x 10000 = 100000000 points", f"limit of {limits.MAX_GRID_POINTS}")


def test_multistart_axis_overflowing_count(tmp_path):
    p = edited(tmp_path, "static.multistart", x="[-1e99, 1e99, 1e-99]")
    load_error(p, "static.multistart.x", "grid values")


def test_too_many_starts_after_keep(tmp_path):
    p = edited(tmp_path, "static.multistart", x="[0, 99, 1]", y="[-1, -99, -1]", keep="[]")
    load_error(p, "static.multistart", f"9900 starts exceed the limit of {limits.MAX_STARTS}")


# ---- overflow -------------------------------------------------------------------------------
def test_set_1e308_names_the_parameter():
    load_error("exemplary", "exemplary.toml", "parameters.L_T_mm", "exceeds the limit", overrides={"L_T_mm": 1e308})


def test_cli_set_1e308():
    assert cli.main(["solve", "exemplary", "--set", "L_T_mm=1e308"]) == 1


def test_bore_1e308_names_the_field(tmp_path):
    p = edited(tmp_path, "actuators.cylinder", bore="1e308")
    load_error(p, "actuators.cylinder.bore", "exceeds the limit")


def test_bore_at_the_length_bound_gives_a_finite_area(tmp_path):
    # the largest length a field may hold: 1e3 m = 1e6 mm; its square for the area stays finite
    p = edited(tmp_path, "actuators.cylinder", bore="1e6")
    area = load_concept(p).resolve("static").actuators["cylinder"].area
    assert area == pytest.approx(3.14159e6 / 4, rel=1e-5)


@pytest.mark.parametrize("section, field, value, needle", [
    ("actuators.cylinder", "bore", "1.1e6", "for a length"),            # mm: just beyond 1e3 m
    ("shapes.object", "radius", "1e99", "for a length"),                 # the circle of an absurd radius
    ("actuators.cylinder", "pressure", "1e90", "for a pressure"),        # MPa
    ("bodies.PP", "mass", "1e12", "for a mass"),                         # g
    ("contact_law", "stiffness", "1e50", "for a contact stiffness"),
])
def test_absurd_physical_magnitudes_are_refused_naming_the_field(tmp_path, section, field, value, needle):
    p = edited(tmp_path, section, **{field: value})
    load_error(p, f"{section}.{field}", "beyond the bound", needle)


def test_absurd_magnitude_from_set_names_the_field():
    # --set of a parameter the pressure is computed from: the field it reaches is named
    load_error("exemplary", "actuators.cylinder.pressure", "beyond the bound of", "Pa",
               overrides={"pressure_MPa": 1e90})


def test_inertia_from_bounded_mass_and_length_stays_finite(tmp_path):
    p = edited(tmp_path, "bodies.barrel", mass="1e9", length="1e6")  # 1e6 kg, 1e3 m: the bounds
    rc = load_concept(p).resolve("dynamic")
    assert rc.bodies["barrel"].inertia == pytest.approx(1e6 * 1e3**2 / 12)


@pytest.mark.parametrize("value, ok", [("1.0", False), ("1.5", False), ("0", False), ("0.999", True)])
def test_dynamic_rtol_is_checked_at_load_as_the_solver_checks_it(tmp_path, value, ok):
    # rtol = 1.0 loaded, then every dynamic solve was refused by the kernel's DynamicOptions
    p = edited(tmp_path, "dynamic", rtol=value)
    if ok:
        assert load_concept(p).resolve("dynamic").dynamic.rtol == float(value)
    else:
        load_error(p, "dynamic.rtol", "must be in (0, 1)")


@pytest.mark.parametrize("section, field", [("static", "tolerance"), ("static", "kkt_tolerance"),
                                            ("static", "constraint_tolerance"), ("dynamic", "atol")])
def test_a_tolerance_that_would_accept_any_point_is_refused(tmp_path, section, field):
    load_error(edited(tmp_path, section, **{field: "1.0"}), f"{section}.{field}", "must be in (0, 1)")
    assert load_concept(edited(tmp_path, section, **{field: "1e-3"}))  # a loose one is the designer's choice


def test_multistart_starts_beyond_the_length_bound_are_refused(tmp_path):
    p = edited(tmp_path, "static.multistart", x="[0, 4e6, 2e6]", keep="[]")  # mm: a start 4 km away
    load_error(p, "static.multistart", "beyond the bound of ±1000 m for a length")


def test_contact_exponent_is_bounded(tmp_path):
    # a huge exponent made the N/mm^n stiffness overflow in SI (1000**n); the exponent is bounded first
    p = edited(tmp_path, "units", contact_stiffness='"N/mm^n"')
    p = edited(tmp_path, "contact_law", text=p.read_text(), exponent="1e5")
    load_error(p, "contact_law.exponent", f"(0, {limits.MAX_CONTACT_EXPONENT:g}]")


@pytest.mark.parametrize("digits", [101, 400, 4000])
def test_huge_integer_literal(tmp_path, digits):
    p = edited(tmp_path, "parameters", L_T_mm=f"1{'0' * digits}")
    load_error(p, "parameters.L_T_mm", "exceeds the limit")
    p = edited(tmp_path, "concept", schema_version=f"1{'0' * digits}")
    load_error(p, "concept.schema_version", "exceeds the limit")


def test_integer_literal_beyond_python_conversion_limit(tmp_path):
    p = edited(tmp_path, "parameters", L_T_mm=f"1{'0' * 5000}")  # tomllib: a ValueError, not a decode error
    load_error(p, str(p), "malformed TOML", "4300 digits")


# ---- integer and boolean fields -------------------------------------------------------------
def test_max_retries_3e9(tmp_path):
    p = edited(tmp_path, "dynamic", max_retries="3e9")
    load_error(p, str(p), "dynamic.max_retries", f"[0, {limits.MAX_RETRIES}]")


@pytest.mark.parametrize("value, needle", [("2.5", "expected an integer"), ("true", "expected an integer"),
                                           ('"4"', "expected an integer"), ("-1", "[0, "), ("nan", "NaN")])
def test_max_retries_not_an_integer(tmp_path, value, needle):
    p = edited(tmp_path, "dynamic", max_retries=value)
    load_error(p, "dynamic.max_retries", needle)


@pytest.mark.parametrize("value", ["true", "1.0", '"1"', "2"])
def test_schema_version_must_be_the_integer_1(tmp_path, value):
    p = edited(tmp_path, "concept", schema_version=value)
    load_error(p, "concept.schema_version", "unsupported version")


# ---- references and validation in one place ------------------------------------------------
@pytest.mark.parametrize("ref, needle", [("object.z", "is not 'body.x'"), ("object", "is not 'body.x'"),
                                         ("ground.x", "unknown moving body 'ground'"),
                                         ("nobody.phi", "unknown moving body 'nobody'")])
def test_static_fixed_reference(tmp_path, ref, needle):
    p = edited(tmp_path, "static", fixed=f'["{ref}"]')
    load_error(p, str(p), "static.fixed[0]", needle)


def test_missing_start_joint_fails_at_load(tmp_path):
    p = edited(tmp_path, "start", joints="{ mcp = 15, pip = 20, dip = 10, tmcp = 0 }")
    load_error(p, str(p), "start.joints", "4 joint(s)", "8 degrees of freedom", "one more joint")


def test_extra_start_joint_fails_at_load(tmp_path):
    p = edited(tmp_path, "start", joints="{ mcp = 15, pip = 20, dip = 10, tmcp = 0, tip = 50, C = 0 }",
               guess="{ P2 = -70, H = 0, P1 = 0, Q = 0, cylinder = 80 }")
    load_error(p, "start.joints", "9 coordinates", "8 degrees of freedom")


def test_dynamic_start_joint_that_adds_a_coordinate(tmp_path):
    p = edited(tmp_path, "dynamic.start", joints="{ tmcp = -20, C = 0 }")
    p = edited(tmp_path, "start", text=p.read_text(), guess="{ P2 = -70, H = 0, P1 = 0, Q = 0, cylinder = 80 }")
    load_error(p, "start.joints", "dynamic model")


@pytest.mark.parametrize("kind", ["static", "dynamic"])
def test_hold_named_like_the_actuator_is_rejected_at_load(tmp_path, kind):
    """The kernel's unique force-element names: a load error for either model kind."""
    p = variant(tmp_path, "[holds.thumb_open]", "[holds.cylinder]")
    err = load_error(p, str(p), "holds.cylinder", "actuators.cylinder", "name used twice")
    assert "dynamic model" in str(err)
    with pytest.raises(ConceptError):  # there is no way to get a model of either kind
        build(load_concept(p), kind)


def test_roles_mcp_joint_must_be_revolute(tmp_path):
    p = edited(tmp_path, "roles", mcp_joint='"cylinder"')
    load_error(p, f"roles.mcp_joint", "prismatic", "revolute")


def test_roles_stroke_joint_must_be_prismatic(tmp_path):
    p = edited(tmp_path, "roles", stroke_joint='"C"')
    load_error(p, "roles.stroke_joint", "revolute", "prismatic")


def test_object_must_be_free(tmp_path):
    p = tmp_path / "pinned.toml"
    p.write_text(shipped_text() + '\n[joints.pin]\ntype = "revolute"\na = "ground/O"\nb = "object/centre"\n')
    load_error(p, f"roles.object", "must be a free body", "joint 'pin'")


def test_a_start_joint_may_be_prismatic(tmp_path):
    """The cylinder's stroke instead of the thumb tip's angle: an independent coordinate of
    the equilibrium check in N (tests/python/test_slide_start_joint.py solves one)."""
    p = edited(tmp_path, "start", joints="{ mcp = 15, pip = 20, dip = 10, tmcp = 0, cylinder = 80 }",
               guess="{ C = 0, P2 = -70, H = 0, P1 = 0, Q = 0, tip = 50 }")
    assert "cylinder" in load_concept(p).resolve("static").start.joints


def test_overrides_are_validated_for_both_kinds():
    c = exemplary()
    with pytest.raises(ConceptError, match="parameters.L_T_mm"):
        c.with_overrides(L_T_mm=1e200)


# ---- CLI: output checked before any solving ------------------------------------------------
@pytest.fixture
def no_solving(monkeypatch):
    """Loading or building a concept is a test failure: the CLI must refuse --out first."""
    import orthograsp.concepts as concepts

    def forbidden(*args, **kwargs):
        raise AssertionError("the CLI loaded or built a concept before checking --out")

    for name in ("build", "load_concept"):
        monkeypatch.setattr(concepts, name, forbidden)


@pytest.mark.parametrize("out, needle", [("x.txt", "unsupported figure format ('.txt')"),
                                         ("noext", "unsupported figure format (no extension)"),
                                         ("/proc/x.png", "cannot write there"),
                                         ("/no/such/dir/x.png", "does not exist")])
@pytest.mark.parametrize("command", ["solve", "show"])
def test_cli_out_checked_before_solving(tmp_path, monkeypatch, capsys, no_solving, command, out, needle):
    monkeypatch.chdir(tmp_path)
    assert cli.main([command, "exemplary", "--out", out]) == 1
    err = capsys.readouterr().err
    assert needle in err and "--out" in err and err.count("\n") == 1
    assert not (tmp_path / out).exists() if not out.startswith("/") else True


def test_cli_out_directory_as_file(tmp_path, capsys, no_solving):
    d = tmp_path / "fig.png"
    d.mkdir()
    assert cli.main(["solve", "exemplary", "--out", str(d)]) == 1
    assert "not a regular file" in capsys.readouterr().err


def test_cli_study_out_unwritable(capsys, no_solving, monkeypatch):
    import orthograsp.analyses.study as study
    monkeypatch.setattr(study, "run_study", lambda *a, **k: (_ for _ in ()).throw(AssertionError("ran")))
    assert cli.main(["study", "--out", "/proc/study_out"]) == 1
    assert "--out /proc/study_out: cannot write" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["sweep", "exemplary", "--grid", "L_T_mm=40:60:3"],
                                  ["compare", "exemplary", "lever"]])
def test_cli_sweep_and_compare_out_unwritable(capsys, no_solving, argv):
    assert cli.main(argv + ["--out", "/proc/run_out"]) == 1
    assert "--out /proc/run_out: cannot write" in capsys.readouterr().err


def test_study_out_checks_create_nothing(tmp_path):
    from orthograsp.io.output_paths import OutputPathError, check_output_directory
    check_output_directory(tmp_path / "a" / "b")
    assert not (tmp_path / "a").exists() and list(tmp_path.iterdir()) == []
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputPathError, match="not a directory"):
        check_output_directory(tmp_path / "file" / "sub")


def test_cli_out_check_leaves_nothing_behind(tmp_path):
    from orthograsp.views.figure_paths import check_figure_path
    target = tmp_path / "fig.svg"
    check_figure_path(target)
    assert not target.exists()
