"""What the tests of the package mdem share: the repository, the mdem command, two scenarios."""

import os
import pathlib

import pytest

import mdem

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLIFF = ROOT / "examples" / "cliff_modified.toml"

# A bonded square lattice of 50 disks, its right wall removed at t = 0: built in a millisecond.
LATTICE = """
[run]
duration = 0.2
[packing]
method = "square"
width = 2.0
height = 1.0
[box]
remove = "right"
[bonds]
enabled = true
[output]
every = 0.05
"""


def mdem_command():
    """The mdem command: $MDEM_EXE (ctest sets it), else the one built beside the module."""
    if "MDEM_EXE" in os.environ:
        return pathlib.Path(os.environ["MDEM_EXE"])
    return pathlib.Path(mdem._core.__file__).resolve().parents[2] / "app" / "mdem"


@pytest.fixture
def lattice():
    return mdem.Scenario.from_toml(LATTICE, "lattice.toml")


@pytest.fixture
def cliff():
    """Case b, 0.1 s of it (500 steps, cracks from the first few ms)."""
    return mdem.Scenario.load(str(CLIFF), ["run.duration=0.1"])
