#!/usr/bin/env bash
# End-to-end tests of the mdem command: a run's outputs (read back with VTK), a packing
# saved and loaded reproducing a run bit for bit, and bad input refused with exit code 2
# and nothing written. Usage: cli_test.sh MDEM SOURCE_DIR CASE
set -uo pipefail
mdem=$1
src=$2
case_name=$3
py=/usr/bin/python3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

expect_refused() { # expect_refused NEEDLE ARGS... : exit code 2, message has NEEDLE, no output
    local needle=$1; shift
    local out rc
    out=$("$mdem" "$@" -o "$work/refused" 2>&1); rc=$?
    [ $rc -eq 2 ] || fail "expected exit code 2, got $rc for: $* ($out)"
    grep -qF -- "$needle" <<<"$out" || fail "message lacks '$needle': $out"
    [ ! -e "$work/refused" ] || fail "output written for refused input: $*"
    [ "$(grep -c . <<<"$out")" -eq 1 ] || fail "expected one line of error, got: $out"
}

case "$case_name" in
outputs)
    "$mdem" run "$src/tests/cli/data/tiny.toml" -o "$work/run" -q || fail "run failed"
    for f in scenario.toml summary.json timeseries.csv final.csv particles.pvd; do
        [ -s "$work/run/$f" ] || fail "missing $f"
    done
    $py "$src/tests/cli/check_vtk.py" "$work/run" || fail "VTK check"
    $py - "$work/run" <<'PY' || fail "summary/timeseries check"
import csv, json, sys, os
d = sys.argv[1]
s = json.load(open(os.path.join(d, "summary.json")))
for k in ["particles", "steps", "sim_time", "wall_seconds", "particle_steps_per_second",
          "kinetic_energy", "runout", "deposit_angle_deg"]:
    assert k in s, k
assert s["particles"] == 40, s["particles"]
assert s["steps"] == 1000, s["steps"]
assert abs(s["sim_time"] - 0.2) < 1e-9
rows = list(csv.DictReader(open(os.path.join(d, "timeseries.csv"))))
assert len(rows) == 21, len(rows)
assert {"time", "kinetic_energy", "contacts"} <= set(rows[0])
final = list(csv.DictReader(l for l in open(os.path.join(d, "final.csv")) if not l.startswith("#")))
assert len(final) == 40 and list(final[0]) == ["x", "z", "r", "vx", "vz", "omega"]
print("summary and time series ok")
PY
    # The resolved scenario runs again to the same result.
    "$mdem" run "$work/run/scenario.toml" -o "$work/again" -q || fail "rerun of scenario.toml"
    cmp -s "$work/run/final.csv" "$work/again/final.csv" || fail "resolved scenario differs"
    # Results are not overwritten silently.
    out=$("$mdem" run "$src/tests/cli/data/tiny.toml" -o "$work/run" -q 2>&1); rc=$?
    [ $rc -eq 2 ] && grep -q -- "--overwrite" <<<"$out" || fail "existing run dir not protected"
    "$mdem" run "$src/tests/cli/data/tiny.toml" -o "$work/run" -q --overwrite || fail "overwrite"
    ;;
packing_roundtrip)
    # A packing saved then loaded reproduces the run that packed it inline, bit for bit.
    "$mdem" pack "$src/tests/cli/data/tiny.toml" -o "$work/pack.csv" -q || fail "pack"
    "$mdem" run "$src/tests/cli/data/tiny.toml" -o "$work/inline" -q || fail "inline run"
    "$mdem" run "$src/tests/cli/data/tiny.toml" -o "$work/loaded" -q \
        --set packing.method=file --set "packing.file=$work/pack.csv" || fail "loaded run"
    cmp -s "$work/inline/final.csv" "$work/loaded/final.csv" || fail "final.csv differs"
    # A run's final.csv starts another run.
    "$mdem" run "$src/tests/cli/data/tiny.toml" -o "$work/next" -q --set packing.method=file \
        --set "packing.file=$work/inline/final.csv" --set box.remove=none --set box.right=false \
        || fail "run from final.csv"
    ;;
bad_input)
    t="$src/tests/cli/data/tiny.toml"
    printf '[contact]\nkn_typo = 5\n' >"$work/unknown.toml"
    expect_refused "contact.kn_typo" run "$work/unknown.toml"
    printf '[contact]\nkn = "stiff"\n' >"$work/type.toml"
    expect_refused "contact.kn" run "$work/type.toml"
    printf '[packing.radius]\nmin = -0.1\n' >"$work/neg.toml"
    expect_refused "packing.radius.min" run "$work/neg.toml"
    printf '[packing.radius]\nmin = 0.2\nmax = 0.1\nmean = 0.15\n' >"$work/minmax.toml"
    expect_refused "packing.radius" run "$work/minmax.toml"
    expect_refused "run.dt" run "$t" --set run.dt=0.002
    expect_refused "stability limit" run "$t" --set run.dt=0.002
    expect_refused "--set" run "$t" --set contact.friction_deg=abc
    expect_refused "cannot read" run "$work/missing.toml"
    printf '[run\n' >"$work/syntax.toml"
    expect_refused "syntax.toml:1" run "$work/syntax.toml"
    # A lattice above its limit is refused; --force runs it anyway, with a warning.
    expect_refused "stability limit" run "$t" --set packing.method=square --set run.dt=0.001
    out=$("$mdem" run "$t" -o "$work/forced" -q --force --set packing.method=square \
        --set run.dt=0.001 --set run.duration=0.01 2>&1) || fail "--force did not run: $out"
    grep -q "warning" <<<"$out" || fail "--force gave no warning: $out"
    ;;
*)
    fail "unknown case $case_name"
    ;;
esac
echo "cli $case_name: ok"
