"""[cables.<name>] in concept files: read and validated at load, each error naming the field."""
from importlib import resources

import pytest

from orthograsp.concepts import ConceptError, load_concept

LEVER = resources.files("orthograsp.concepts").joinpath("lever.toml").read_text()


def with_cable(tmp_path, body: str):
    path = tmp_path / "cabled.toml"
    path.write_text(LEVER + "\n[cables.flexor]\n" + body + "\n")
    return path


@pytest.mark.parametrize("body, field, reason", [
    ('path = ["ground/O"]\ntension = 10', "cables.flexor.path", "at least 2 points"),
    ('path = ["ground/O", "PP/nowhere"]\ntension = 10', "cables.flexor.path[1]", "unknown point 'PP/nowhere'"),
    ('path = ["PP/O", "PP/PIP"]\ntension = 10', "cables.flexor.path", "every point is on body 'PP'"),
    ('path = ["ground/O", "PP/O", "PP/O"]\ntension = 10', "cables.flexor.path[2]", "twice in a row"),
    ('path = ["ground/O", "PP/PIP"]\ntension = -1', "cables.flexor.tension", "must be >= 0"),
    ('path = ["ground/O", "PP/PIP"]', "cables.flexor.tension", "missing field"),
    ('path = ["ground/O", "PP/PIP"]\ntension = 1\nlength = 3', "cables.flexor.length", "unknown field"),
    ('path = ["ground/O", "PP/PIP"]\ntension = 1\ndynamic_profile = "smooth"', "cables.flexor.ramp_end",
     "must be after ramp_start"),
    ('path = "ground/O"\ntension = 1', "cables.flexor.path", "expected a list of strings"),
])
def test_cable_errors_name_the_field(tmp_path, body, field, reason):
    with pytest.raises(ConceptError) as err:
        load_concept(with_cable(tmp_path, body))
    assert err.value.path == field and reason in err.value.reason


def test_cable_is_read_in_si_with_its_profile(tmp_path):
    text = with_cable(tmp_path, 'path = ["ground/H", "PP/C", "IP/DIP"]\ntension = "2 * 20"\ndynamic_profile = "smooth"\n'
                      'ramp_start = 0\nramp_end = 0.1')
    c = load_concept(text)
    for kind in ("static", "dynamic"):
        cable = c.resolve(kind).cables["flexor"]
        assert cable.path == ["ground/H", "PP/C", "IP/DIP"] and cable.tension == 40.0
        assert (cable.dynamic_profile, cable.ramp_start, cable.ramp_end) == ("smooth", 0.0, 0.1)
    assert load_concept("lever").resolve("static").cables == {}


def test_guides_on_one_body_split_the_path_into_spans():
    from orthograsp.concepts.cables import RCable
    c = RCable("flexor", ["ground/a", "PP/g1", "PP/g2", "IP/g3", "IP/g4", "DP/end"], 40.0, "constant", 0.0, 0.0)
    assert c.spans() == [["ground/a", "PP/g1"], ["PP/g2", "IP/g3"], ["IP/g4", "DP/end"]]
    assert c.span_names() == ["flexor", "flexor:2", "flexor:3"]
    assert RCable("t", ["ground/a", "PP/b", "IP/c"], 1.0, "constant", 0.0, 0.0).spans() == [["ground/a", "PP/b", "IP/c"]]
