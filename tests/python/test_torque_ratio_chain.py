"""The torque ratio's moments come from the finger chain beyond each joint.

M_MCP is the moment about the MCP of the contacts on the bodies beyond it (the phalanges
distal of its parent), never "every contact not in pip_contacts": that set held the palm
and thumb contacts, and because the object is in equilibrium their moment cancelled the
finger's (the shipped lever read M_MCP = 7e-12 N m). Here the moments are recomputed from
the kernel's contact reports, with the contacts of each finger listed by hand."""
import math
import tomllib
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

import orthograsp as og
from orthograsp.concepts import ConceptError, load_concept
from orthograsp.concepts.loading import concept_from_data
from orthograsp.engine.metrics import bodies_beyond, contacts_beyond

ROOT = Path(__file__).resolve().parents[2]
# concept -> (contacts beyond the MCP, contacts beyond the PIP), read off each file's bodies
FINGERS = {
    "exemplary": (["PP", "IP", "DP"], ["IP", "DP"]),
    "lever": (["PP", "IP", "DP"], ["IP", "DP"]),
    "tendon_glove": (["PP", "IP", "DP"], ["IP", "DP"]),
    "motor_oval": (["PP", "IP", "DP"], ["IP", "DP"]),
    str(ROOT / "docs/own_concept/pad_gripper.toml"): (["prox_touch", "dist_touch"], ["dist_touch"]),
    str(ROOT / "tests/python/data/lever_gripper.toml"): (["on_prox", "on_dist"], ["on_dist"]),
    str(ROOT / "tests/python/data/twin_lever.toml"): (["L"], ["R"]),
}


def moment_on_hand(model, q, joint_point, reports, names, extension_sign):
    """Moment about the joint of the named contacts' forces on the hand (minus what the
    circle receives), positive in the extension sense."""
    c = np.asarray(og.point_position(model, q, joint_point))
    total = 0.0
    for r in reports:
        if r.name in names:
            f = -(r.normal_force * np.asarray(r.normal) + r.tangential_force * np.asarray(r.tangent))
            d = np.asarray(r.point) - c
            total += d[0] * f[1] - d[1] * f[0]
    return extension_sign * total


@pytest.mark.parametrize("name", sorted(FINGERS))
def test_moments_are_those_of_the_contacts_beyond_each_joint(name):
    concept = load_concept(name)
    r = og.evaluate(concept, "static")
    assert r.success, r.reason
    rc, model = r.built.rc, r.built.model
    mcp_contacts, pip_contacts = FINGERS[name]
    assert contacts_beyond(rc, rc.roles.mcp_joint) == mcp_contacts
    assert contacts_beyond(rc, rc.roles.pip_joint) == pip_contacts
    reports = og.contact_reports(model, og.STATIC_TIME, r.q)
    ext = -rc.joints[rc.roles.mcp_joint].sign
    m_mcp = moment_on_hand(model, r.q, rc.joints[rc.roles.mcp_joint].a, reports, mcp_contacts, ext)
    m_pip = moment_on_hand(model, r.q, rc.joints[rc.roles.pip_joint].a, reports, pip_contacts, ext)
    assert r.metrics.M_MCP_Nm == pytest.approx(m_mcp, rel=1e-12, abs=1e-15)
    assert r.metrics.M_PIP_Nm == pytest.approx(m_pip, rel=1e-12, abs=1e-15)
    assert abs(r.metrics.M_MCP_Nm) > 1e-3  # the finger's contacts load the MCP: never ~0 by cancellation
    assert r.metrics.torque_ratio == pytest.approx(m_pip / m_mcp, rel=1e-12, abs=1e-15)


def test_lever_mcp_moment_is_its_proximal_contact():
    """The lever's IP and DP touch nothing: M_MCP is the PP contact's moment alone, 1.073 N m."""
    r = og.evaluate(load_concept("lever"), "static")
    assert "PP" in r.metrics.touching and not {"IP", "DP"} & set(r.metrics.touching)
    assert r.metrics.M_MCP_Nm == pytest.approx(1.073, abs=5e-4)
    assert r.metrics.M_PIP_Nm == 0.0 and r.metrics.torque_ratio == 0.0


def test_the_chain_stops_at_orthosis_links():
    """The exemplary's linkage joins the PP back to the metacarpal through orthosis links;
    the finger chain beyond the MCP is still PP, IP, DP (not the barrel, rod or links)."""
    rc = load_concept("exemplary").resolve("static")
    assert bodies_beyond(rc, "mcp") == ["PP", "IP", "DP"]
    assert bodies_beyond(rc, "pip") == ["IP", "DP"]


def shipped_data(name):
    return tomllib.loads(resources.files("orthograsp.concepts").joinpath(f"{name}.toml").read_text())


@pytest.mark.parametrize("role, contacts", [("mcp_contacts", ["PP", "IP", "DP", "palm"]),
                                            ("mcp_contacts", ["PP"]),
                                            ("pip_contacts", ["palm"])])
def test_a_declared_contact_set_other_than_the_chain_is_refused(role, contacts):
    data = shipped_data("lever")
    data["roles"][role] = contacts
    with pytest.raises(ConceptError) as err:
        og.evaluate(concept_from_data(data, "lever_edited.toml"), "static")
    assert f"roles.{role}" in str(err.value)
    assert "beyond joint" in str(err.value)


def test_the_declared_chain_is_accepted():
    data = shipped_data("lever")
    data["roles"]["mcp_contacts"] = ["PP", "IP", "DP"]
    r = og.evaluate(concept_from_data(data, "lever_declared.toml"), "static")
    assert r.metrics.M_MCP_Nm == pytest.approx(1.073, abs=5e-4)
    assert math.isfinite(r.metrics.torque_ratio)


def test_check_refuses_a_palm_in_the_pip_contacts(tmp_path, capsys):
    from orthograsp.cli import main

    text = resources.files("orthograsp.concepts").joinpath("lever.toml").read_text()
    path = tmp_path / "lever_palm.toml"
    path.write_text(text.replace('pip_contacts = ["IP", "DP"]', 'pip_contacts = ["palm"]'))
    assert main(["check", str(path)]) == 1
    assert "roles.pip_contacts" in capsys.readouterr().err
