"""The example parameter study (examples/python/sweep.py) runs, in its quick form, and draws
its figure; skipped without matplotlib (python3-matplotlib, which `make paper` installs)."""

import os
import subprocess
import sys

import pytest

from conftest import ROOT

pytest.importorskip("matplotlib")


def test_the_quick_sweep_draws_its_figure(tmp_path):
    out = tmp_path / "sweep.png"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    done = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / "sweep.py"),
                           "--quick", "--out", str(out)], env=env, capture_output=True,
                          text=True, timeout=120, check=True)
    assert done.stdout.count("% of the bonds broken") == 4
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
