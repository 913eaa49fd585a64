"""mdem: the Modified Distinct Element Method for cliff and slope collapse, from Python.

A Scenario is read from TOML and changed key by key (the keys of docs/scenario.md, with the
checks and messages of ``mdem run --set``); a Simulation builds it, steps it, and shows its
state as read-only NumPy views of its own arrays, its records (cracks, probes, time series)
as dicts of arrays, and writes the same run directory as the command line::

    import mdem
    sc = mdem.Scenario.load("examples/cliff_modified.toml")
    sc["bonds.dcr2"] = 1.05
    sim = mdem.Simulation(sc)
    sim.run(until=1.0, every=0.1, callback=lambda s: print(s.time, s.summary()["bonds_intact"]))
    x = sim.positions        # (n, 2) float64, a read-only view of the state, no copy
    sim.write_run("runs/b")

Errors are mdem.Error (a RuntimeError) and its subclasses ScenarioError, BuildError, IoError
(CheckpointError is one) and BlowupError, each with the C++ library's message. docs/api.md
has the whole interface.
"""

import json

import numpy as np

from . import _core
from ._core import (
    BlowupError,
    BuildError,
    CheckpointError,
    Error,
    IoError,
    RunEnd,
    Scenario,
    ScenarioError,
    set_threads,
    threads,
)

__version__ = _core.version
__all__ = [
    "BlowupError",
    "BuildError",
    "CheckpointError",
    "Error",
    "IoError",
    "RunEnd",
    "Scenario",
    "ScenarioError",
    "Simulation",
    "set_threads",
    "threads",
]

for _cls in (Error, ScenarioError, BuildError, IoError, CheckpointError, BlowupError, RunEnd,
             Scenario):
    _cls.__module__ = __name__

_BRANCH_NAMES = np.array(_core.branch_names)
_CRITERION_NAMES = np.array(_core.criterion_names)


class Simulation(_core.Simulation):
    """A run of a Scenario: built (packed or loaded, bonded, stabilised) when made.

    Simulation(scenario, force=False): force builds and runs even with run.dt above the
    stability limit. Simulation.resume(scenario_toml, checkpoint) continues a run from its
    checkpoint (a run directory's scenario.toml and checkpoint.bin).

    The disks, in storage order (fixed for the whole run; ``ids`` gives each its stable id,
    and a disk lost off the end of the floor stays, inactive), as read-only NumPy views of the
    Simulation's arrays, no copy: ``positions`` and ``velocities`` (n, 2) float64 (x, z),
    ``radii``, ``rotation``, ``angular_velocity`` (n,) float64, ``ids`` int64, ``fixed`` and
    ``active`` bool. A view shows the state as the run steps (copy it to keep a time), and
    keeps the Simulation alive while it exists (its ``.base``).

    Stepping (``step``, ``run_until``, ``run``) releases the GIL; Ctrl-C stops it at the end
    of the step it came in with KeyboardInterrupt, and a state that blows up raises
    BlowupError.
    """

    def __init__(self, scenario, force=False):
        super().__init__(scenario, force)

    @classmethod
    def resume(cls, scenario_toml, checkpoint):
        """The run continued from `checkpoint`, written by a run of `scenario_toml` (or of its
        resolved TOML, a run directory's scenario.toml)."""
        sim = cls.__new__(cls)
        _core.Simulation.__init__(sim, _core.ResumeFrom(scenario_toml, checkpoint))
        return sim

    def run(self, until=None, every=None, callback=None):
        """Steps to time `until` (default: the scenario's run.duration), calling callback(sim)
        at each multiple of `every` seconds on the way and at the end.

        Returns RunEnd.finished, or RunEnd.stop_requested when request_stop() was called
        (then it returns at the end of the step that saw it, without calling back). Times are
        rounded to whole steps (round(t / dt)), as run_until does.
        """
        end = self.total_steps if until is None else round(until / self.dt)
        marks = []
        if every is not None:
            stride = round(every / self.dt)
            if stride <= 0:
                raise ValueError(f"run: every = {every!r} s is less than half a step "
                                 f"(dt = {self.dt!r} s)")
            marks = list(range((self.steps // stride + 1) * stride, end, stride))
        for mark in marks + [end]:
            why = self._advance_to(mark)
            if why != RunEnd.finished:
                return why
            if callback is not None:
                callback(self)
        return RunEnd.finished

    def summary(self):
        """The run's figures now, as a dict with summary.json's keys (docs/outputs.md)."""
        return json.loads(self._summary_json())

    @property
    def cracks(self):
        """Every crack event so far, as cracks.csv's columns: time, id_i, id_j, x, z, nx, nz,
        strain (arrays), mode (the criterion: tension or shear) and branch (tension,
        shear_stretched or shear_compressed: eqs. 14, 16, 15) as arrays of str; and i, j, the
        pair's storage indices, the rows of ``positions`` and the other views."""
        return self.cracks_since(0)

    def cracks_since(self, mark):
        """The crack events after the first `mark` (a crack_count taken earlier), as
        ``cracks``."""
        columns = self._crack_columns(mark)
        code = columns.pop("break_mode")
        columns["mode"] = _CRITERION_NAMES[code]
        columns["branch"] = _BRANCH_NAMES[code]
        ids = self.ids
        row_of = np.empty(int(ids.max()) + 1 if len(ids) else 0, dtype=np.int64)
        row_of[ids] = np.arange(len(ids), dtype=np.int64)
        columns["i"] = row_of[columns["id_i"]]
        columns["j"] = row_of[columns["id_j"]]
        return columns

    def __repr__(self):
        return (f"<mdem.Simulation {self.scenario.name!r}: {len(self)} disks, "
                f"t = {self.time:g} s, step {self.steps} of {self.total_steps}>")


def _scenario_repr(self):
    return f"<mdem.Scenario {self.name!r} from {self.path!r}>" if self.path else \
        f"<mdem.Scenario {self.name!r}>"


def _scenario_dict(self):
    """Every key and its value, in the order of docs/scenario.md."""
    return {key: self[key] for key in self.keys()}


Scenario.__repr__ = _scenario_repr
Scenario.as_dict = _scenario_dict
