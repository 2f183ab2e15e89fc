"""[beams.<name>]: slender beams as pseudo-rigid-body chains (concepts/beams.py).

Against the beam theory: the small-deflection cantilever (tip deflection F L^3 / 3EI), the
large-deflection elastica of a cantilever under a vertical end force (Bisshopp & Drucker
1945, its elliptic-integral solution computed here by scipy), a beam whose end is pinned
to a rocker (a closed loop), and the dynamic model settling where the static one rests.
The tolerances are the models' accuracy as docs/compliant_members.md states it."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from orthograsp import _core
from orthograsp.concepts import ConceptError, build, load_concept
from orthograsp.concepts.beams import HOWELL_GAMMA, HOWELL_K_THETA, prbm_chain
from orthograsp.engine import evaluate

DATA = Path(__file__).parent / "data"
CANTILEVER = (DATA / "leaf_cantilever.toml").read_text()
L, E, W, T = 0.1, 200e9, 0.01, 0.001  # the test concept's beam, SI
EI = E * W * T**3 / 12.0


def cantilever(tmp_path, segments: int = 1, force_N: float = 0.1, extra: str = "", **replace: str) -> Path:
    text = CANTILEVER.replace("segments = 1", f"segments = {segments}").replace(
        '"leaf_1/tip"', f'"leaf_{segments}/tip"').replace("F_N = 0.1 ", f"F_N = {force_N!r} ")
    for old, new in replace.items():
        assert old in text, old
        text = text.replace(old, new)
    path = tmp_path / "beam.toml"
    path.write_text(text + "\n" + extra + "\n")
    return path


def tip(case, segments: int) -> np.ndarray:
    """The beam's tip at the case's state, m."""
    return np.asarray(_core.point_position(case.built.model, case.q, f"leaf_{segments}/tip"))


def elastica_tip(alpha: float):
    """(x/L, downward y/L) of a cantilever's tip under a vertical end force P,
    alpha = P L^2 / EI: the elliptic-integral solution (Bisshopp & Drucker 1945), with
    k^2 = (1 + sin psi0)/2, sin phi1 = 1/(k sqrt 2), psi0 the tip's slope:
    sqrt(alpha) = K(k) - F(phi1, k), x/L = sqrt(2 sin psi0 / alpha),
    y/L = 1 - 2/sqrt(alpha) (E(k) - E(phi1, k))."""
    from scipy import optimize, special

    def phi1(psi0):
        return math.asin(1.0 / math.sqrt(1.0 + math.sin(psi0)))

    def load(psi0):
        m = (1.0 + math.sin(psi0)) / 2.0
        return special.ellipk(m) - special.ellipkinc(phi1(psi0), m) - math.sqrt(alpha)

    psi0 = optimize.brentq(load, 1e-12, math.pi / 2 - 1e-12, xtol=1e-15)
    m = (1.0 + math.sin(psi0)) / 2.0
    x = math.sqrt(2.0 * math.sin(psi0) / alpha)
    y = 1.0 - 2.0 / math.sqrt(alpha) * (special.ellipe(m) - special.ellipeinc(phi1(psi0), m))
    return x, y


def elastica_by_shooting(alpha: float):
    """The same tip by integrating psi'' = -alpha cos psi, psi(0) = 0, psi'(1) = 0."""
    from scipy import integrate, optimize

    def end(c):
        sol = integrate.solve_ivp(lambda s, u: [u[1], -alpha * math.cos(u[0]), math.cos(u[0]), math.sin(u[0])],
                                  (0.0, 1.0), [0.0, c, 0.0, 0.0], rtol=1e-12, atol=1e-12)
        return sol.y[:, -1]

    c = optimize.brentq(lambda c: end(c)[1], 0.0, alpha * 1.001, xtol=1e-14)
    return end(c)[2], end(c)[3]


def test_the_elliptic_solution_is_the_elastica():
    for alpha in (0.5, 2.0, 5.0):
        assert np.allclose(elastica_tip(alpha), elastica_by_shooting(alpha), atol=1e-9)


def test_the_chains_follow_their_models():
    one = prbm_chain(L, EI, 1)
    assert one.root == pytest.approx((1 - HOWELL_GAMMA) * L) and one.lengths == pytest.approx((HOWELL_GAMMA * L,))
    assert one.stiffnesses == pytest.approx((HOWELL_GAMMA * HOWELL_K_THETA * EI / L,))
    for n in (2, 3, 7):
        c = prbm_chain(L, EI, n)
        assert c.root + sum(c.lengths) == pytest.approx(L, rel=1e-14)
        compliance = [EI / k for k in c.stiffnesses]  # the Gauss weights: sum L, exact for cubics
        assert sum(compliance) == pytest.approx(L, rel=1e-14)
        joints = np.cumsum([c.root, *c.lengths[:-1]])
        assert np.dot(compliance, (L - joints) ** 2) == pytest.approx(L**3 / 3, rel=1e-13)


@pytest.mark.parametrize("segments", [1, 2, 3, 5])
def test_small_deflection_is_F_L3_over_3EI(tmp_path, segments):
    """F L^3 / 3EI = 0.2 mm (0.2 % of L). The Gauss-Legendre chain (N >= 2) integrates the
    linear beam's bending energy exactly: within 1e-4 (the geometric nonlinearity at
    0.2 % of L is 1e-5). Howell's 1R model is fitted to large deflections: it gives
    3 gamma / K_Theta = 0.962 of it (within 1e-4 of that), 3.8 % short."""
    case = evaluate(load_concept(cantilever(tmp_path, segments)), "static")
    assert case.q is not None
    deflection = -tip(case, segments)[1]
    exact = 0.1 * L**3 / (3 * EI)
    ratio = deflection / exact
    if segments == 1:
        assert ratio == pytest.approx(3 * HOWELL_GAMMA / HOWELL_K_THETA, rel=1e-4)
        assert abs(ratio - 1) < 0.04
    else:
        assert ratio == pytest.approx(1.0, rel=1e-4)


@pytest.mark.parametrize("alpha", [1.0, 2.0, 5.0])
@pytest.mark.parametrize("segments, tolerance", [(1, 0.012), (2, 0.04), (4, 0.007)])
def test_large_deflection_follows_the_elastica(tmp_path, segments, tolerance, alpha):
    """alpha = P L^2/EI = 1, 2, 5: the elastica's tip slope is 26, 45, 70 deg, its tip 30,
    49, 71 % of L down. The 1R model's tip is within 1.2 % of L of the elastica's (measured
    0.80, 0.50, 0.98 %: Howell's 0.5 % tip locus at the pseudo-rigid-body angle, and the
    averaged K_Theta's error in that angle at a given load); the Gauss-Legendre chain's
    within 4 % (N = 2; measured 0.41, 1.23, 3.56 %) and 0.7 % (N = 4; 0.10, 0.29, 0.63 %)."""
    case = evaluate(load_concept(cantilever(tmp_path, segments, force_N=alpha * EI / L**2)), "static")
    x, y = elastica_tip(alpha)
    got = tip(case, segments) / L
    assert math.hypot(got[0] - x, -got[1] - y) <= tolerance


def test_static_and_dynamic_agree_on_a_loaded_beam(tmp_path):
    """alpha = 1, three links: the damped dynamic run settles where the static minimum
    is, within 1e-5 of L (the settle criterion's residual motion)."""
    path = cantilever(tmp_path, 3, force_N=EI / L**2)
    static = evaluate(load_concept(path), "static")
    dynamic = evaluate(load_concept(path), "dynamic")
    assert dynamic.status.value == "no_grasp" and dynamic.raw.status.name.lower() == "settled"
    assert np.linalg.norm(tip(static, 3) - tip(dynamic, 3)) <= 1e-5 * L
    assert np.linalg.norm(tip(static, 3)) > 0.9 * L  # a bent beam, not the unloaded one: 30 % of L down
    assert -tip(static, 3)[1] > 0.25 * L


SHUTTLE = """
[bodies.shuttle]
mass = 5
length = 20
com = [0, 10]
points = { low = [0, 0], high = [0, 20], middle = [0, 10] }

[beams.low]
base = "ground/clamp"
end = "shuttle/low"
length = "L_mm"
E = "E_MPa"
width = "w_mm"
thickness = "t_mm"
segments = 3
damping = 10

[beams.high]
base = "ground/high"
end = "shuttle/high"
length = "L_mm"
E = "E_MPa"
width = "w_mm"
thickness = "t_mm"
segments = 3
damping = 10

[loads.push]
point = "shuttle/middle"
force = [0, "-F_N"]
"""


def shuttle(tmp_path) -> Path:
    """Two leaves clamped 20 mm apart, their ends pinned to a shuttle: a parallel guide."""
    text = CANTILEVER.replace("points = { clamp = [0, 0] }", "points = { clamp = [0, 0], high = [0, 20] }")
    text = text[:text.index("[beams.leaf]")] + text[text.index("[joints]"):]
    text = text.replace("joints = {}", "joints = { low_2 = 0, high_2 = 0, high_3 = 0 }")
    path = tmp_path / "shuttle.toml"
    path.write_text(text + SHUTTLE)
    return path


def test_leaves_pinned_to_a_shuttle_close_loops(tmp_path):
    """Each leaf's end is pinned to the shuttle, so each is a cantilever under its share of
    the end force, F/2: the shuttle moves F L^3 / (6 EI) down (small deflection, the
    Gauss-Legendre chain: exact; within 2e-3 for the second-order terms) and does not turn."""
    concept = load_concept(shuttle(tmp_path))
    rc = concept.resolve("static")
    assert rc.beams["low"].joints == ["low_1", "low_2", "low_3", "low_end"]
    assert set(rc.start.joints) == {"low_1", "low_2", "high_1", "high_2", "high_3"}
    case = evaluate(concept, "static")
    model = case.built.model
    moved = np.asarray(_core.point_position(model, case.q, "shuttle/middle")) - [L, 0.01]
    assert moved[1] == pytest.approx(-0.1 * L**3 / (6 * EI), rel=2e-3) and abs(moved[0]) < 1e-3 * abs(moved[1])
    assert abs(case.q[model.coordinate_index("shuttle") + 2]) < 1e-3 * abs(moved[1]) / L
    assert np.abs(np.asarray(_core.constraint_residual(model, case.q))).max() < 1e-9
    dynamic = evaluate(concept, "dynamic")
    settled = np.asarray(_core.point_position(model, dynamic.q, "shuttle/middle")) - [L, 0.01]
    assert np.linalg.norm(settled - moved) <= 1e-3 * abs(moved[1])


def test_a_leaf_spring_finger_pad_holds_and_bends():
    """tests/python/data/leaf_finger.toml: the distal phalanx a leaf whose underside is the
    pad; the puck presses the leaf's first link, which bends, in both models."""
    concept = load_concept(DATA / "leaf_finger.toml")
    for model in ("static", "dynamic"):
        case = evaluate(concept, model)
        assert case.success and case.grasp["holds"], (model, case.reason)
        leaf_1 = case.built.rc.joints["leaf_1"]
        model_ = case.built.model
        coordinate = np.asarray(_core.joint_coordinates(model_, case.q))[model_.joint_index("leaf_1")]
        assert math.degrees(leaf_1.from_kernel(coordinate)) > 5.0, model
        assert any(c.normal_force > 0.1 for c in case.raw.contacts if c.name == "on_leaf_1"), model


def test_generated_names_and_a_pad_on_a_link(tmp_path):
    """The links, joints, springs and the root point a concept can use; a shape on a link."""
    pad = '[shapes.pad]\ntype = "segment"\nbody = "leaf_2"\na = [0, 0.5]\nb = ["L_mm / 4", 0.5]\n'
    rc = load_concept(cantilever(tmp_path, 3, extra=pad)).resolve("dynamic")
    assert [b for b in rc.bodies if b.startswith("leaf")] == ["leaf_1", "leaf_2", "leaf_3"]
    assert list(rc.springs) == ["leaf_1", "leaf_2", "leaf_3"] and rc.shapes["pad"].body == "leaf_2"
    chain = prbm_chain(L, EI, 3)
    assert rc.bodies["ground"].points["leaf_root"] == pytest.approx((chain.root, 0.0))
    assert [rc.springs[f"leaf_{i}"].stiffness for i in (1, 2, 3)] == pytest.approx(list(chain.stiffnesses))
    assert rc.start.joints == {"leaf_1": 0.0, "leaf_2": 0.0, "leaf_3": 0.0}
    steel = 7850.0 * W * T  # kg/m from density = 7.85 g/cm^3
    assert sum(rc.bodies[f"leaf_{i}"].mass for i in (1, 2, 3)) == pytest.approx(steel * (L - chain.root))
    assert rc.bodies["leaf_3"].points["tip"] == pytest.approx((chain.lengths[-1], 0.0))
    built = build(load_concept(cantilever(tmp_path, 3, extra=pad)), "static")
    assert np.asarray(_core.point_position(built.model, built.q0, "leaf_3/tip")) == pytest.approx([L, 0.0])


def test_a_beam_at_an_angle_starts_unloaded(tmp_path):
    rc_path = cantilever(tmp_path, 2, force_N=0.0, **{"angle = 0\n": "angle = 30\n"})
    built = build(load_concept(rc_path), "static")
    end = np.asarray(_core.point_position(built.model, built.q0, "leaf_2/tip"))
    assert end == pytest.approx([L * math.cos(math.pi / 6), L * math.sin(math.pi / 6)], abs=1e-12)
    case = evaluate(load_concept(rc_path), "static")
    assert np.asarray(_core.point_position(built.model, case.q, "leaf_2/tip")) == pytest.approx(end, abs=1e-9)


def test_concepts_without_beams_are_read_as_before():
    rc = load_concept("exemplary").resolve("static")
    assert rc.beams == {} and not any("root" in p for b in rc.bodies.values() for p in b.points)


@pytest.mark.parametrize("old, new, field, reason", [
    ('length = "L_mm"', "length = 0", "beams.leaf.length", "> 0"),
    ('length = "L_mm"', "length = -5", "beams.leaf.length", "> 0"),
    ("segments = 1", "segments = 0", "beams.leaf.segments", "must be in [1, 100]"),
    ("segments = 1", "segments = 2.5", "beams.leaf.segments", "expected an integer"),
    ("segments = 1", 'segments = "3"', "beams.leaf.segments", "expected an integer"),
    ('E = "E_MPa"', "E = 0", "beams.leaf.E", "> 0"),
    ('E = "E_MPa"', 'E = "-E_MPa"', "beams.leaf.E", "> 0"),
    ('width = "w_mm"\nthickness = "t_mm"', "I = -1", "beams.leaf.I", "> 0"),
    ('width = "w_mm"\nthickness = "t_mm"', "I = 0", "beams.leaf.I", "> 0"),
    ('width = "w_mm"', 'I = 0.8\nwidth = "w_mm"', "beams.leaf.I", "not both"),
    ('width = "w_mm"\nthickness = "t_mm"', "", "beams.leaf.I", "missing field"),
    ('width = "w_mm"\n', "", "beams.leaf.width", "missing field"),
    ('width = "w_mm"\nthickness = "t_mm"\nsegments = 1\ndensity = 7.85', "I = 0.8\nsegments = 1",
     "beams.leaf.mass", "missing field"),
    ("density = 7.85", "density = 7.85\nmass = 1", "beams.leaf.density", "not both"),
    ('base = "ground/clamp"', 'base = "ground/nowhere"', "beams.leaf.base", "unknown point"),
    ('base = "ground/clamp"', 'base = "nobody/clamp"', "beams.leaf.base", "unknown point"),
    ('base = "ground/clamp"', 'base = "ground/clamp"\nend = "puck/d"', "beams.leaf.end", "unknown point"),
    ('base = "ground/clamp"', 'base = "ground/clamp"\nlenght = 3', "beams.leaf.lenght", "unknown field"),
    ('role = "orthosis"', 'role = "orthosis"\ncolour = "red"', "beams.leaf.colour", "#rrggbb"),
    ('density = "g/cm^3"\n', "", "units.density", "missing field"),
    ('point = "leaf_1/tip"', 'point = "leaf_2/tip"', "loads.push.point", "unknown point"),
    ("[joints]", '[joints.leaf_1]\ntype = "revolute"\na = "ground/clamp"\nb = "puck/c"', "beams.leaf",
     "generates joint 'leaf_1'"),
    ("[bodies.puck]", "[bodies.leaf_1]\nmass = 1\nlength = 1\ncom = [0, 0]\n[bodies.puck]", "beams.leaf",
     "generates body 'leaf_1'"),
])
def test_bad_beams_name_the_field(tmp_path, old, new, field, reason):
    with pytest.raises(ConceptError) as err:
        build(load_concept(cantilever(tmp_path, **{old: new})), "static")
    assert err.value.path == field and reason in err.value.reason, (err.value.path, err.value.reason)


def test_a_design_point_moves_a_beam_bitwise_as_a_fresh_build():
    """The leaf's length and the drive pressure moved: bitwise the fresh build; a change the
    beam does not read reuses its section."""
    from orthograsp.engine import DesignPoint

    concept = load_concept(DATA / "leaf_finger.toml")
    point = DesignPoint(concept, "static")
    for values in ({"leaf_mm": 22.0}, {"drive_kPa": 180.0}, {"leaf_mm": 27.0, "drive_kPa": 210.0}, {}):
        fresh = build(concept.with_overrides(values, validate=False), "static")
        moved = point.built(values)
        assert repr(moved.rc) == repr(fresh.rc) and moved.q0.tobytes() == fresh.q0.tobytes()
    beams = point.built({"drive_kPa": 190.0}).rc.beams
    assert point.built({"drive_kPa": 200.0}).rc.beams is beams  # the beam read nothing that changed
    assert point.built({"leaf_mm": 26.0}).rc.beams is not beams


def test_sensitivities_through_a_beam_match_reresolved_differences(tmp_path, monkeypatch):
    """The forward-mode parameter partials (concepts/tangents.py) carry the beam's
    derivatives: in the leaf's length, and in its clamp angle made a parameter, they match
    the same computation with the concept re-resolved at each difference step (within
    1e-5 relative plus 1e-6 of the metric's size)."""
    import orthograsp.analyses.sensitivities as sens
    from orthograsp.concepts import Concept
    from orthograsp.engine import static_options

    path = tmp_path / "leaf_finger.toml"
    path.write_text((DATA / "leaf_finger.toml").read_text().replace("angle = -60 ", 'angle = "leaf_deg" ')
                    .replace("leaf_mm = 25.0 ", "leaf_deg = -60.0\nleaf_mm = 25.0 "))
    concept = load_concept(path)
    res = evaluate(concept, "static")
    assert res.success, res.reason
    fixed = static_options(res.built).fixed_coordinates
    names = ["leaf_mm", "leaf_deg"]
    forward = sens.compute_sensitivities(concept, res.q, names, fixed_coordinates=fixed, built=res.built)

    class Reresolved:  # the Linearised interface, each step a fresh resolve at p_j + step
        def __init__(self, pair):
            self.names = pair[1]
            self.values = concept.effective_parameters("static")

        def at(self, j, step):
            return Concept(concept.name, concept.source, concept.data, concept.parameters,
                           {self.names[j]: self.values[self.names[j]] + step}).resolve("static")

    monkeypatch.setattr(sens, "resolved_with_tangents", lambda c, n: (c, n))
    monkeypatch.setattr(sens, "Linearised", Reresolved)
    again = sens.compute_sensitivities(concept, res.q, names, fixed_coordinates=fixed, built=res.built)
    assert forward.valid and again.valid, (forward.reason, again.reason)
    scale = np.array([max(abs(forward.metric_values[m]), 1.0) for m in forward.metrics])[:, None]
    assert np.all(np.abs(forward.matrix - again.matrix) <= 1e-5 * np.abs(again.matrix) + 1e-6 * scale)
    for j in range(len(names)):  # each parameter moves some metric: not a comparison of zeros
        assert np.any(np.abs(again.matrix[:, j]) > 1e-3 * scale[:, 0])
