#!/usr/bin/env bash
# Tests of mdem_bench_case's packing options: the benchmark packing or an assembly CSV
# (`--packing`, `--width`), bad input refused with exit code 2 and nothing written; and its
# host speed check.
# Usage: case_test.sh MDEM_BENCH_CASE SOURCE_DIR
set -uo pipefail
tool=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
export OMP_NUM_THREADS=1

refused() { # refused NEEDLE ARGS... : exit code 2, the message has NEEDLE, no directory
    local needle=$1; shift
    local out rc
    out=$("$tool" "$@" 2>&1); rc=$?
    [ $rc -eq 2 ] || fail "expected exit code 2, got $rc for: $* ($out)"
    grep -qF -- "$needle" <<<"$out" || fail "message lacks '$needle': $out"
    [ ! -e "$work/refused" ] || fail "output written for refused input: $*"
}

cliff="$src/examples/cliff_packing.csv"
refused "give --disks N or --packing FILE" time --kind unbonded --steps 1
refused "at least 1" time --disks 0 --steps 1
refused "excludes" time --disks 10 --packing "$cliff" --steps 1
refused "requires --packing" time --disks 10 --width 12 --steps 1
refused "does not exist" prepare --packing "$work/none.csv" --out "$work/refused"
refused "rightmost disk edge, 10" prepare --packing "$cliff" --width 5 --out "$work/refused"
printf 'x,z,r\n1,2\n' > "$work/bad.csv"
refused "bad.csv:2: expected 3 fields" prepare --packing "$work/bad.csv" --out "$work/refused"

# The cliff's own packing (772 disks in its 10 m box) stepped as given, and the LAMMPS case
# written for it.
out=$("$tool" time --packing "$cliff" --width 10 --kind unbonded --steps 20) || fail "time failed"
grep -q '"disks":772,' <<<"$out" || fail "time did not step the file's 772 disks: $out"
"$tool" prepare --packing "$cliff" --out "$work/case" > "$work/case.json" || fail "prepare failed"
for f in case.json lammps.data in.lammps; do
    [ -s "$work/case/$f" ] || fail "prepare wrote no $f"
done
grep -q '"disks": 772' "$work/case/case.json" || fail "case.json: $(cat "$work/case/case.json")"
grep -qF "\"packing\": \"$cliff\"" "$work/case/case.json" || fail "case.json names no packing"
# The default width is the packing's rightmost disk edge, a little past the box it settled in.
grep -q '"width": 10.00' "$work/case/case.json" || fail "default width: $(cat "$work/case/case.json")"
# The stall per frame: a frame every 10 steps, 3 frames timed, the run directory written.
out=$("$tool" frames --packing "$cliff" --width 10 --steps 20 --every 10 --out "$work/fr") ||
    fail "frames failed"
python3 -c 'import json,sys; d=json.loads(sys.argv[1]); assert d["frames"] == 3 and len(d["stalls_s"]) == 3 and d["finished"]' "$out" \
    || fail "frames: $out"
[ -s "$work/fr/snapshots/particles_000002.vtp" ] || fail "frames wrote no third frame"
# Across two processes (mpirun, when there is one): the same kinetic energy, to the bit, as
# one process, each rank's exchange reported; a subcommand other than `time` refused.
if command -v mpirun > /dev/null; then
    mpi=(mpirun --oversubscribe --allow-run-as-root -np 2)
    one=$("$tool" time --packing "$cliff" --width 10 --kind bonded --steps 40) || fail "time failed"
    two=$("${mpi[@]}" "$tool" time --packing "$cliff" --width 10 --kind bonded --steps 40) ||
        fail "time on 2 ranks failed: $two"
    python3 -c 'import json,sys
a, b = json.loads(sys.argv[1]), json.loads(sys.argv[2])
assert b["ranks"] == 2 and "ranks" not in a, (a, b)
for k in ("disks", "kinetic_energy", "max_speed", "breaks", "rebuilds", "pairs_per_disk", "bonds_per_disk"):
    assert a[k] == b[k], (k, a[k], b[k])
r = b["per_rank"]
assert sum(r["own"]) >= a["disks"], r["own"]  # and the floor of fixed disks
assert len(r["ghosts"]) == 2 and min(r["ghosts"]) > 0 and min(r["ghost_messages_per_step"]) == 1, r
assert r["collectives_per_step"] == [1.0, 1.0], r' "$one" "$two" || fail "2 ranks differ from 1: $one / $two"
    out=$("${mpi[@]}" "$tool" host 2>&1); rc=$?
    [ $rc -eq 2 ] && grep -qF "only \`time\` runs across processes" <<<"$out" ||
        fail "host under mpirun: exit code $rc: $out"
fi
# The host's speed: both figures there and positive.
out=$("$tool" host) || fail "host failed"
python3 -c 'import json,sys; d=json.loads(sys.argv[1]); assert d["multiply_adds_g_per_s"] > 0 and d["copy_gb_per_s"] > 0' "$out" \
    || fail "host: $out"
echo "ok"
