"""Simulation from Python: views without copy, stepping and callbacks, records, run
directories the same as the command line's, checkpoints, Ctrl-C, the GIL, errors."""

import csv
import gc
import json
import pathlib
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import mdem
from conftest import CLIFF, ROOT, mdem_command


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def test_views_are_read_only_views_of_the_state(lattice):
    sim = mdem.Simulation(lattice)
    n = len(sim)
    x = sim.positions
    assert x.shape == (n, 2) and x.dtype == np.float64
    assert x.base is sim and not x.flags.writeable
    with pytest.raises(ValueError):
        x[0, 0] = 1.0
    before = x.copy()
    sim.step(200)
    assert not np.array_equal(x, before)  # the same memory, stepped
    assert np.shares_memory(x, sim.positions) and np.array_equal(x, sim.positions)
    v = sim.velocities
    assert v.shape == (n, 2) and v.base is sim and not v.flags.writeable
    for name, dtype in [("radii", np.float64), ("rotation", np.float64),
                        ("angular_velocity", np.float64), ("ids", np.int64),
                        ("fixed", np.bool_), ("active", np.bool_)]:
        a = getattr(sim, name)
        assert a.shape == (n,) and a.dtype == dtype and a.base is sim, name
        assert not a.flags.writeable, name
    assert np.array_equal(np.sort(sim.ids), np.arange(n))
    bonds = sim.bonds
    assert bonds.dtype == np.uint32 and bonds.shape[1] == 2
    assert bonds.shape[0] == sim.summary()["bonds_intact"]
    assert np.all(bonds[:, 0] < bonds[:, 1])


def test_a_view_keeps_the_simulation_alive(lattice):
    sim = mdem.Simulation(lattice)
    sim.step(100)
    x, expected = sim.positions, sim.positions.copy()
    del sim
    gc.collect()
    assert isinstance(x.base, mdem.Simulation)
    assert np.array_equal(x, expected)


def test_views_match_final_csv(cliff, tmp_path):
    sim = mdem.Simulation(cliff)
    sim.write_run(tmp_path / "run")
    sim.run()
    header, rows = read_csv(tmp_path / "run" / "final.csv")
    assert header == ["x", "z", "r", "vx", "vz", "omega"]
    table = np.array(rows, dtype=float)
    mobile = ~sim.fixed
    assert np.array_equal(table[:, 0:2], sim.positions[mobile])
    assert np.array_equal(table[:, 2], sim.radii[mobile])
    assert np.array_equal(table[:, 3:5], sim.velocities[mobile])
    assert np.array_equal(table[:, 5], sim.angular_velocity[mobile])


def test_run_calls_back_at_each_multiple_and_at_the_end(lattice):
    sim = mdem.Simulation(lattice)
    seen = []
    assert sim.run(until=0.05, every=0.02, callback=lambda s: seen.append(s.steps)) \
        == mdem.RunEnd.finished
    assert seen == [100, 200, 250]
    seen.clear()
    sim.run(every=0.05, callback=lambda s: seen.append(s.steps))  # to run.duration, 0.2 s
    assert seen == [500, 750, 1000]
    assert sim.steps == sim.total_steps == 1000 and sim.time == pytest.approx(0.2)
    seen.clear()
    sim.run(callback=lambda s: seen.append(s.steps))  # at the end already: called once
    assert seen == [1000]
    with pytest.raises(ValueError, match="less than half a step"):
        sim.run(until=0.3, every=1e-6)


def test_step_and_run_until_count_whole_steps(lattice):
    sim = mdem.Simulation(lattice)
    assert sim.step() == mdem.RunEnd.finished and sim.steps == 1
    sim.step(9)
    sim.run_until(0.01)
    assert sim.steps == 50 and sim.time == pytest.approx(50 * sim.dt, rel=1e-12)
    sim.run_until(0.001)  # already past: nothing
    assert sim.steps == 50


def test_cracks_probes_timeseries_and_summary(cliff, tmp_path):
    sim = mdem.Simulation(cliff)
    sim.write_run(tmp_path / "run")
    sim.run_until(0.05)
    mark = sim.crack_count
    sim.run()
    cracks = sim.cracks
    header, rows = read_csv(tmp_path / "run" / "cracks.csv")
    assert list(cracks) == header + ["i", "j"]
    assert sim.crack_count == len(rows) > mark > 0
    # i and j are the rows of the views that hold the pair's disks.
    assert np.array_equal(sim.ids[cracks["i"]], cracks["id_i"])
    assert np.array_equal(sim.ids[cracks["j"]], cracks["id_j"])
    for k, name in enumerate(header):
        column = [row[k] for row in rows]
        if cracks[name].dtype.kind == "U":
            assert cracks[name].tolist() == column, name
        else:
            assert np.array_equal(cracks[name], np.array(column, dtype=cracks[name].dtype)), name
    assert set(cracks["branch"]) <= {"tension", "shear_stretched", "shear_compressed"}
    later = sim.cracks_since(mark)
    assert all(np.array_equal(later[k], cracks[k][mark:]) for k in cracks)
    assert len(sim.cracks_since(10**9)["time"]) == 0

    for name, path in [("timeseries", "timeseries.csv"), ("probes", "probes.csv")]:
        table = getattr(sim, name)
        header, rows = read_csv(tmp_path / "run" / path)
        assert list(table) == header, name
        assert np.array_equal(np.column_stack(list(table.values())).astype(float),
                              np.array(rows, dtype=float)), name
    with open(tmp_path / "run" / "summary.json") as f:
        written = json.load(f)
    summary = sim.summary()
    assert list(summary) == list(written)
    for key in ("wall_seconds", "particle_steps_per_second"):
        del summary[key], written[key]
    assert summary == written
    blocks = sim.blocks()
    assert blocks["blocks"] == written["blocks"] and len(blocks["block_of"]) == len(sim)


def test_write_run_gives_the_command_lines_directory(cliff, tmp_path):
    version = subprocess.run([str(mdem_command()), "--version"], capture_output=True, text=True,
                             check=True).stdout
    assert f"({mdem._core.git_hash})" in version, \
        f"{mdem_command()} and the module are built from other commits: build both"
    sim = mdem.Simulation(cliff)
    sim.write_run(tmp_path / "py")
    sim.run()
    subprocess.run([str(mdem_command()), "run", str(CLIFF), "--set", "run.duration=0.1",
                    "-o", str(tmp_path / "cli"), "-q"], check=True)
    py = sorted(p.relative_to(tmp_path / "py") for p in (tmp_path / "py").rglob("*"))
    cli = sorted(p.relative_to(tmp_path / "cli") for p in (tmp_path / "cli").rglob("*"))
    assert py == cli and len(py) > 10
    for rel in py:
        a, b = tmp_path / "py" / rel, tmp_path / "cli" / rel
        if a.is_dir():
            continue
        if rel.name == "summary.json":
            ja, jb = json.loads(a.read_text()), json.loads(b.read_text())
            for key in ("wall_seconds", "particle_steps_per_second"):
                del ja[key], jb[key]
            assert ja == jb
        else:
            assert a.read_bytes() == b.read_bytes(), str(rel)
    with pytest.raises(mdem.ScenarioError, match="not empty"):
        mdem.Simulation(cliff).write_run(tmp_path / "py")


def test_a_resumed_run_steps_on_as_the_unbroken_one(cliff, tmp_path):
    whole = mdem.Simulation(cliff)
    whole.run_until(0.05)
    whole.checkpoint(tmp_path / "c.bin")
    (tmp_path / "s.toml").write_text(cliff.toml())
    resumed = mdem.Simulation.resume(tmp_path / "s.toml", tmp_path / "c.bin")
    assert isinstance(resumed, mdem.Simulation) and resumed.steps == whole.steps
    whole.run()
    resumed.run()
    assert resumed.steps == whole.steps
    for name in ("positions", "velocities", "rotation", "angular_velocity", "active"):
        assert np.array_equal(getattr(resumed, name), getattr(whole, name)), name
    assert np.array_equal(resumed.bonds, whole.bonds)
    assert all(np.array_equal(resumed.cracks[k], whole.cracks[k]) for k in whole.cracks)


def test_bad_checkpoints_and_paths_raise_io_errors(lattice, tmp_path):
    (tmp_path / "junk.bin").write_text("junk")
    (tmp_path / "s.toml").write_text(lattice.toml())
    with pytest.raises(mdem.CheckpointError) as e:
        mdem.Simulation.resume(tmp_path / "s.toml", tmp_path / "junk.bin")
    assert str(e.value) == f"{tmp_path / 'junk.bin'}: not an mdem checkpoint (no MDEMCKPT header)"
    sim = mdem.Simulation(lattice)
    with pytest.raises(mdem.IoError, match=r"^cannot write '/nonexistent/c\.bin'"):
        sim.checkpoint("/nonexistent/c.bin")


def test_a_time_step_above_the_limit_is_refused_or_blows_up(lattice):
    lattice["run.dt"] = 0.01
    with pytest.raises(mdem.BuildError, match=r"^lattice\.toml: run\.dt: 0\.01 s is above the "
                                              r"stability limit"):
        mdem.Simulation(lattice)
    sim = mdem.Simulation(lattice, force=True)
    with pytest.raises(mdem.BlowupError) as e:
        sim.run()
    b = e.value
    assert str(b).startswith(f"the run blew up at step {b.step} (t = {b.time:.4f} s): disk "
                             f"{b.disk_id} has {b.what}. Likely cause: run.dt 10.0000 ms is above")
    assert b.step == sim.steps and b.step % 16 == 0


def test_ctrl_c_stops_at_the_end_of_a_step(cliff):
    cliff["run.duration"] = 100.0
    sim = mdem.Simulation(cliff)
    timer = threading.Timer(0.3, lambda: signal.pthread_kill(threading.main_thread().ident,
                                                             signal.SIGINT))
    timer.start()
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        sim.run()
    assert time.monotonic() - started < 5.0
    assert 0 < sim.steps < sim.total_steps
    assert sim.time == pytest.approx(sim.steps * sim.dt, rel=1e-12)
    before = sim.positions.copy()
    sim.step()  # steps on from where it stopped
    assert sim.steps > 0 and not np.array_equal(before, sim.positions)


SCRIPT = """
import sys, mdem
sim = mdem.Simulation(mdem.Scenario.load(sys.argv[1], ["run.duration=100"]))
print("ready", flush=True)
try:
    sim.run()
finally:
    print(sim.steps, repr(sim.time), repr(sim.dt), flush=True)
"""


def test_sigint_to_a_process_ends_it_with_keyboard_interrupt():
    p = subprocess.Popen([sys.executable, "-c", SCRIPT, str(CLIFF)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, cwd=ROOT)
    assert p.stdout.readline() == "ready\n"
    time.sleep(0.3)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=20)
    assert p.returncode != 0
    assert err.rstrip().endswith("KeyboardInterrupt"), err
    steps, t, dt = out.split()
    assert 0 < int(steps) < 500000 and float(t) == pytest.approx(int(steps) * float(dt), rel=1e-12)


def test_stepping_releases_the_gil(cliff):
    sim = mdem.Simulation(cliff)
    counts = [0]
    done = threading.Event()

    def count():
        while not done.is_set():
            counts[0] += 1

    counter = threading.Thread(target=count)
    counter.start()
    try:
        started = time.monotonic()
        sim.run_until(0.2)  # about 30 ms of stepping; held, the GIL would keep the counter at 0
        took = time.monotonic() - started
        during = counts[0]
    finally:
        done.set()
        counter.join()
    assert during > 1000
    # Nor is it taken back after every step: beside a busy thread each would wait for it for
    # up to the switch interval, 1000 steps 5 s.
    assert took < 1.5


def test_request_stop_from_another_thread(cliff):
    cliff["run.duration"] = 100.0
    sim = mdem.Simulation(cliff)
    threading.Timer(0.2, sim.request_stop).start()
    assert sim.run() == mdem.RunEnd.stop_requested
    assert 0 < sim.steps < sim.total_steps


def test_one_simulation_steps_in_one_thread_at_a_time(cliff):
    sim = mdem.Simulation(cliff)
    errors = []

    def step_too():
        while sim.steps == 0:
            time.sleep(0.001)
        try:
            sim.step()
        except RuntimeError as e:
            errors.append(str(e))

    other = threading.Thread(target=step_too)
    other.start()
    sim.run_until(1.0)  # 5000 steps, a tenth of a second: the other thread asks meanwhile
    other.join()
    assert errors == ["this Simulation is being stepped by another thread"]
    sim.step()  # and once it is done, any thread may
