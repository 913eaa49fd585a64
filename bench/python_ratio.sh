#!/usr/bin/env bash
# Stepping from Python against stepping from C++: the same scenario (the paper's case b,
# examples/cliff_modified.toml, 772 disks x 20000 steps, no output) run to its end by
# Simulation::run() in C++ (mdem_bench_python_step) and by Simulation.run() of the package
# mdem (python_step.py: the steps taken with the GIL released, given back at a SIGINT or every 50 ms),
# alternating, each pinned to one core, one thread; the medians and their ratio go to
#   bench/results/python.md      the table
#   bench/results/python.json    every round
# Usage: bench/python_ratio.sh [BUILD_DIR]   (run.sh calls it; default build/release)
# Environment: MDEM_BENCH_CORE (default 1), MDEM_BENCH_PYTHON_ROUNDS (default 7),
# MDEM_BENCH_RESULTS (default bench/results).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
build="${1:-$root/build/release}"
case "$build" in /*) ;; *) build="$root/$build" ;; esac
cpp="$build/bench/mdem_bench_python_step"
module="$build/python"
results="${MDEM_BENCH_RESULTS:-$here/results}"
python=/usr/bin/python3
if [ ! -x "$cpp" ] || ! ls "$module"/mdem/_core*.so >/dev/null 2>&1; then
    echo "python_ratio.sh: $cpp or the module in $module not found: build first (make build)" >&2
    exit 1
fi
cores="$(nproc)"
core="${MDEM_BENCH_CORE:-1}"
[ "$core" -ge "$cores" ] && core=$((cores - 1))
rounds="${MDEM_BENCH_PYTHON_ROUNDS:-7}"
scenario="$root/examples/cliff_modified.toml"
mkdir -p "$results"

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# Each round runs fresh copies of the program and of the module: on the development machine
# one and the same binary ran case b at 21.7 M particle-steps/s from one file and at 31.0 M
# from a byte-identical copy of it, every time (where the file's pages lie in memory is the
# likely cause). New copies each round turn that into a spread that the medians see, not a
# bias of one side.
fresh() {
    rm -rf "$tmp/copy"
    mkdir -p "$tmp/copy"
    cp "$cpp" "$tmp/copy/"
    cp -r "$module" "$tmp/copy/python"
}
# One round of each first, untimed: the scenario's files in the page cache, the core at its
# clock.
fresh
OMP_NUM_THREADS=1 taskset -c "$core" "$tmp/copy/$(basename "$cpp")" "$scenario" >/dev/null
OMP_NUM_THREADS=1 PYTHONPATH="$tmp/copy/python" taskset -c "$core" "$python" "$here/python_step.py" \
    "$scenario" >/dev/null
for ((k = 1; k <= rounds; ++k)); do
    fresh
    c=$(OMP_NUM_THREADS=1 taskset -c "$core" "$tmp/copy/$(basename "$cpp")" "$scenario")
    p=$(OMP_NUM_THREADS=1 PYTHONPATH="$tmp/copy/python" taskset -c "$core" "$python" \
        "$here/python_step.py" "$scenario")
    echo "round $k: C++ $c, Python $p"
    echo "{\"cpp\": $c, \"python\": $p}" >> "$tmp/rounds"
done
"$python" - "$tmp/rounds" "$results" "$core" "$(date -u '+%Y-%m-%d %H:%M UTC')" \
    "$(cut -d' ' -f1-3 /proc/loadavg)" <<'PY'
import json, os, statistics, sys

rounds_file, results, core, started, load = sys.argv[1:]
with open(rounds_file) as f:
    rounds = [json.loads(line) for line in f if line.strip()]
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")),
           "unknown")
cpp = statistics.median(r["cpp"]["rate"] for r in rounds)
py = statistics.median(r["python"]["rate"] for r in rounds)
ratios = [r["python"]["rate"] / r["cpp"]["rate"] for r in rounds]
first = rounds[0]["cpp"]
with open(os.path.join(results, "python.json"), "w") as f:
    json.dump({"started": started, "load_average": load, "cpu": cpu, "core": int(core),
               "rounds": rounds}, f, indent=1)
L = ["# Stepping from Python against C++", "",
     f"- date: {started}; load average at the end: {load}",
     f"- CPU: {cpu}; both pinned to core {core} (taskset), one thread",
     f"- examples/cliff_modified.toml to its end: {first['disks']} disks x {first['steps']} steps, no "
     "output; C++: Simulation::run() (bench/python_step.cpp), Python: mdem.Simulation.run() "
     "(bench/python_step.py: the steps taken with the GIL released, given back at a SIGINT or every 50 ms)",
     f"- {len(rounds)} rounds, alternating, each from fresh copies of the program and the module "
     "(python_ratio.sh says why); medians", "",
     "| | particle-steps/s (median) | ns/particle-step |", "|---|---:|---:|",
     f"| C++ | {cpp / 1e6:.2f} M | {1e9 / cpp:.1f} |",
     f"| Python | {py / 1e6:.2f} M | {1e9 / py:.1f} |", "",
     f"Python / C++: {py / cpp:.3f} (the ratio of the medians); round by round "
     f"{min(ratios):.3f} to {max(ratios):.3f}, median {statistics.median(ratios):.3f}.", ""]
with open(os.path.join(results, "python.md"), "w") as f:
    f.write("\n".join(L))
print("\n".join(L))
PY
echo "python_ratio.sh: wrote $results/python.md"
