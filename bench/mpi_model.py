#!/usr/bin/python3
"""The speed of mdem cut among P MPI ranks, modelled from the figures mpi_scaling.sh measured
(results/mpi.json) and a stated network (bench/README.md, "Across processes (MPI)").

Per step, on each rank of n = N / P own disks and g n ghosts:
  compute   n (1 + g) / R          R: the one-core rate measured (particle-steps/s); the local
                                   world steps its ghosts too (their state then overwritten)
  ghosts    m alpha + 48 g n / beta   m messages a step (2 for slabs, 8 for a 2-D grid), 48
                                   bytes (x, z, vx, vz, theta, omega) a ghost, all through one link
  reduction ceil(log2 P) alpha (1 + 2/16)   the skin test's every step, and the run loop's
                                   blow-up and stop checks every 16 steps
  deal      (c n + a2a(P, m)) / K  at each rebuild of the list, every K steps: c seconds per own
                                   disk measured (the local world dealt anew, its list found: a
                                   serial rebuild's share counted again, which R holds already),
                                   a2a: 2 all-to-alls of the sizes, the records and the ghosts'
                                   requests to the m neighbours only, the cuts' histogram
                                   (4096 counts) reduced
Efficiency: (n / R) / (time per step).

Usage: bench/mpi_model.py [results/mpi.json]   prints a Markdown table.
"""
import json
import math
import os
import statistics
import sys

ALPHA = 1.5e-6  # s, latency (InfiniBand-class)
BETA = 12e9  # bytes/s
GHOST_BYTES = 48

here = os.path.dirname(os.path.abspath(__file__))
rows = json.load(open(sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "results", "mpi.json")))
med = statistics.median


def measured(kind):
    """R (the largest N's 1-rank rate), c (deal seconds per own disk, 2 ranks), K (steps per
    rebuild in the longest window), ghosts per slab edge per metre of height."""
    one = [r for r in rows if r["kind"] == kind and r["label"] == "1 rank, 1 thread"]
    n_max = max(r["disks"] for r in one)
    rate = med(r["particle_steps_per_second"] for r in one if r["disks"] == n_max)
    two = [r for r in rows if r["kind"] == kind and r["label"] == "2 ranks" and r["rebuilds"] > 0]
    c = {n: med(max(r["per_rank"]["deal_seconds"]) / r["rebuilds"] / max(r["per_rank"]["own"])
                for r in two if r["disks"] == n) for n in {r["disks"] for r in two}}
    longest = max(one, key=lambda r: r["steps"])
    k = med(r["steps"] / max(1, r["rebuilds"]) for r in one if r["steps"] == longest["steps"]
            and r["disks"] == longest["disks"])
    return rate, c, k, n_max


def a2a(p, m):
    """A deal's messages: two all-to-alls of the sizes (8 bytes to each rank; Bruck's
    algorithm, ceil(log2 P) rounds of P / 2 sizes each), the records and the ghosts' requests to
    the m neighbours only, the cuts' histogram (4096 counts; with a 2-D grid, 1024 more per
    slab) reduced."""
    rounds = math.ceil(math.log2(p))
    return (2 * rounds * (ALPHA + 4 * p / BETA) + 2 * m * ALPHA
            + rounds * (ALPHA + 4096 * 8 / BETA))


def step(n, g, m, p, rate, c, k):
    compute = n * (1 + g) / rate
    ghost = m * ALPHA + g * n * GHOST_BYTES / BETA if p > 1 else 0.0  # all bytes through one link
    reduce = math.ceil(math.log2(p)) * ALPHA * (1 + 2 / 16) if p > 1 else 0.0
    deal = (c * n + a2a(p, m)) / k if p > 1 else 0.0
    return n / rate, compute, ghost, reduce, deal


# The benchmark's strip: 19758 disks per 260 m, 3 m high; per metre of height, ghosts per edge
# from the sweep (2 ranks: one edge each).
STRIP_DENSITY = 19758 / (260 * 3)  # disks / m^2
sweep = [r for r in rows if r["label"] == "sweep" and r["ranks"] == 2]
edge_ghosts = med(statistics.mean(r["per_rank"]["ghosts"]) for r in sweep) if sweep else 32.5
reach = edge_ghosts / (3 * STRIP_DENSITY)  # m: the depth of the ghost layer

L = ["| case | ranks | disks/rank | ghost fraction | step compute (ms) | ghosts (us) | reductions (us) | deal/step (ms) | efficiency | efficiency, a deal at the serial rebuild's cost |",
     "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
N = 1e8
cases = []
for kind in ("bonded", "unbonded"):
    rate, c, k, n_max = measured(kind)
    for p in (64, 1024):
        n = N / p
        # c measured with the per-rank count nearest n (2 ranks of N / 2 disks each)
        c_big = c[min(c, key=lambda m: abs(math.log(m / 2 / n)))]
        # The strip 1e8 disks long (1316 km x 3 m), slabs along x: 2 edges, 3 m high.
        g_strip = 2 * reach * 3 * STRIP_DENSITY / n
        cases.append((f"{kind}: strip 1,316 km x 3 m, slabs", p, n, g_strip, 2, rate, c_big, k))
        # A slope of 1e8 disks, 1000 m high x 3950 m wide, slabs along x (each 3950 / p m wide).
        width, height = N / STRIP_DENSITY / 1000, 1000.0
        g_slab = 2 * reach * height * STRIP_DENSITY / n
        cases.append((f"{kind}: slope {width:,.0f} m x 1,000 m, slabs {width / p:.1f} m wide", p, n, g_slab, 2, rate, c_big, k))
        # The same slope on a 2-D grid of square blocks.
        side = math.sqrt(width * height / p)
        g_grid = (4 * reach * side + 4 * reach * reach) * STRIP_DENSITY / n
        cases.append((f"{kind}: the slope, 2-D grid of {side:.0f} m blocks", p, n, g_grid, 8, rate, c_big, k))
for name, p, n, g, m, rate, c, k in cases:
    ideal, compute, ghost, reduce, deal = step(n, g, m, p, rate, c, k)
    t = compute + ghost + reduce + deal
    t_fast = compute + ghost + reduce + a2a(p, m) / k
    L.append(f"| {name} | {p} | {n:,.0f} | {g:.2e} | {1e3 * compute:.2f} | {1e6 * ghost:.1f} | {1e6 * reduce:.1f} | "
             f"{1e3 * deal:.2f} | {100 * ideal / t:.0f} % | {100 * ideal / t_fast:.0f} % |")
out = ["Measured: " + "; ".join(
    f"{kind}: R = {measured(kind)[0] / 1e6:.1f} M particle-steps/s (1 core, {measured(kind)[3]:,} disks), "
    f"K = {measured(kind)[2]:.0f} steps a rebuild, c = "
    + ", ".join(f"{1e6 * v:.2f} us ({n:,} disks)" for n, v in sorted(measured(kind)[1].items()))
    + " a disk a deal" for kind in ("bonded", "unbonded"))
    + f"; ghost layer {reach:.2f} m deep ({edge_ghosts:.0f} ghosts an edge of the 3 m strip)."
    + f" Network: {ALPHA * 1e6} us latency, {BETA / 1e9:.0f} GB/s.", ""] + L
print("\n".join(out))
