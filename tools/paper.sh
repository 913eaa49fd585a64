#!/usr/bin/env bash
# `make paper`: regenerates the paper's whole study from nothing. One packing (gravity
# deposition, examples/cliff_packing.toml) shared by every case; the five cases of the
# paper; a two-point stiffness study of the 45 deg bank, a strength study of case b and a
# frequency study of case c; the figures at the paper's times; and docs/paper-results.md,
# which compares every number with the paper's. Usage: tools/paper.sh MDEM_BINARY
set -euo pipefail
cd "$(dirname "$0")/.."
mdem=${1:-build/release/app/mdem}
out=${PAPER_OUT:-runs/paper}
py=/usr/bin/python3
mkdir -p "$out"

echo "== packing"
"$mdem" pack examples/cliff_packing.toml -o "$out/cliff_packing.csv" --overwrite -q
packing=(--set "packing.file=$PWD/$out/cliff_packing.csv")

run() { # run NAME EXAMPLE [--set ...]
    local name=$1 example=$2
    shift 2
    echo "== run $name"
    "$mdem" run "examples/$example.toml" -o "$out/$name" --overwrite -q "${packing[@]}" "$@"
}
run case_a cliff_conventional
run case_b cliff_modified
run case_c cliff_earthquake
run bank45 bank45
run bank30 bank30
# The banks without shaking and under 200 gal, where 800 gal destroys both networks.
for a in 45 30; do
    run "bank${a}_0gal" "bank$a" --set shaking.amplitude=0
    run "bank${a}_200gal" "bank$a" --set shaking.amplitude=2
done
# Softer and harder soil under 200 gal: the bond springs halved and doubled (Table 1:
# 1.2e6, 1.0e6 N/m).
run bank45_soft bank45 --set shaking.amplitude=2 --set bonds.kcn=6.0e5 --set bonds.kcs=5.0e5
run bank45_hard bank45 --set shaking.amplitude=2 --set bonds.kcn=2.4e6 --set bonds.kcs=2.0e6
# Case b with stronger bonds (C_DEM) and with a smaller fracture strain (DCR2): how the mode
# of the cracks depends on them.
run case_b_c1500 cliff_modified --set bonds.cohesion=1500
run case_b_c2000 cliff_modified --set bonds.cohesion=2000
run case_b_dcr1010 cliff_modified --set bonds.dcr2=1.01
run case_b_dcr1005 cliff_modified --set bonds.dcr2=1.005
# Case c at weaker shaking: where Table 1's network starts to survive the input.
run case_c_200gal cliff_earthquake --set shaking.amplitude=2
run case_c_400gal cliff_earthquake --set shaking.amplitude=4
# Case c's 800 gal at other frequencies (the paper gives none; ours is 2 Hz): the base moves
# A / (2 pi f)^2, 51 mm at 2 Hz and 2 mm at 10 Hz.
for f in 1 4 6 8 10 15 20; do
    run "case_c_${f}hz" cliff_earthquake --set "shaking.frequency=$f"
done
# The same studies with corotational bonds (bonds.frame): the option beside the paper's law
# in which a rigid rotation of a piece of the network loads none of its bonds.
corot=(--set bonds.frame=corotational)
run case_b_corot cliff_modified "${corot[@]}"
run case_c_corot cliff_earthquake "${corot[@]}"
for a in 45 30; do
    run "bank${a}_0gal_corot" "bank$a" "${corot[@]}" --set shaking.amplitude=0
    run "bank${a}_200gal_corot" "bank$a" "${corot[@]}" --set shaking.amplitude=2
    run "bank${a}_corot" "bank$a" "${corot[@]}"
done
run bank45_soft_corot bank45 "${corot[@]}" --set shaking.amplitude=2 --set bonds.kcn=6.0e5 \
    --set bonds.kcs=5.0e5
run bank45_hard_corot bank45 "${corot[@]}" --set shaking.amplitude=2 --set bonds.kcn=2.4e6 \
    --set bonds.kcs=2.0e6

render() { # render RUN NAME TIMES VIEWS [more options]
    local run_name=$1 title=$2 times=$3 views=$4
    shift 4
    echo "== render $run_name: $views at $times"
    rm -rf "$out/$run_name/figures"
    "$mdem" render "$out/$run_name" --times "$times" --views "$views" --name "$title" -q "$@"
}
render case_a "case a (conventional DEM)" 0.2,1,2,4 speed,displacement --plots --animate
render case_b "case b (modified DEM, DCR2 = 1.02)" 0.2,0.4,1,2,4 speed,displacement,bonds,cracks \
    --plots --animate
render case_c "case c (modified DEM, 800 gal)" 0,0.2,0.4,1,2,4 speed,displacement,bonds,cracks \
    --plots --animate
render bank45 "bank 45 deg (800 gal)" 0,0.5,1,2,4 speed,displacement,bonds,cracks --plots --animate
render bank30 "bank 30 deg (800 gal)" 0,0.5,1,2,4 speed,displacement,bonds,cracks --plots --animate
render bank45_200gal "bank 45 deg (200 gal)" 0.5,1,4 bonds,displacement
render bank30_200gal "bank 30 deg (200 gal)" 0.5,1,4 bonds,displacement
render bank45_soft "bank 45 deg, soft (k halved, 200 gal)" 4 displacement
render bank45_hard "bank 45 deg, hard (k doubled, 200 gal)" 4 displacement
render case_b_dcr1005 "case b, DCR2 = 1.005" 1 cracks
render case_c_10hz "case c, 800 gal at 10 Hz" 0,2,4 bonds
# Case b's cracks classed by the bond's state when it broke (stretched thin, compressed bold).
echo "== render case_b: cracks by state at 0.2,1"
rm -rf "$out/case_b_state"
"$mdem" render "$out/case_b" --times 0.2,1 --views cracks --crack-class state \
    --name "case b, by the bond's state" -o "$out/case_b_state/figures" -q
render case_b_corot "case b, corotational bonds" 0.2,1 cracks
render bank45_200gal_corot "bank 45 deg, corotational (200 gal)" 0.5,4 bonds,displacement
render bank30_200gal_corot "bank 30 deg, corotational (200 gal)" 0.5,4 bonds,displacement
render bank45_0gal_corot "bank 45 deg, corotational (no shaking)" 4 bonds
render bank45_soft_corot "bank 45 deg, corotational, soft (200 gal)" 4 displacement
render bank45_hard_corot "bank 45 deg, corotational, hard (200 gal)" 4 displacement

echo "== report"
$py tools/paper_report.py "$out" docs/paper-results.md
echo "The study is in $out; the report is docs/paper-results.md, its figures in docs/paper."
