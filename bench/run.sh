#!/usr/bin/env bash
# The step benchmark (`make bench`): runs bench/step_benchmark.cpp's benchmarks and the paper's
# case b (`mdem run examples/cliff_modified.toml --profile`), and writes
#   bench/results/step.md              the table (median particle-steps/s, ns per particle-step)
#   bench/results/step_1thread.json    Google Benchmark's JSON, one thread, pinned to one core
#   bench/results/step_allcores.json   the same on all cores (when the machine has several)
#   bench/results/cliff_modified.txt   case b's stage profile and summary (and the two files
#                                      cliff_modified_profile.txt, cliff_modified_summary.json)
#   bench/results/step_meta.json       when, the load average, case b's elapsed time
#
# Usage: bench/run.sh [BUILD_DIR]     (default build/release; `make bench` passes $(BUILD))
# Environment:
#   MDEM_BENCH_LARGE=1        also 1e6 disks (about 6 minutes more; default: 1e3 to 1e5)
#   MDEM_BENCH_CORE=K         the core of the one-thread runs (default 1, the last if fewer)
#   MDEM_BENCH_REPETITIONS=R  repetitions of each benchmark (default 5; medians reported)
#   MDEM_BENCH_TABLE_ONLY=1   run nothing: rewrite step.md from the files in bench/results/
#   MDEM_BENCH_RESULTS=DIR    write there instead of bench/results/
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
build="${1:-$root/build/release}"
case "$build" in /*) ;; *) build="$root/$build" ;; esac
bench="$build/bench/mdem_step_benchmark"
tool="$build/bench/mdem_bench_case"
mdem="$build/app/mdem"
results="${MDEM_BENCH_RESULTS:-$here/results}"
for exe in "$bench" "$tool" "$mdem"; do
    if [ ! -x "$exe" ]; then
        echo "run.sh: $exe not found: build first (make build, or cmake --build $build)" >&2
        exit 1
    fi
done
mkdir -p "$results"

cores="$(nproc)"
core="${MDEM_BENCH_CORE:-1}"
[ "$core" -ge "$cores" ] && core=$((cores - 1))
reps="${MDEM_BENCH_REPETITIONS:-5}"
sizes='1000|10000|100000'
[ "${MDEM_BENCH_LARGE:-0}" = 1 ] && sizes='1000|10000|100000|1000000'
load_before="$(cut -d' ' -f1-3 /proc/loadavg)"
started="$(date -u '+%Y-%m-%d %H:%M UTC')"

if [ "${MDEM_BENCH_TABLE_ONLY:-0}" != 1 ]; then
common=(--benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true
        --benchmark_out_format=json --benchmark_counters_tabular=false)

# The benchmark's packing, the deposited strip (bench/packing.hpp), made once on all cores if
# it is not made yet, before the pinned runs read it.
tile="$("$tool" tile)"
echo "== the benchmark's strip: $tile"
# The host's speed at the start (arithmetic and a memory copy, on the pinned core): on a
# virtual machine it moves from hour to hour, and the tables with it.
host="$(taskset -c "$core" "$tool" host)"
echo "== the host's speed on core $core: $host"
echo "== one thread, pinned to core $core"
taskset -c "$core" "$bench" --benchmark_filter="/disks:($sizes)/nthreads:1/" "${common[@]}" \
    --benchmark_out="$results/step_1thread.json"
rm -f "$results/step_allcores.json" "$results/step_roundtrip.json"
if [ "$cores" -gt 1 ]; then
    echo "== all $cores cores"
    # A cache line's round trip between cores 0 and 1 before and after: what each line that
    # crosses between two threads costs, which on a virtual machine moves with where the
    # host puts its cores (bench/README.md).
    # And what the step's threads cost with no work (`mdem_bench_case sync`): the floor of
    # a step on all cores above half a one-thread step.
    before=$("$tool" roundtrip)
    sync=$(OMP_NUM_THREADS="$cores" "$tool" sync)
    "$bench" --benchmark_filter="/disks:($sizes)/nthreads:$cores/" "${common[@]}" \
        --benchmark_out="$results/step_allcores.json"
    after=$("$tool" roundtrip)
    printf '{"before": %s, "after": %s, "sync": %s}\n' "$before" "$after" "$sync" \
        > "$results/step_roundtrip.json"
fi

# What two busy cores can give on this machine: the one-thread 1e5 unbonded step on `core`,
# alone and while another copy of it keeps the other core busy. On a machine whose two
# cores share one physical core (or its host's time), each copy slows down, and no thread
# count can beat two copies' joint rate.
rm -f "$results/step_pair.json"
if [ "$cores" -gt 1 ]; then
    other=$(( core == 0 ? 1 : 0 ))
    one=(--benchmark_filter="BM_UnbondedStep/disks:100000/nthreads:1/" --benchmark_repetitions=3
         --benchmark_report_aggregates_only=true --benchmark_format=json)
    echo "== core $core alone, then with core $other busy"
    alone=$(taskset -c "$core" "$bench" "${one[@]}")
    other_alone=$(taskset -c "$other" "$bench" "${one[@]}")
    taskset -c "$other" "$bench" "${one[@]}" --benchmark_repetitions=30 >/dev/null 2>&1 &
    burner=$!
    sleep 10 # its packing and warm-up, so that both time their windows together
    shared=$(taskset -c "$core" "$bench" "${one[@]}")
    kill "$burner" 2>/dev/null || true
    wait "$burner" 2>/dev/null || true
    printf '{"alone": %s, "shared": %s, "other_alone": %s}\n' "$alone" "$shared" "$other_alone" \
        > "$results/step_pair.json"
fi

echo "== the paper's case b: mdem run examples/cliff_modified.toml --profile -q (core $core)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
t0=$(date +%s.%N)
OMP_NUM_THREADS=1 taskset -c "$core" "$mdem" run "$root/examples/cliff_modified.toml" --profile -q \
    -o "$tmp/run" 2> "$tmp/profile.txt"
t1=$(date +%s.%N)
{
    echo "mdem run examples/cliff_modified.toml --profile -q, pinned to core $core"
    echo "elapsed (whole command: packing file, bonds, 20000 steps, output): $(awk "BEGIN{print $t1 - $t0}") s"
    cat "$tmp/profile.txt"
    echo "summary.json:"
    cat "$tmp/run/summary.json"
} > "$results/cliff_modified.txt"
cp "$tmp/profile.txt" "$results/cliff_modified_profile.txt"
cp "$tmp/run/summary.json" "$results/cliff_modified_summary.json"
printf '{"started": "%s", "load_average": "%s", "cliff_modified_elapsed_s": %s, "host": %s}\n' \
    "$started" "$load_before" "$(awk "BEGIN{print $t1 - $t0}")" "$host" > "$results/step_meta.json"
cat "$tmp/profile.txt"
fi

python3 - "$results" "$core" "$cores" "$("$mdem" --version)" <<'PY'
import json, os, re, sys

results, core, cores, version = sys.argv[1:]
with open(os.path.join(results, "step_meta.json")) as f:
    meta = json.load(f)
load, started, elapsed = meta["load_average"], meta["started"], meta["cliff_modified_elapsed_s"]
summary_path = os.path.join(results, "cliff_modified_summary.json")
profile_path = os.path.join(results, "cliff_modified_profile.txt")
cpu = "unknown"
with open("/proc/cpuinfo") as f:
    for line in f:
        if line.startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break

def rows(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        data = json.load(f)
    out = {}
    for b in data["benchmarks"]:
        if b.get("run_type") != "aggregate":
            continue
        kind = "bonded (case b)" if b["run_name"].startswith("BM_BondedStep") else "unbonded (case a)"
        m = re.search(r"disks:(\d+)/nthreads:(\d+)", b["run_name"])
        key = (int(m.group(1)), kind, int(m.group(2)))
        out.setdefault(key, {})[b["aggregate_name"]] = b
    return sorted(out.items(), key=lambda kv: (kv[0][0], kv[0][1], kv[0][2]))

all_rows = rows(os.path.join(results, "step_1thread.json")) + rows(os.path.join(results, "step_allcores.json"))
with open(summary_path) as f:
    summary = json.load(f)
stages = {}
with open(profile_path) as f:
    for line in f:
        m = re.match(r"\s+(\w+): ([0-9.]+) s \(([0-9.]+) %\)", line)
        if m:
            stages[m.group(1)] = (float(m.group(2)), float(m.group(3)))
stepping = sum(v[0] for v in stages.values())
n, steps = summary["particles"], summary["steps"]

L = []
L.append("# mdem step benchmark")
L.append("")
L.append(f"- date: {started}; {version}")
L.append(f"- CPU: {cpu}, {cores} cores; one-thread runs pinned to core {core} (taskset)")
L.append(f"- load average when the run started: {load} (other work on the machine slows the numbers)")
if "host" in meta:
    h = meta["host"]
    L.append(f"- the host's speed at the start (`mdem_bench_case host`, core {core}): {h['multiply_adds_g_per_s']:.2f} G multiply-adds/s,")
    L.append(f"  a 64 MB copy at {h['copy_gb_per_s']:.1f} GB/s (this machine's speed moves from hour to hour: compare tables at similar values)")
L.append("- packing: a strip of the paper's cross-section deposited by gravity in one piece (bench/strip_packing.toml:")
L.append("  260 m x 3 m, 19758 disks) tiled side by side to N disks; Table 1, dt = 2e-4 s; right wall removed at")
L.append("  t = 0 (bench/packing.hpp)")
L.append("- each row: the median of the repetitions of 200-step windows after a 0.1 s warm-up")
L.append("  (bench/step_benchmark.cpp); cv = coefficient of variation over the repetitions; CPU/wall below")
L.append("  100 % means the core was shared with other work (the rate is low by about that factor)")
L.append(f"- the all-core rows run {cores} OpenMP threads, unpinned; results are bit-identical for any count")
pair_path = os.path.join(results, "step_pair.json")
if os.path.exists(pair_path):
    with open(pair_path) as f:
        pair = json.load(f)
    def median_rate(d):
        return next(b["items_per_second"] for b in d["benchmarks"] if b.get("aggregate_name") == "median")
    a, s_ = median_rate(pair["alone"]), median_rate(pair["shared"])
    L.append(f"- what two busy cores give here: the one-thread 1e5 unbonded step on core {core} runs at "
             f"{a / 1e6:.2f} M/s alone and {s_ / 1e6:.2f} M/s ({100 * s_ / a:.0f} %) while another copy keeps the other")
    L.append(f"  core busy, so two threads can reach at most about {2 * s_ / a:.2f}x one thread on this machine")
    if "other_alone" in pair:
        o = median_rate(pair["other_alone"])
        L.append(f"- the other core alone: {o / 1e6:.2f} M/s ({100 * o / a:.0f} % of core {core}); two threads, "
                 f"each slowed as above, can reach at most about {(1 + o / a) * s_ / a:.2f}x one thread on core {core}")
rt_path = os.path.join(results, "step_roundtrip.json")
if os.path.exists(rt_path):
    with open(rt_path) as f:
        rt = json.load(f)
    L.append(f"- a cache line's round trip between cores 0 and 1 (`mdem_bench_case roundtrip`): "
             f"{rt['before']['roundtrip_ns']:.0f} ns before the all-core runs, {rt['after']['roundtrip_ns']:.0f} ns after;")
    L.append("  two threads scale to 1.8x and more at 2e4 when it is near 100 ns, and to 1.6-1.7x near 400 ns")
    L.append("  (bench/README.md, \"Where two threads lose at 2e4\")")
    if "sync" in rt:
        sy = rt["sync"]
        L.append(f"- the step's synchronisation on {sy['threads']} threads with no work (`mdem_bench_case sync`: the")
        L.append(f"  pass's region and its two barriers): {sy['sync_us_per_step']:.2f} us a step, which a step on all cores")
        L.append("  spends above its share of the work")
L.append("")
L.append("| disks | step | threads | particle-steps/s (median) | ns/particle-step | cv | CPU/wall | bytes/disk | contacts/disk | bonds/disk | rebuilds/1000 steps | breaks/step |")
L.append("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
for (disks, kind, threads), agg in all_rows:
    med = agg["median"]
    ips = med["items_per_second"]
    cv = agg.get("cv", {}).get("items_per_second")
    cvs = f"{100*cv:.1f} %" if cv is not None else "-"
    share = med["cpu_time"] / med["real_time"] if med["real_time"] > 0 else 0.0
    L.append(f"| {disks:,} | {kind} | {threads} | {ips/1e6:.2f} M | {1e9/ips:.1f} | {cvs} | {100*share:.0f} % | "
             f"{med['bytes_per_disk']:.0f} | {med['contacts_per_disk']:.2f} | {med['bonds_per_disk']:.2f} | "
             f"{med['rebuilds_per_kstep']:.0f} | {med['breaks_per_step']:.2f} |")
L.append("")
L.append("Share of the step per stage (World::profiling, one untimed window; one thread):")
L.append("")
L.append("| disks | step | neighbours | contacts | walls | bonds | integrate | wait | other |")
L.append("|---:|---|---:|---:|---:|---:|---:|---:|---:|")
for (disks, kind, threads), agg in all_rows:
    if threads != 1:
        continue
    m = agg["median"]
    L.append(f"| {disks:,} | {kind} | {m['pct_neighbours']:.1f} % | {m['pct_contacts']:.1f} % | "
             f"{m['pct_walls']:.1f} % | {m['pct_bonds']:.1f} % | {m['pct_integrate']:.1f} % | "
             f"{m.get('pct_wait', 0.0):.1f} % | {m['pct_other']:.1f} % |")
L.append("")
L.append(f"## The paper's case b: `mdem run examples/cliff_modified.toml --profile -q` (core {core})")
L.append("")
L.append(f"- {n} disks x {steps} steps (4 s at dt = 2e-4 s)")
L.append(f"- stepping (the sum of the stages): {stepping:.2f} s = {n*steps/stepping/1e6:.2f} M particle-steps/s, "
         f"{1e9*stepping/(n*steps):.0f} ns/particle-step")
L.append(f"- the run loop with its output (summary.json wall_seconds): {summary['wall_seconds']:.2f} s = "
         f"{summary['particle_steps_per_second']/1e6:.2f} M particle-steps/s")
L.append(f"- the whole command (loading, bonds, run, output): {float(elapsed):.2f} s")
L.append("")
L.append("| stage | seconds | share |")
L.append("|---|---:|---:|")
for name, (sec, pct) in stages.items():
    L.append(f"| {name} | {sec:.3f} | {pct:.1f} % |")
L.append("")
with open(os.path.join(results, "step.md"), "w") as f:
    f.write("\n".join(L))
print("\n".join(L))
PY
echo "run.sh: wrote $results/step.md"

# Stepping from Python against C++ (python_ratio.sh, results/python.md), when the Python
# module is built.
if [ "${MDEM_BENCH_TABLE_ONLY:-0}" != 1 ] && ls "$build"/python/mdem/_core*.so >/dev/null 2>&1; then
    "$here/python_ratio.sh" "$build"
fi
