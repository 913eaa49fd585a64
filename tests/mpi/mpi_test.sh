#!/usr/bin/env bash
# Runs cut among processes (mpirun, parallel/piece.hpp) against the same runs on one: the
# golden states (tests/regression/golden_hashes.txt) on 1, 2, 3 and 4 ranks, with and without
# threads, in slabs and in grids, and every output file the same bytes as the run on one
# process; a stabilising stage cut among ranks; a run stopped on 2 ranks and resumed on 3;
# bad input refused once, with exit code 2; a rank killed mid-run taking the others down
# with it, its last checkpoint resuming to the same end. The 2-core test machine runs 4 ranks
# oversubscribed; as root, mpirun needs --allow-run-as-root (set here, not in users'
# commands). Usage: mpi_test.sh MDEM STATE_HASH SOURCE_DIR CASE
set -uo pipefail
mdem=$1
state_hash=$2
src=$3
case_name=$4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() {
    echo "FAIL: $*"
    exit 1
}
command -v mpirun >/dev/null || fail "no mpirun (make test installs openmpi-bin)"
# OpenMPI's own allocations are not ours to check under the sanitizers' leak checker.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
# Shared memory between the ranks without the kernel's cross-process copies, which a
# container may forbid (ptrace); the tests' messages are small.
export OMPI_MCA_btl_vader_single_copy_mechanism=none
mpi() { # mpi NP ARGS...: mdem ARGS on NP ranks, one thread each unless OMP_NUM_THREADS says
    local np=$1
    shift
    mpirun --oversubscribe --allow-run-as-root -np "$np" -x OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}" \
        -x ASAN_OPTIONS -x UBSAN_OPTIONS "$mdem" "$@"
}
golden() { grep "^$1 " "$src/tests/regression/golden_hashes.txt" | cut -d' ' -f2; }
# The outputs of two run directories are the same bytes, but for the wall time and the
# program's version in summary.json and scenario.toml.
same_outputs() {
    local a=$1 b=$2 f
    for f in $(cd "$a" && find . -type f ! -name summary.json ! -name scenario.toml | sort); do
        cmp -s "$a/$f" "$b/$f" || fail "$b/$f differs from $a/$f"
    done
    [ -f "$a/summary.json" ] || return 0
    /usr/bin/python3 - "$a/summary.json" "$b/summary.json" <<'PY' || fail "$b/summary.json differs from $a's"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for k in ("wall_seconds", "particle_steps_per_second", "git_hash"):
    a.pop(k, None); b.pop(k, None)
assert a == b, [k for k in a if a[k] != b.get(k)]
PY
}

# The golden scenarios, as golden_test.cpp runs them.
scenario_of() {
    case $1 in
    case_a_0.5s) echo "cliff_conventional.toml --set run.duration=0.5" ;;
    case_b_0.5s) echo "cliff_modified.toml --set run.duration=0.5" ;;
    case_c_0.5s) echo "cliff_earthquake.toml --set run.duration=0.5 --set shaking.frequency=2" ;;
    esac
}

case "$case_name" in
golden)
    for name in case_a_0.5s case_b_0.5s case_c_0.5s; do
        read -r file sets <<<"$(scenario_of $name)"
        # shellcheck disable=SC2086
        "$mdem" run "$src/examples/$file" $sets -o "$work/$name.1" -q || fail "$name on one process"
        want=$(golden $name)
        [ "$("$state_hash" "$work/$name.1/checkpoint.bin")" = "$want" ] || fail "$name: one process"
        for np in 1 2 3 4; do
            # shellcheck disable=SC2086
            mpi $np run "$src/examples/$file" $sets -o "$work/$name.np$np" -q || fail "$name on $np ranks"
            got=$("$state_hash" "$work/$name.np$np/checkpoint.bin")
            [ "$got" = "$want" ] || fail "$name on $np ranks: state $got, golden $want"
            same_outputs "$work/$name.1" "$work/$name.np$np"
        done
        # shellcheck disable=SC2086
        OMP_NUM_THREADS=2 mpi 2 run "$src/examples/$file" $sets --threads 2 -o "$work/$name.threads" -q ||
            fail "$name on 2 ranks of 2 threads"
        [ "$("$state_hash" "$work/$name.threads/checkpoint.bin")" = "$want" ] ||
            fail "$name on 2 ranks of 2 threads"
        same_outputs "$work/$name.1" "$work/$name.threads"
        # Grids of pieces: 2 x 2, and 3 layers along z.
        for grid in 4:2,2 3:1,3; do
            # shellcheck disable=SC2086
            mpi "${grid%%:*}" run "$src/examples/$file" $sets --processors "${grid#*:}" \
                -o "$work/$name.grid" -q || fail "$name on a grid ${grid#*:}"
            [ "$("$state_hash" "$work/$name.grid/checkpoint.bin")" = "$want" ] ||
                fail "$name on a grid ${grid#*:}"
            same_outputs "$work/$name.1" "$work/$name.grid"
            rm -rf "$work/$name.grid"
        done
        echo "$name: $want on 1 process, on 1, 2, 3, 4 ranks, 2 ranks x 2 threads, grids 2x2 and 1x3"
    done
    ;;
resume)
    # Stopped at half time on 2 ranks, resumed on 3: the run on one process, bit for bit.
    read -r file sets <<<"$(scenario_of case_b_0.5s)"
    # shellcheck disable=SC2086
    "$mdem" run "$src/examples/$file" $sets -o "$work/whole" -q || fail "one process"
    # shellcheck disable=SC2086
    mpi 2 run "$src/examples/$file" $sets -o "$work/cut" -q --stop-at 0.25 >/dev/null 2>&1
    [ $? -eq 4 ] || fail "the stop at 0.25 s on 2 ranks should exit with 4"
    [ -f "$work/cut/checkpoint.bin" ] && [ ! -f "$work/cut/summary.json" ] || fail "no checkpoint"
    mpi 3 run --resume "$work/cut" -q || fail "the resume on 3 ranks"
    [ "$("$state_hash" "$work/cut/checkpoint.bin")" = "$(golden case_b_0.5s)" ] || fail "resumed state"
    same_outputs "$work/whole" "$work/cut"
    ;;
stabilise)
    # A breakable stabilising stage stepped cut among the ranks, then the run.
    sets="--set stabilise.duration=0.2 --set stabilise.breakable=true --set run.duration=0.3"
    # shellcheck disable=SC2086
    "$mdem" run "$src/examples/cliff_modified.toml" $sets -o "$work/whole" -q || fail "one process"
    for grid in 2:2,1 3:1,3; do
        # shellcheck disable=SC2086
        mpi "${grid%%:*}" run "$src/examples/cliff_modified.toml" $sets --processors "${grid#*:}" \
            -o "$work/cut" -q || fail "on a grid ${grid#*:}"
        same_outputs "$work/whole" "$work/cut"
        rm -rf "$work/cut"
    done
    ;;
bad_input)
    # Every rank meets the bad key: exit code 2, one line said (by rank 0), nothing written.
    out=$(mpi 2 run "$src/examples/cliff_conventional.toml" --set contact.friction_deg=-3 \
        -o "$work/refused" 2>&1)
    rc=$?
    [ $rc -eq 2 ] || fail "expected exit code 2, got $rc: $out"
    [ "$(grep -c 'mdem: error' <<<"$out")" -eq 1 ] || fail "expected one error line: $out"
    grep -q "friction_deg" <<<"$out" || fail "the message does not name the key: $out"
    [ ! -e "$work/refused" ] || fail "output written for refused input"
    # A results directory is never replaced without --overwrite.
    mkdir -p "$work/taken" && echo keep >"$work/taken/summary.json"
    out=$(mpi 2 run "$src/examples/cliff_conventional.toml" -o "$work/taken" 2>&1)
    [ $? -eq 2 ] || fail "an existing run directory was not refused: $out"
    [ "$(cat "$work/taken/summary.json")" = keep ] || fail "an existing run was overwritten"
    # A grid that is not the processes'.
    out=$(mpi 4 run "$src/examples/cliff_conventional.toml" --processors 3,1 -o "$work/refused" 2>&1)
    [ $? -eq 2 ] || fail "--processors 3,1 on 4 ranks was not refused: $out"
    grep -q -- "--processors 3,1: 3 pieces for 4 processes" <<<"$out" || fail "message: $out"
    [ ! -e "$work/refused" ] || fail "output written for a refused grid"
    ;;
rank_killed)
    # A rank killed mid-run: mpirun takes the others down, the checkpoint written before stays
    # whole, and the run resumed from it on 2 ranks ends as the run on one process.
    sets="--set run.duration=3 --set output.checkpoint_every=0.25 --set output.vtk=false"
    # shellcheck disable=SC2086
    "$mdem" run "$src/examples/cliff_modified.toml" $sets -o "$work/whole" -q || fail "one process"
    # shellcheck disable=SC2086
    mpi 2 run "$src/examples/cliff_modified.toml" $sets -o "$work/cut" -q >"$work/log" 2>&1 &
    launcher=$!
    for _ in $(seq 300); do
        [ -f "$work/cut/checkpoint.bin" ] && break
        sleep 0.05
    done
    [ -f "$work/cut/checkpoint.bin" ] || fail "no checkpoint within 15 s"
    victim=$(pgrep -f -- "-o $work/cut" | grep -v "^$launcher\$" | while read -r p; do
        [ "$(cat /proc/"$p"/comm 2>/dev/null)" = mdem ] && echo "$p"
    done | tail -1)
    [ -n "$victim" ] || fail "no rank to kill"
    kill -9 "$victim"
    wait $launcher
    rc=$?
    [ $rc -ne 0 ] || fail "the run went on without a rank"
    [ ! -f "$work/cut/summary.json" ] || fail "the run finished before its rank was killed"
    "$state_hash" "$work/cut/checkpoint.bin" >/dev/null || fail "the last checkpoint does not read"
    mpi 2 run --resume "$work/cut" -q || fail "the resume after a lost rank"
    [ "$("$state_hash" "$work/cut/checkpoint.bin")" = "$("$state_hash" "$work/whole/checkpoint.bin")" ] ||
        fail "the resumed run ends elsewhere than the run on one process"
    cmp -s "$work/whole/final.csv" "$work/cut/final.csv" || fail "final.csv differs"
    ;;
*)
    fail "unknown case $case_name"
    ;;
esac
echo "ok: $case_name"
