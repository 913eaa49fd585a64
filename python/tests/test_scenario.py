"""Scenario from Python: keys read and set with the command line's checks, TOML round trip."""

import copy

import pytest

import mdem
from conftest import CLIFF, LATTICE


def test_load_reads_the_file_and_its_overrides():
    sc = mdem.Scenario.load(str(CLIFF), ["bonds.dcr2=1.05"])
    assert sc.name == "cliff_modified"
    assert sc.path == str(CLIFF)
    assert sc["bonds.dcr2"] == 1.05
    assert sc["bonds.enabled"] is True
    assert sc["packing.method"] == "file"
    assert sc["run.duration"] == 4.0


def test_set_maps_each_python_type_to_its_overload(lattice):
    lattice["bonds.dcr2"] = 1.05
    lattice["packing.seed"] = 7
    lattice["bonds.enabled"] = False
    lattice["box.floor"] = "rough"
    lattice["run.duration"] = 1  # an int for a number
    assert lattice["bonds.dcr2"] == 1.05
    assert lattice["packing.seed"] == 7 and type(lattice["packing.seed"]) is int
    assert lattice["bonds.enabled"] is False
    assert lattice["box.floor"] == "rough"
    assert lattice["run.duration"] == 1.0


def test_a_bool_is_not_taken_for_an_int(lattice):
    with pytest.raises(mdem.ScenarioError) as e:
        lattice["packing.seed"] = True
    assert "packing.seed" in str(e.value)
    with pytest.raises(mdem.ScenarioError, match=r"expected a boolean .*got an integer \(1\)"):
        lattice["bonds.enabled"] = 1


def test_bad_values_give_the_command_lines_messages(lattice):
    before = lattice.toml()
    with pytest.raises(mdem.ScenarioError) as e:
        lattice["bonds.dcr2"] = "abc"
    assert str(e.value) == "--set bonds.dcr2: expected a number, got 'abc'"
    with pytest.raises(mdem.ScenarioError) as e:
        lattice["run.dt"] = -1.0
    assert str(e.value) == "--set run.dt: must be > 0 (got -1)"
    with pytest.raises(mdem.ScenarioError, match=r"^--set nope\.x: unknown key; the tables are"):
        lattice["nope.x"] = 1.0
    with pytest.raises(mdem.ScenarioError, match=r"^--set nope: unknown key"):
        lattice["nope"]
    with pytest.raises(TypeError, match="run.dt: expected a bool, int, float or str, got list"):
        lattice["run.dt"] = [1]
    assert lattice.toml() == before  # a refused value changes nothing


def test_errors_are_runtime_errors_of_mdem():
    assert issubclass(mdem.ScenarioError, mdem.Error)
    assert issubclass(mdem.BuildError, mdem.Error)
    assert issubclass(mdem.CheckpointError, mdem.IoError)
    assert issubclass(mdem.IoError, mdem.Error)
    assert issubclass(mdem.BlowupError, mdem.Error)
    assert issubclass(mdem.Error, RuntimeError)
    with pytest.raises(mdem.ScenarioError) as e:
        mdem.Scenario.load("no_such_file.toml")
    assert str(e.value) == "no_such_file.toml: cannot read the scenario file (No such file or directory)"


def test_keys_cover_every_value_and_toml_reads_back(lattice):
    keys = lattice.keys()
    assert "bonds.dcr2" in keys and "run.dt" in keys and len(keys) == len(set(keys))
    values = lattice.as_dict()
    assert list(values) == keys
    lattice["bonds.cohesion"] = 2500.0
    again = mdem.Scenario.from_toml(lattice.toml(), "lattice.toml")
    assert again == lattice
    assert again.as_dict() == lattice.as_dict()
    assert copy.deepcopy(lattice) == lattice and lattice.copy() is not lattice


def test_from_toml_names_the_source_in_messages():
    with pytest.raises(mdem.ScenarioError, match=r"^mine\.toml: "):
        mdem.Scenario.from_toml(LATTICE + "\n[contact]\nkn = -5.0\n", "mine.toml")


def test_version_and_threads():
    assert mdem.__version__ == mdem._core.version and mdem.__version__.count(".") == 2
    before = mdem.threads()
    mdem.set_threads(1)
    assert mdem.threads() == 1
    mdem.set_threads(0)
    assert mdem.threads() == before
