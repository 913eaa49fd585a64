#!/usr/bin/env bash
# mdem on 2 MPI processes against 1 (bench/README.md, "Across processes (MPI)").
#
# For each case (N disks, S steps) and step kind (bonded, unbonded), ROUNDS alternating rounds
# of: 1 process pinned to one core (OMP_NUM_THREADS=1), 2 MPI ranks of one thread each bound
# to a core each (mpirun --bind-to core), 1 process on 2 OpenMP threads; medians reported.
# Then, once, the traffic against the slab's size: 2, 3 and 4 ranks (more ranks than cores:
# their times mean nothing, their bytes and ghosts do) with --profile, and 1 process with
# --profile (its neighbour stage: the rebuilds that a deal replaces). Every run's peak
# resident memory, per rank, by /usr/bin/time.
#
# Writes $MDEM_BENCH_RESULTS (default bench/results)/mpi.md and mpi.json.
# Usage: bench/mpi_scaling.sh [BUILD_DIR]        (default build/release)
# Environment: ROUNDS (default 3), MPI_CASES ("N:steps ...", default "200000:500 2000000:200"),
# MPI_SWEEP_RANKS (default "2 3 4"; empty: no sweep), MDEM_BENCH_CORE (default 1).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
build="${1:-$root/build/release}"
case "$build" in /*) ;; *) build="$root/$build" ;; esac
tool="$build/bench/mdem_bench_case"
results="${MDEM_BENCH_RESULTS:-$here/results}"
rounds="${ROUNDS:-3}"
cases="${MPI_CASES:-200000:500 2000000:200}"
sweep="${MPI_SWEEP_RANKS-2 3 4}"
core="${MDEM_BENCH_CORE:-1}"
[ "$core" -ge "$(nproc)" ] && core=$(($(nproc) - 1))
for exe in "$tool" /usr/bin/time; do
    [ -x "$exe" ] || { echo "mpi_scaling.sh: $exe not found" >&2; exit 1; }
done
command -v mpirun > /dev/null || { echo "mpi_scaling.sh: no mpirun" >&2; exit 1; }
mpirun_args=(--oversubscribe)
[ "$(id -u)" -eq 0 ] && mpirun_args+=(--allow-run-as-root)

work="$build/bench/mpi_work"
mkdir -p "$work" "$results"
raw="$work/raw.jsonl"
: > "$raw"
started="$(date -u '+%Y-%m-%d %H:%M UTC')"
load_before="$(cut -d' ' -f1-3 /proc/loadavg)"
"$tool" tile > /dev/null # the strip deposited once, before any timing
host="$(taskset -c "$core" "$tool" host)"

# run LABEL THREADS RANKS ARGS...: one run; its JSON line with the label, the threads and each
# rank's peak resident memory (kB) appended to $raw.
run() {
    local label="$1" threads="$2" ranks="$3" out
    shift 3
    rm -f "$work"/rss.*
    if [ "$ranks" = 1 ]; then
        local pin=()
        [ "$threads" = 1 ] && pin=(taskset -c "$core")
        out="$(OMP_NUM_THREADS=$threads /usr/bin/time -f %M -o "$work/rss.0" "${pin[@]}" "$tool" time "$@")"
    else
        local bind=(--bind-to core)
        [ "$ranks" -gt "$(nproc)" ] && bind=(--bind-to none)
        out="$(OMP_NUM_THREADS=$threads mpirun "${mpirun_args[@]}" "${bind[@]}" -np "$ranks" \
            sh -c '/usr/bin/time -f %M -o "$0.$OMPI_COMM_WORLD_RANK" "$@"' "$work/rss" \
            "$tool" time "$@")"
    fi
    python3 - "$out" "$label" "$threads" "$ranks" "$work" >> "$raw" <<'PY'
import json, sys
d = json.loads(sys.argv[1])
d["label"], d["threads"], ranks, work = sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
d.setdefault("ranks", 1)
d["peak_rss_kb"] = [int(open(f"{work}/rss.{r}").read().split()[-1]) for r in range(ranks)]
print(json.dumps(d))
PY
}

for r in $(seq 1 "$rounds"); do
    for c in $cases; do
        n="${c%%:*}" steps="${c##*:}"
        for kind in bonded unbonded; do
            args=(--disks "$n" --kind "$kind" --steps "$steps")
            run "1 rank, 1 thread" 1 1 "${args[@]}"
            run "2 ranks" 1 2 "${args[@]}"
            run "1 rank, 2 threads" 2 1 "${args[@]}"
        done
    done
    echo "   round $r of $rounds done"
done
if [ -n "$sweep" ]; then
    for c in $cases; do
        n="${c%%:*}" steps="${c##*:}"
        args=(--disks "$n" --kind bonded --steps "$steps" --profile)
        run "profile" 1 1 "${args[@]}"
        for p in $sweep; do
            run "sweep" 1 "$p" "${args[@]}"
        done
    done
fi

python3 - "$raw" "$results" "$started" "$load_before" "$host" "$rounds" "$core" <<'PY'
import json, statistics, sys
raw, results, started, load, host, rounds, core = sys.argv[1:]
host = json.loads(host)
rows = [json.loads(l) for l in open(raw) if l.strip()]
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "unknown")
med = statistics.median
L = ["# mdem across MPI processes", "",
     f"- date: {started}; CPU: {cpu} ({len(open('/proc/cpuinfo').read().split('processor')) - 1} cores); load average at the start: {load}",
     f"- the host's speed at the start (`mdem_bench_case host`, core {core}): {host['multiply_adds_g_per_s']:.2f} G multiply-adds/s, "
     f"a 64 MB copy at {host['copy_gb_per_s']:.1f} GB/s",
     f"- median of {rounds} alternating rounds; 1 rank, 1 thread: pinned to core {core}; 2 ranks: one thread each, "
     "`mpirun --bind-to core`; the steps timed between two barriers",
     "- deal: the redistribution at each rebuild of the neighbour list (records all-to-all, the local world restored, "
     "its list found, the ghosts' requests all-to-all), seconds per deal, the slower rank's",
     "",
     "| disks | step | steps | run | particle-steps/s (median) | ns/particle-step | x 1 rank | rebuilds | deal s each | deal share of the window | skin test s | ghost update s | CPU use | peak RSS per rank (GB) |",
     "|---:|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
timed = [r for r in rows if r["label"] not in ("sweep", "profile")]
groups = {}
for r in timed:
    groups.setdefault((r["disks"], r["kind"], r["label"]), []).append(r)
order = ["1 rank, 1 thread", "2 ranks", "1 rank, 2 threads"]
for (n, kind, label) in sorted(groups, key=lambda k: (k[0], k[1], order.index(k[2]))):
    g = groups[(n, kind, label)]
    v = med(x["particle_steps_per_second"] for x in g)
    one = med(x["particle_steps_per_second"] for x in groups.get((n, kind, order[0]), g))
    pr = [x.get("per_rank") for x in g]
    if pr[0]:
        deal = med(max(p["deal_seconds"]) / max(1, x["rebuilds"]) for p, x in zip(pr, g))
        share = med(max(p["deal_seconds"]) / x["seconds"] for p, x in zip(pr, g))
        skin = med(max(p["skin_test_seconds"]) for p in pr)
        ghost = med(max(p["ghost_update_seconds"]) for p in pr)
        dcol = f"{deal:.3f} | {100 * share:.0f} % | {skin:.3f} | {ghost:.3f}"
    else:
        dcol = "- | - | - | -"
    rss = "/".join(f"{k / 1048576:.2f}" for k in g[-1]["peak_rss_kb"])
    L.append(f"| {n:,} | {kind} | {g[0]['steps']} | {label} | {v / 1e6:.2f} M | {1e9 / v:.1f} | {v / one:.2f} | "
             f"{med(x['rebuilds'] for x in g):.0f} | {dcol} | {100 * med(x['cpu_use'] for x in g):.0f} % | {rss} |")
L.append("")
ke = {}
for r in rows:
    ke.setdefault((r["disks"], r["kind"], r["steps"]), set()).add(r["kinetic_energy"])
L.append("Kinetic energy at the end, every run of a case (1 rank, 2 ranks, 2 threads, the sweep): "
         + "; ".join(f"{n:,} {kind}: {'one value, ' + repr(next(iter(v))) if len(v) == 1 else 'DIFFER: ' + repr(sorted(v))}"
                     for (n, kind, s), v in sorted(ke.items())))
L.append("")
sw = [r for r in rows if r["label"] == "sweep"]
prof = {r["disks"]: r for r in rows if r["label"] == "profile"}
if sw:
    L += ["Traffic against the slab's size (bonded; ranks beyond the cores: times not meaningful). Per rank: the mean "
          "(and the largest) of the ranks; bytes and messages sent per step by the ghosts' updates; deal bytes sent per deal.", "",
          "| disks | ranks | own disks per rank | ghosts per rank | ghost fraction | ghost bytes/step | messages/step | deals/step | deal bytes per deal | collectives/step | deal s each (slowest rank) | serial rebuild s each | peak RSS per rank (GB) |",
          "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in sorted(sw, key=lambda r: (r["disks"], r["ranks"])):
        p = r["per_rank"]
        mean = lambda k: statistics.mean(p[k])
        both = lambda k, f: f"{mean(k):{f}} ({max(p[k]):{f}})"
        deal = max(p["deal_seconds"]) / max(1, r["rebuilds"])
        s = prof.get(r["disks"])
        serial = f"{s['stage_seconds']['neighbours'] / max(1, s['rebuilds']):.3f}" if s else "-"
        rss = "/".join(f"{k / 1048576:.2f}" for k in r["peak_rss_kb"])
        L.append(f"| {r['disks']:,} | {r['ranks']} | {both('own', '.0f')} | {both('ghosts', '.0f')} | {both('ghost_fraction', '.2e')} | "
                 f"{both('ghost_bytes_per_step', '.0f')} | {both('ghost_messages_per_step', '.1f')} | {mean('deals_per_step'):.4f} | "
                 f"{both('bytes_per_deal', '.0f')} | {mean('collectives_per_step'):.1f} | {deal:.3f} | {serial} | {rss} |")
    L.append("")
    L.append("The serial rebuild: the 1-rank run's neighbour stage (skin tests and rebuilds) per rebuild, with --profile.")
    L.append("")
text = "\n".join(L) + "\n"
open(f"{results}/mpi.md", "w").write(text)
json.dump(rows, open(f"{results}/mpi.json", "w"), indent=1)
print(text)
PY
echo "mpi_scaling.sh: wrote $results/mpi.md"
