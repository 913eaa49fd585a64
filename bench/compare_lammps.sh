#!/usr/bin/env bash
# mdem side by side with LAMMPS granular on the same packing (bench/README.md).
#
# For 2e4 and 2e5 disks: builds the benchmark packing (bench/packing.hpp: the deposited strip
# tiled side by side) with mdem_bench_case, exports it as a LAMMPS data file with a LAMMPS
# input of the same case (pair_style gran/hooke/history and fix wall/gran with mdem's k_n,
# k_s, damping and friction, the rough floor frozen, gravity, dt = 2e-4 s, skin 0.025 m,
# right wall removed at t = 0: bench/export_lammps.cpp says how each is matched), then runs
# the same number of steps in both codes and prints particle-steps per second and the ratio.
# LAMMPS runs on 1 process (pinned to the same core as mdem) and on 2 MPI processes; mdem on 1
# thread (pinned, OMP_NUM_THREADS=1), on 2 OpenMP threads (OMP_NUM_THREADS=2;
# MDEM_THREADS_ROWS=0 skips them) and on 2 MPI ranks of one thread each (mpirun --bind-to core,
# the world cut in two slabs: bench/README.md, "Across processes (MPI)"; MDEM_RANKS_ROWS=0
# skips them). The bonded mdem step is compared with
# unbonded LAMMPS granular, the closest LAMMPS runs here (its granular styles have no
# breakable bond of the paper's kind).
#
# Runs alternate (mdem bonded, mdem unbonded, each on 1 thread, 2 threads and 2 ranks; LAMMPS
# 1 process, LAMMPS 2 processes), ROUNDS times; medians are reported. Writes bench/results/lammps.md and lammps.json.
#
# Usage: bench/compare_lammps.sh [BUILD_DIR]        (default build/release)
# Environment: ROUNDS (default 3), MDEM_BENCH_CORE (default 1), MDEM_BENCH_RESULTS (default
# bench/results), LAMMPS_CASES ("N:steps ...",
# default "20000:2000 200000:500"). MDEM_BENCH_PACKING=FILE compares on that packing instead
# (an assembly CSV, as `mdem pack` writes it; MDEM_BENCH_PACKING_WIDTH its box width, default
# its rightmost disk edge; MDEM_BENCH_PACKING_STEPS, default 2000): one case; give it its own
# MDEM_BENCH_RESULTS to keep the benchmark's tables.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
build="${1:-$root/build/release}"
case "$build" in /*) ;; *) build="$root/$build" ;; esac
tool="$build/bench/mdem_bench_case"
results="${MDEM_BENCH_RESULTS:-$here/results}"
rounds="${ROUNDS:-3}"
cases="${LAMMPS_CASES:-20000:2000 200000:500}"
cores="$(nproc)"
core="${MDEM_BENCH_CORE:-1}"
[ "$core" -ge "$cores" ] && core=$((cores - 1))

if [ ! -x "$tool" ]; then
    echo "compare_lammps.sh: $tool not found: build first (make build)" >&2
    exit 1
fi

# Debian's LAMMPS (with the GRANULAR package and Open MPI) when it is missing.
lmp="$(command -v lmp || command -v lmp_serial || true)"
if [ -z "$lmp" ]; then
    echo "compare_lammps.sh: installing Debian's lammps"
    SUDO=""
    [ "$(id -u)" -ne 0 ] && SUDO=sudo
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq lammps
    lmp="$(command -v lmp || command -v lmp_serial)"
fi
lmp_help="$("$lmp" -h)"
if ! grep -q "gran/hooke/history" <<< "$lmp_help"; then
    echo "compare_lammps.sh: $lmp has no pair_style gran/hooke/history (GRANULAR package)" >&2
    exit 1
fi
lmp_version="$(sed -n 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - //p' <<< "$lmp_help" | head -1)"
mpirun_args=(-np 2)
if mpirun --version 2>&1 | grep -i "open mpi" > /dev/null; then
    [ "$(id -u)" -eq 0 ] && mpirun_args+=(--allow-run-as-root)
fi

work="$build/bench/lammps_work"
mkdir -p "$work" "$results"
raw="$work/raw.jsonl"
: > "$raw"
load_before="$(cut -d' ' -f1-3 /proc/loadavg)"
started="$(date -u '+%Y-%m-%d %H:%M UTC')"
# The host's speed at the start (arithmetic and a memory copy, on the pinned core): on a
# virtual machine it moves from hour to hour, and the tables with it.
host="$(taskset -c "$core" "$tool" host)"

# Runs LAMMPS in $1 (the case directory) with $2 steps, $3 processes; appends a JSON line.
run_lammps() {
    local dir="$1" steps="$2" procs="$3" n="$4" out
    if [ "$procs" = 1 ]; then
        out="$(cd "$dir" && taskset -c "$core" "$lmp" -in in.lammps -var steps "$steps" -log none -nocite)"
    else
        out="$(cd "$dir" && mpirun "${mpirun_args[@]}" "$lmp" -in in.lammps -var steps "$steps" -log none -nocite)"
    fi
    echo "$out" > "$dir/lammps_${procs}p.txt"
    python3 - "$n" "$steps" "$procs" "$dir/lammps_${procs}p.txt" >> "$raw" <<'PY'
import json, re, sys
n, steps, procs, path = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
text = open(path).read()
m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", text)
if not m or int(m.group(3)) != steps:
    sys.exit(f"compare_lammps.sh: no 'Loop time' for {steps} steps in {path}")
sec = float(m.group(1))
mass = re.search(r"MASS_CHECK lammps ([0-9.eE+-]+) mdem ([0-9.eE+-]+)", text)
if not mass or abs(float(mass.group(1)) / float(mass.group(2)) - 1) > 1e-6:
    sys.exit(f"compare_lammps.sh: LAMMPS's disk mass differs from mdem's in {path}")
ke = re.search(r"KE_END ([0-9.eE+-]+)", text)
builds = re.search(r"Neighbor list builds = (\d+)", text)
cpu = re.search(r"([0-9.]+)% CPU use", text)
print(json.dumps({"code": "lammps", "kind": "unbonded", "disks": n, "processes": procs,
                  "steps": steps, "seconds": sec, "atoms": int(m.group(4)),
                  "particle_steps_per_second": n * steps / sec,
                  "rebuilds": int(builds.group(1)) if builds else None,
                  "cpu_use": float(cpu.group(1)) / 100 if cpu else None,
                  "kinetic_energy": float(ke.group(1)) if ke else None}))
PY
}

packing_file="${MDEM_BENCH_PACKING:-}"
[ -n "$packing_file" ] && cases="file:${MDEM_BENCH_PACKING_STEPS:-2000}"
for c in $cases; do
    steps="${c##*:}"
    if [ -n "$packing_file" ]; then
        sel=(--packing "$packing_file")
        [ -n "${MDEM_BENCH_PACKING_WIDTH:-}" ] && sel+=(--width "$MDEM_BENCH_PACKING_WIDTH")
        dir="$work/file"
    else
        sel=(--disks "${c%%:*}")
        dir="$work/${c%%:*}"
    fi
    echo "== ${sel[*]}, $steps steps: preparing the packing and the LAMMPS case"
    "$tool" prepare "${sel[@]}" --out "$dir" > /dev/null # it writes $dir/case.json
    n="$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["disks"])' "$dir/case.json")"
    for r in $(seq 1 "$rounds"); do
        # A cache line's round trip between cores 0 and 1, before the round's runs: the cost of
        # each line that crosses between two threads, which moves with the host (README.md).
        if [ "$cores" -gt 1 ]; then
            python3 -c 'import json,sys; d=json.loads(sys.argv[1]); d["code"]="roundtrip"; d["disks"]=int(sys.argv[2]); print(json.dumps(d))' \
                "$("$tool" roundtrip)" "$n" >> "$raw"
        fi
        for kind in bonded unbonded; do
            # The output is kept and read after the run, never piped into a reader that
            # starts beside it: an interpreter starting up on a core takes it from the
            # threads (a quarter of a second of a python3 behind a shim slowed two-thread
            # runs of half a second by a third).
            out="$(OMP_NUM_THREADS=1 taskset -c "$core" "$tool" time "${sel[@]}" --kind "$kind" --steps "$steps")"
            python3 -c 'import json,sys; d=json.loads(sys.argv[1]); d["processes"]=1; print(json.dumps(d))' "$out" >> "$raw"
            if [ "$cores" -gt 1 ] && [ "${MDEM_THREADS_ROWS:-1}" = 1 ]; then
                out="$(OMP_NUM_THREADS=2 "$tool" time "${sel[@]}" --kind "$kind" --steps "$steps")"
                python3 -c 'import json,sys; d=json.loads(sys.argv[1]); d["processes"]=2; print(json.dumps(d))' "$out" >> "$raw"
            fi
            if [ "$cores" -gt 1 ] && [ "${MDEM_RANKS_ROWS:-1}" = 1 ]; then
                out="$(OMP_NUM_THREADS=1 mpirun "${mpirun_args[@]}" --bind-to core "$tool" time "${sel[@]}" --kind "$kind" --steps "$steps")"
                python3 -c 'import json,sys; d=json.loads(sys.argv[1]); d["processes"]=2; d["how"]="ranks"; print(json.dumps(d))' "$out" >> "$raw"
            fi
        done
        run_lammps "$dir" "$steps" 1 "$n"
        if [ "$cores" -gt 1 ]; then
            run_lammps "$dir" "$steps" 2 "$n"
        fi
        echo "   round $r of $rounds done"
    done
done
if [ -n "$packing_file" ]; then
    cp "$work/file/in.lammps" "$results/lammps_in_packing.lammps"
else
    # the 2e4 case's input, when this run had that case (not one left by an earlier run)
    case " $cases " in *" 20000:"*) cp "$work/20000/in.lammps" "$results/lammps_in_20000.lammps" ;; esac
fi

python3 - "$raw" "$results" "$started" "$load_before" "$lmp_version" "$core" "$rounds" \
    "$("$build/app/mdem" --version 2>/dev/null || echo mdem)" "${packing_file:-}" "$host" <<'PY'
import json, statistics, sys
raw, results, started, load, lmp_version, core, rounds, version, packing_file, host = sys.argv[1:]
host = json.loads(host)
rows = [json.loads(l) for l in open(raw) if l.strip()]
trips = [r for r in rows if r["code"] == "roundtrip"]
rows = [r for r in rows if r["code"] != "roundtrip"]
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "unknown")
groups = {}
for r in rows:
    # mdem on several processors: OpenMP threads, or MPI ranks ("how": "ranks"); LAMMPS: ranks
    r.setdefault("how", "ranks" if r["code"] == "lammps" or r["processes"] == 1 else "threads")
    groups.setdefault((r["disks"], r["code"], r["kind"], r["processes"], r["how"]), []).append(r)
med = {k: statistics.median(x["particle_steps_per_second"] for x in v) for k, v in groups.items()}
best = {k: max(x["particle_steps_per_second"] for x in v) for k, v in groups.items()}
L = ["# mdem and LAMMPS granular on the same packing", "",
     f"- date: {started}; {version}; LAMMPS {lmp_version} (Debian)",
     f"- CPU: {cpu}; 1-process runs pinned to core {core}; load average at the start: {load}",
     f"- the host's speed at the start (`mdem_bench_case host`, core {core}): {host['multiply_adds_g_per_s']:.2f} G multiply-adds/s,"
     f" a 64 MB copy at {host['copy_gb_per_s']:.1f} GB/s (this machine's speed moves from hour to hour: compare tables at similar values)",
     ("- packing: the deposited strip (bench/strip_packing.toml, 19758 disks) tiled side by side; right wall removed at t = 0;"
      if not packing_file else f"- packing: {packing_file} (MDEM_BENCH_PACKING); right wall removed at t = 0;"),
     "  Table 1's contact law, rough floor, gravity, dt = 2e-4 s, skin 0.025 m; both codes step the same disks",
     "  from rest for the same number of steps (bench/export_lammps.cpp: how the LAMMPS case is matched)",
     f"- median (and best) of {rounds} alternating rounds; particle-steps count the mobile disks (not the frozen floor grains)",
     "- CPU use: CPU time / wall time of the run, per process (LAMMPS's own figure); below 100 % the cores were",
     "  shared with other work and the rate is low by about that factor (MPI ranks suffer most: they wait on each other)",
     "- LAMMPS granular has no breakable bond of the paper's kind: the bonded mdem step (case b) is compared",
     "  with unbonded LAMMPS granular, the closest it runs here; mdem's rows: 1 thread pinned, 2 OpenMP",
     "  threads, and 2 MPI ranks of one thread (`mpirun --bind-to core`); LAMMPS: 1 and 2 MPI processes",
     "",
     "| code | step | disks | steps | processes / threads | particle-steps/s (median) | ns/particle-step | best | CPU use | ratio mdem/LAMMPS (medians) | neighbour builds | translational KE at the end (J/m) |",
     "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
for n in sorted({k[0] for k in groups}):
    lam = {p: med.get((n, "lammps", "unbonded", p, "ranks")) for p in (1, 2)}
    for key in sorted((k for k in groups if k[0] == n), key=lambda k: (k[1] != "mdem", k[2], k[3], k[4])):
        _, code, kind, procs, how = key
        v = med[key]
        g = groups[key]
        steps = g[0]["steps"]
        builds = statistics.median(x["rebuilds"] for x in g if x.get("rebuilds") is not None)
        ke = statistics.median(x["kinetic_energy"] for x in g if x.get("kinetic_energy") is not None)
        cpu = statistics.median(x["cpu_use"] for x in g if x.get("cpu_use") is not None)
        if code == "mdem":
            ratio = "; ".join(f"{v/lam[p]:.2f} vs {p} proc" for p in (1, 2) if lam.get(p))
        else:
            ratio = "-"
        label = f"{kind} (case {'b' if kind == 'bonded' else 'a'})" if code == "mdem" else "granular, unbonded"
        procs = f"{procs} {how}" if procs > 1 else procs
        L.append(f"| {code} | {label} | {n:,} | {steps} | {procs} | {v/1e6:.2f} M | {1e9/v:.1f} | "
                 f"{best[key]/1e6:.2f} M | {100*cpu:.0f} % | {ratio} | {builds:.0f} | {ke:.0f} |")
L.append("")
if trips:
    L.append("Two threads round by round: a cache line's round trip between cores 0 and 1 (`mdem_bench_case")
    L.append("roundtrip`) before the round, and the two-thread rate over the one-thread rate of that round:")
    L.append("")
    L.append("| disks | round | round trip (ns) | bonded 2 threads / 1 | unbonded 2 threads / 1 |")
    L.append("|---:|---:|---:|---:|---:|")
    for n in sorted({t["disks"] for t in trips}):
        rt = [t for t in trips if t["disks"] == n]
        def per_round(kind, procs):
            return [x["particle_steps_per_second"] for x in rows
                    if x["code"] == "mdem" and x["disks"] == n and x["kind"] == kind and x["processes"] == procs
                    and (procs == 1 or x["how"] == "threads")]
        b1, b2, u1, u2 = per_round("bonded", 1), per_round("bonded", 2), per_round("unbonded", 1), per_round("unbonded", 2)
        for i, t in enumerate(rt):
            rb = f"{b2[i] / b1[i]:.2f}x" if i < min(len(b1), len(b2)) else "-"
            ru = f"{u2[i] / u1[i]:.2f}x" if i < min(len(u1), len(u2)) else "-"
            L.append(f"| {n:,} | {i + 1} | {t['roundtrip_ns']:.0f} | {rb} | {ru} |")
    L.append("")
L.append("The bonded mdem step is compared with unbonded LAMMPS granular (the closest LAMMPS runs here).")
L.append("Raw runs: lammps.json; the LAMMPS input: "
         + ("lammps_in_packing.lammps." if packing_file else "of the 2e4 case, lammps_in_20000.lammps."))
text = "\n".join(L) + "\n"
open(f"{results}/lammps.md", "w").write(text)
json.dump(rows + trips, open(f"{results}/lammps.json", "w"), indent=1)
print(text)
PY
echo "compare_lammps.sh: wrote $results/lammps.md"
