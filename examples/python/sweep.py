"""A parameter study from Python: the paper's case c (examples/cliff_earthquake.toml, the
bonded cliff shaken at its base while its right wall is gone) for three bond strengths
C_DEM (bonds.cohesion) and three shaking frequencies, each run in a process of its own,
then one figure: the share of the bonds broken, and the largest block left intact, for each
pair.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/sweep.py
    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/sweep.py --quick

writes runs/sweep.png (--out) and prints a line a run. The full study takes 9 runs of 2 s
of simulated time (about 10 s on two cores); --quick, 2 x 2 runs of 0.2 s. Needs
matplotlib (python3-matplotlib).
"""

import argparse
import concurrent.futures
import itertools
import pathlib

import numpy as np

import mdem

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "examples" / "cliff_earthquake.toml"


def one_run(cohesion, frequency, duration):
    """One run of the study: the bonds broken and the largest block, from its summary."""
    mdem.set_threads(1)  # the processes share the cores, one each
    sc = mdem.Scenario.load(str(SCENARIO))
    sc["bonds.cohesion"] = cohesion
    sc["shaking.frequency"] = frequency
    sc["run.duration"] = duration
    sim = mdem.Simulation(sc)
    sim.run()
    s = sim.summary()
    return {"cohesion": cohesion, "frequency": frequency,
            "broken": 1.0 - s["bonds_intact"] / s["bonds_formed"],
            "largest": s["largest_block_fraction"]}


def draw(results, cohesions, frequencies, duration, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    grid = {name: np.zeros((len(cohesions), len(frequencies))) for name in ("broken", "largest")}
    for r in results:
        i, j = cohesions.index(r["cohesion"]), frequencies.index(r["frequency"])
        grid["broken"][i, j] = 100.0 * r["broken"]
        grid["largest"][i, j] = 100.0 * r["largest"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    panels = [("broken", "bonds broken (% of those formed)", "Reds", "{:.1f} %"),
              ("largest", "largest intact block (% of the disks)", "Blues", "{:.0f} %")]
    for ax, (name, label, cmap, fmt) in zip(axes, panels):
        values = grid[name]
        image = ax.imshow(values, origin="lower", cmap=cmap, aspect="auto", vmin=0.0, vmax=100.0)
        ax.set_xticks(range(len(frequencies)), [f"{f:g}" for f in frequencies])
        ax.set_yticks(range(len(cohesions)), [f"{c:g}" for c in cohesions])
        ax.set_xlabel("shaking frequency (Hz)")
        ax.set_ylabel("bond cohesion $C_{DEM}$ (N)")
        ax.set_title(label)
        for (i, j), v in np.ndenumerate(values):
            ax.text(j, i, fmt.format(v), ha="center", va="center",
                    color="white" if v > 50.0 else "black")
        fig.colorbar(image, ax=ax, label=label)
    fig.suptitle(f"The bonded cliff of case c (DCR2 = 1.05, right wall removed) shaken at 800 gal: "
                 f"after {duration:g} s (mdem {mdem.__version__})")
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="2 x 2 runs of 0.2 s")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("runs/sweep.png"))
    parser.add_argument("--jobs", type=int, default=None, help="processes (default: cores)")
    args = parser.parse_args()
    if args.quick:
        cohesions, frequencies, duration = [500.0, 2000.0], [2.0, 10.0], 0.2
    else:
        cohesions, frequencies, duration = [500.0, 1000.0, 2000.0], [2.0, 5.0, 10.0], 2.0
    pairs = list(itertools.product(cohesions, frequencies))
    with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(one_run, *zip(*pairs), itertools.repeat(duration)))
    for r in results:
        print(f"C_DEM {r['cohesion']:6g} N, {r['frequency']:4g} Hz: "
              f"{100 * r['broken']:5.1f} % of the bonds broken, "
              f"largest block {100 * r['largest']:5.1f} % of the disks")
    draw(results, cohesions, frequencies, duration, args.out)
    print(f"sweep.py: wrote {args.out}")


if __name__ == "__main__":
    main()
