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
    ('path = ["ground/O", "PP/O", "PP/PIP"]\ntension = 10', "cables.flexor.path[2]", "on the same body"),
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
