#!/usr/bin/python3
"""Writes docs/paper-results.md from the runs of tools/paper.sh.

Every number in the report is measured here from the run directories (summary.json,
timeseries.csv, cracks.csv, the VTK frames); the paper's values are quoted beside them.
Usage: paper_report.py RUNS_DIR REPORT.md
"""

import csv
import json
import math
import shutil
import sys
import tomllib
from pathlib import Path

from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

RUNS = Path(sys.argv[1])
REPORT = Path(sys.argv[2])
FIG = "paper"  # figures, relative to the report


def summary(name):
    return json.load(open(RUNS / name / "summary.json"))


def shaking(name):
    """The run's [shaking] table, as the run wrote it (scenario.toml in its directory)."""
    with open(RUNS / name / "scenario.toml", "rb") as f:
        return tomllib.load(f)["shaking"]


def timeseries(name):
    return [{k: float(v) for k, v in row.items()}
            for row in csv.DictReader(open(RUNS / name / "timeseries.csv"))]


def cracks(name):
    path = RUNS / name / "cracks.csv"
    if not path.exists():
        return []
    return [dict(row, time=float(row["time"]), x=float(row["x"]), z=float(row["z"]),
                 strain=float(row["strain"]))
            for row in csv.DictReader(open(path))]


def at(series, t, key):
    """The value of `key` in the row nearest to time t."""
    return min(series, key=lambda r: abs(r["time"] - t))[key]


def snapshot(name, kind, index):
    """Frame `index` of a run's `kind` snapshots (particles, bonds) as vtkPolyData."""
    files = sorted((RUNS / name / "snapshots").glob(f"{kind}_*.vtp"))
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(str(files[index]))
    reader.Update()
    return reader.GetOutput()


def frame(name, index):
    """Positions and displacements of the mobile disks in particle frame `index`."""
    data = snapshot(name, "particles", index)
    points = data.GetPoints()
    disp = data.GetPointData().GetArray("displacement")
    fixed = data.GetPointData().GetArray("fixed")
    keep = [i for i in range(data.GetNumberOfPoints()) if fixed.GetValue(i) == 0]
    return [points.GetPoint(i) for i in keep], [disp.GetTuple3(i) for i in keep]


def crest_settlement(name):
    """Mean downward displacement at the end of the disks that started in the top 0.3 m of
    the bank's crest (left of the slope's upper edge)."""
    xyz, disp = frame(name, -1)
    start = [(p[0] - d[0], p[2] - d[2]) for p, d in zip(xyz, disp)]
    top = max(z for _, z in start)
    sel = [k for k, (x, z) in enumerate(start) if z > top - 0.3 and x < 4.0]
    return -sum(disp[k][2] for k in sel) / len(sel), len(sel)


def slide_head(name):
    """How far back the slide reached: the smallest starting x of the disks that started in
    the top 0.5 m of the bank and moved more than 0.05 m."""
    xyz, disp = frame(name, -1)
    start = [(p[0] - d[0], p[2] - d[2], (d[0] ** 2 + d[2] ** 2) ** 0.5) for p, d in zip(xyz, disp)]
    top = max(z for _, z, _ in start)
    moved = [x for x, z, u in start if z > top - 0.5 and u > 0.05]
    return min(moved) if moved else float("nan")


USED = []  # (run, file name) of every figure the report shows


def img(name, view, t, caption):
    png = f"{view}_t{t:.2f}.png"
    USED.append((name, png))
    return f"![{caption}]({FIG}/{name}_{png})"


def bond_figures(names, times, what=""):
    for name in names:
        for t in times:
            w(img(name, "bonds", t, f"{name}{what}, intact bonds at {t} s") + "\n")


def fmt(v, digits=1):
    return f"{v:.{digits}f}"


def crack_counts(cs, t):
    sel = [c for c in cs if c["time"] <= t + 1e-9]
    tension = sum(c["mode"] == "tension" for c in sel)
    return tension, len(sel) - tension


def by_state(cs):
    """Shear breaks of stretched bonds (eq. 16) and of compressed ones (eq. 15)."""
    shear = [c for c in cs if c["mode"] == "shear"]
    stretched = sum(c["strain"] >= 0.0 for c in shear)
    return stretched, len(shear) - stretched


cases = {
    "case_a": "a: conventional DEM",
    "case_b": "b: bonds, DCR2 = 1.02",
    "case_c": "c: bonds, DCR2 = 1.05, 800 gal",
    "bank45": "bank 45 deg, 800 gal",
    "bank30": "bank 30 deg, 800 gal",
}
paper_angle = {"case_a": "15", "case_b": "15", "case_c": "15", "bank45": "-", "bank30": "-"}
C_FREQUENCIES = (1, 4, 6, 8, 10, 15, 20)  # Hz, case c's 800 gal (tools/paper.sh)
STUDIES = ["bank45_soft", "bank45_hard", "case_b_c1500", "case_b_c2000", "case_b_dcr1010",
           "case_b_dcr1005", "bank45_0gal", "bank30_0gal", "bank45_200gal", "bank30_200gal",
           "case_c_200gal", "case_c_400gal"] + [f"case_c_{f}hz" for f in C_FREQUENCIES] + [
           "case_b_corot", "case_c_corot", "bank45_0gal_corot", "bank30_0gal_corot",
           "bank45_200gal_corot", "bank30_200gal_corot", "bank45_corot", "bank30_corot",
           "bank45_soft_corot", "bank45_hard_corot"]
S = {name: summary(name) for name in list(cases) + STUDIES}
T = {name: timeseries(name) for name in S}
C = {name: cracks(name) for name in S}
cliff_disks = S["case_a"]["particles"]

out = []
w = out.append
w("# The paper's studies, reproduced")
w("")
w("This page is written by `make paper` (tools/paper.sh, tools/paper_report.py): one "
  "packing by gravity deposition, the paper's five cases from it, small parameter studies "
  "(stiffness, strength, shaking), the figures at the paper's times and every number below, "
  "measured from the "
  "runs. Where our results differ from the paper's, the difference is stated and what we "
  "think causes it.")
w("")
w(f"All runs use Table 1 (docs/scenario.md) except the time step, dt = "
  f"{S['case_a']['dt'] * 1e3:g} ms instead of 1 ms: Table 1's step is above the explicit "
  f"stability limit of this contact law with the damping that e = 0.2 needs "
  f"(docs/physics.md; the check gives {S['case_a']['stability_limit_dt'] * 1e3:.3f} ms for "
  f"this packing). The cliff packing holds {cliff_disks} disks (10 m x 3 m, Table 1's "
  f"radii; SPEC.md explains why not 1000). The floor is rough (a row of fixed disks) in "
  f"every case: on a flat floor round disks without rolling resistance roll away "
  f"(docs/physics.md gives the numbers). The shaking is 800 gal at 2 Hz (the paper gives "
  f"no frequency), the disks touching the floor inside the box moving with the base.")
w("")
w("## The numbers at 4 s")
w("")
w("| case | disks | deposit angle (deg) | paper | runout (m) | cracks tension / shear | "
  "blocks (>= 10 disks) | largest block | displaced (> 0.05 m) |")
w("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for name, label in cases.items():
    s = S[name]
    bonded = s["bonds_formed"] > 0
    w(f"| {label} | {s['particles']} | {fmt(s['deposit_angle_deg'])} | {paper_angle[name]} | "
      f"{fmt(s['runout'], 2)} | "
      + (f"{s['cracks_tension']} / {s['cracks_shear']}" if bonded else "-") + " | "
      + (f"{s['blocks']}" if bonded else "- (no bonds)") + " | "
      + (f"{100 * s['largest_block_fraction']:.0f} %" if bonded else "-") + " | "
      f"{100 * s['displaced_fraction']:.0f} % |")
w("")
w("The deposit angle is a least-squares line through the free surface of the deposit "
  "(docs/physics.md, \"Deposit angle\"); over four packing seeds it spreads by about 2 deg "
  "for case a (tests/regression/dt_convergence_test.cpp).")
w("")

# Case a
a = S["case_a"]
w("## Case a: conventional DEM")
w("")
w(img("case_a", "speed", 1.0, "case a, speed at 1 s") + "\n")
w(img("case_a", "speed", 4.0, "case a, speed at 4 s") + "\n")
w(f"The cliff collapses at once when the right wall goes: the front falls and the inner "
  f"part rolls down after it, as in the paper's Fig. 7. At 4 s the deposit slopes at "
  f"{fmt(a['deposit_angle_deg'])} deg against the paper's 15 deg (phi = 11 deg); the "
  f"kinetic energy left is {a['kinetic_energy']:.0f} J/m, the deposit is nearly at rest. "
  f"The difference of {fmt(15 - a['deposit_angle_deg'])} deg is within the scatter of "
  f"the random packing and of the floor's roughness (the paper does not say how rough its "
  f"floor was: on a flat floor our deposit angle falls to about 9 deg). As in the paper, "
  f"no block can be told from the flow: without bonds there is no structure to keep "
  f"disks together.")
w("")

# Case b
b = S["case_b"]
cb = C["case_b"]
w("## Case b: the modified DEM, DCR2 = 1.02")
w("")
for t in (0.2, 0.4, 1.0):
    w(img("case_b", "cracks", t, f"case b, cracks at {t} s") + "\n")
rows = []
for t in (0.2, 0.4, 1.0, 4.0):
    te, sh = crack_counts(cb, t)
    rows.append(f"| {t:g} s | {te} | {sh} | {int(at(T['case_b'], t, 'bonds_intact'))} | "
                f"{int(at(T['case_b'], t, 'blocks'))} |")
w("| time | tension cracks | shear cracks | intact bonds | blocks |")
w("| --- | --- | --- | --- | --- |")
out.extend(rows)
w("")
first = sorted(cb, key=lambda c: c["time"])[:20]
if first:
    mean_x = sum(c["x"] for c in first) / len(first)
    w(f"The first cracks open at t = {first[0]['time']:.4f} s; the first twenty lie at "
      f"x = {mean_x:.1f} m on average, in the front part of the cliff (its face was at "
      f"x = 10 m), as in the paper. They spread back, join into lines between pieces of "
      f"intact network, and the front pieces slide away; at 4 s the back of the cliff is one "
      f"block of {100 * b['largest_block_fraction']:.0f} % of the disks, and the deposit "
      f"slopes at {fmt(b['deposit_angle_deg'])} deg (paper: 15 deg).")
w("")
tb, sb = crack_counts(cb, 4.0)
w(f"**Where we differ: the mode of the cracks.** The paper finds most cracks tensile; we "
  f"find {sb} of {tb + sb} in shear. We think this follows from Table 1's numbers with "
  f"the paper's own criteria, not from a slip in either. A bond breaks in tension when it "
  f"stretches by (DCR2 - 1) |d|, 0.02 x 0.2 m = 4 mm for two mean disks, a force of "
  f"k_cn x 4 mm = 4800 N; it breaks in shear when its tangential force reaches C_DEM "
  f"= 1000 N, a tangential displacement of C_DEM / k_cs = 1 mm. By eqs. 5-7 that "
  f"displacement is measured against the bond's initial direction d, so a rigid rotation "
  f"of a pair by 1 mm / 0.2 m = 0.005 rad (0.3 deg) already breaks it: a piece of the "
  f"cliff cannot tilt by a third of a degree without losing every bond inside it. Shear "
  f"thus needs a quarter of the displacement that tension needs, and in a collapsing, "
  f"tilting front shear comes first. The mode barely moves with the parameters:")
w("")
w("| case b with | tension cracks | shear cracks | blocks | largest block | deposit angle |")
w("| --- | --- | --- | --- | --- | --- |")
for name, label in (("case_b", "Table 1 (C_DEM = 1000 N, DCR2 = 1.02)"),
                    ("case_b_c1500", "C_DEM = 1500 N"), ("case_b_c2000", "C_DEM = 2000 N"),
                    ("case_b_dcr1010", "DCR2 = 1.01 (tension at 2 mm)"),
                    ("case_b_dcr1005", "DCR2 = 1.005 (tension at 1 mm)")):
    s_ = S[name]
    stands = s_["largest_block_fraction"] > 0.95
    w(f"| {label} | {s_['cracks_tension']} | {s_['cracks_shear']} | {s_['blocks']} | "
      f"{100 * s_['largest_block_fraction']:.0f} % | "
      + ("- (the cliff stands)" if stands else fmt(s_['deposit_angle_deg'])) + " |")
w("")
w("Even where tension breaks at the same displacement as shear (DCR2 = 1.005), shear "
  "cracks outnumber tension cracks; with C_DEM = 2000 N the cliff hardly breaks at all. "
  "Nor is it the rotation: with corotational bonds, which a rigid rotation does not load "
  f"(next sections), case b has {S['case_b_corot']['cracks_tension']} tension and "
  f"{S['case_b_corot']['cracks_shear']} shear cracks.")
w("")
w(img("case_b_dcr1005", "cracks", 1.0, "case b with DCR2 = 1.005, cracks at 1 s") + "\n")
st_b, co_b = by_state(cb)
w(f"**What the bonds were doing when they broke.** Of the {sb} shear cracks, {st_b} broke "
  f"while their bond was stretched (|b| > |d|: eq. 16, the branch without friction) and "
  f"{co_b} while it was compressed (eq. 15); `cracks.csv` keeps each bond's strain at the "
  f"break. So {st_b + tb} of the {tb + sb} cracks "
  f"({100 * (st_b + tb) / max(1, tb + sb):.0f} %) opened in bonds pulled apart: cracks "
  f"\"due to tension\" in that sense, as the paper says most of its were, and as its "
  f"conclusion describes (\"destroyed by the concentrated tensile force due to the "
  f"relative movement between two clusters\"). By the criterion that broke them, though, "
  f"they are shear cracks (the stretch stayed far below DCR2), and that is how our "
  f"crack maps draw them. The paper does not say which of the two it counted. Drawn by "
  f"the bond's state (`mdem render --crack-class state`: thin where the bond was "
  f"stretched, bold where compressed), the map of case b at 1 s:")
w("")
w(img("case_b_state", "cracks", 1.0, "case b, cracks by the bond's state at 1 s") + "\n")

# Case c
c = S["case_c"]
w("## Case c: the modified DEM under 800 gal")
w("")
for t in (0.0, 2.0, 4.0):
    w(img("case_c", "bonds", t, f"case c, intact bonds at {t} s") + "\n")
w("| time | tension cracks | shear cracks | intact bonds | blocks | largest block |")
w("| --- | --- | --- | --- | --- | --- |")
for t in (0.2, 0.4, 1.0, 2.0, 4.0):
    te, sh = crack_counts(C["case_c"], t)
    w(f"| {t:g} s | {te} | {sh} | {int(at(T['case_c'], t, 'bonds_intact'))} | "
      f"{int(at(T['case_c'], t, 'blocks'))} | "
      f"{100 * at(T['case_c'], t, 'largest_block_fraction'):.0f} % |")
w("")
w(f"**Where we differ.** In the paper's Fig. 10 most of the network still stands at 2 s "
  f"and the destroyed bonds line up into fracture lines between blocks that slide "
  f"progressively. Here the shaking breaks the network far faster: "
  f"{int(at(T['case_c'], 2.0, 'bonds_intact'))} of {c['bonds_formed']} bonds are intact "
  f"at 2 s and {c['bonds_intact']} at 4 s. The reason is the same as in case b, made "
  f"stronger: 800 gal at the base of a 3 m column of soil of bulk density about "
  f"1600 kg/m^3 asks for a shear stress of about 1600 x 3 x 8 = 38 kPa at its foot, about "
  f"7.7 kN on a bond 0.2 m apart, eight times C_DEM, if the whole column is to follow the "
  f"base; Table 1's bonds cannot carry that. The paper's figures suggest a weaker input, a "
  f"faster one (below), a stronger network, or an input applied differently (it says only "
  f"\"input from the bottom of the model\"). Weaker shaking, everything else equal:")
w("")
w("| case c at | intact bonds at 1 s | at 2 s | at 4 s | blocks at 4 s | largest block | "
  "displaced (> 0.05 m) |")
w("| --- | --- | --- | --- | --- | --- | --- |")
for name, label in (("case_c_200gal", "200 gal"), ("case_c_400gal", "400 gal"),
                    ("case_c", "800 gal (the paper's)")):
    s_ = S[name]
    w(f"| {label} | {int(at(T[name], 1.0, 'bonds_intact'))} | "
      f"{int(at(T[name], 2.0, 'bonds_intact'))} | {s_['bonds_intact']} | {s_['blocks']} | "
      f"{100 * s_['largest_block_fraction']:.0f} % | {100 * s_['displaced_fraction']:.0f} % |")
w("")
w("The same 800 gal at other frequencies (the paper gives none; ours is 2 Hz). The base "
  "then moves A / (2 pi f)^2 either way of where it started: 51 mm at 2 Hz, 2 mm at 10 Hz, "
  "against the 1 mm of tangential displacement (C_DEM / k_cs) that breaks a bond in shear:")
w("")
w("| 800 gal at | base displacement (mm) | intact bonds at 1 s | at 2 s | at 4 s | "
  "blocks at 4 s | largest block | displaced (> 0.05 m) | tension / shear cracks |")
w("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
freq_rows = sorted([(shaking(name)["frequency"], name)
                    for name in [f"case_c_{f}hz" for f in C_FREQUENCIES] + ["case_c"]])
for f, name in freq_rows:
    s_ = S[name]
    amp_mm = 1e3 * shaking(name)["amplitude"] / (2.0 * math.pi * f) ** 2
    w(f"| {f:g} Hz" + (" (ours)" if name == "case_c" else "") + f" | {amp_mm:.1f} | "
      f"{int(at(T[name], 1.0, 'bonds_intact'))} | {int(at(T[name], 2.0, 'bonds_intact'))} | "
      f"{s_['bonds_intact']} | {s_['blocks']} | {100 * s_['largest_block_fraction']:.0f} % | "
      f"{100 * s_['displaced_fraction']:.0f} % | {s_['cracks_tension']} / {s_['cracks_shear']} |")
w("")
# The lowest frequency from which most of the network stands at 2 s, as in the paper's Fig. 10.
standing = [f for f, name in freq_rows
            if at(T[name], 2.0, 'bonds_intact') > 0.5 * S[name]['bonds_formed']]
c10 = S["case_c_10hz"]
if standing and all(f in standing for f, _ in freq_rows if f >= min(standing)):
    w(f"From {min(standing):g} Hz up, most of the network still stands at 2 s.")
elif standing:
    w("Most of the network still stands at 2 s at " + ", ".join(f"{f:g}" for f in standing)
      + " Hz.")
else:
    w("At none of these frequencies does most of the network stand at 2 s.")
if 10 in standing:
    w(f"At 10 Hz "
      f"{int(at(T['case_c_10hz'], 2.0, 'bonds_intact'))} of {c10['bonds_formed']} bonds are "
      f"intact at 2 s and {c10['bonds_intact']} at 4 s, in {c10['blocks']} blocks of 10 "
      f"disks or more (the largest {100 * c10['largest_block_fraction']:.0f} % of the "
      f"disks). In the figures the erased bonds run in lines through the network, as in "
      f"the paper's Fig. 10:")
    w("")
    for t in (0.0, 2.0, 4.0):
        w(img("case_c_10hz", "bonds", t, f"case c at 10 Hz, intact bonds at {t} s") + "\n")
    w("The paper's picture of case c thus comes out of Table 1 with 800 gal when the input "
      "is fast enough that the base moves by a few millimetres, not by centimetres. We "
      "keep 2 Hz as the example (the frequency the project chose where the paper is "
      "silent) and show this study beside it rather than choosing the frequency that "
      "matches the figure.")
w("")

# Fig. 11
w("## Displaced particles (Fig. 11)")
w("")
for name in ("case_a", "case_b", "case_c"):
    w(img(name, "displacement", 4.0, f"{cases[name]}: displaced at 4 s") + "\n")
w(f"Disks moved more than 0.05 m by 4 s: {100 * S['case_a']['displaced_fraction']:.0f} % "
  f"in case a, {100 * S['case_b']['displaced_fraction']:.0f} % in case b, "
  f"{100 * S['case_c']['displaced_fraction']:.0f} % in case c. As in the paper's Fig. 11, "
  f"the secondary structure keeps the back of the cliff in place where the conventional "
  f"DEM lets the collapse reach further in; the shaking of case c moves almost everything.")
w("")

# Banks
w("## Banks of 45 and 30 deg")
w("")
w("Each bank is the cliff packing with the slope cut through its lower right corner, "
  "stabilised for up to 2 s with unbreakable bonds and no right wall, the bonds then made "
  "passive (re-referenced: SPEC.md and the scenario's `stabilise.rereference`), and shaken "
  "from t = 0.")
w("")
w("| bank | disks (of the cliff's) | paper | bonds broken at 1 s / 4 s: no shaking | 200 gal | 800 gal |")
w("| --- | --- | --- | --- | --- | --- |")
paper_keep = {"45": "848 of 1000 (85 %)", "30": "712 of 1000 (71 %)"}
def broken(name, t):
    return 100 * sum(crack_counts(C.get(name) or cracks(name), t)) / S[name]["bonds_formed"]
for a_ in ("45", "30"):
    n = f"bank{a_}"
    cells = [f"{broken(v, 1.0):.0f} % / {broken(v, 4.0):.0f} %"
             for v in (f"{n}_0gal", f"{n}_200gal", n)]
    w(f"| {a_} deg | {S[n]['particles']} of {cliff_disks} "
      f"({100 * S[n]['particles'] / cliff_disks:.0f} %) | {paper_keep[a_]} | " + " | ".join(cells) + " |")
w("")
def compare(t, frame=""):
    """(45 deg, 30 deg) bonds broken by t, without shaking, at 200 gal and at 800 gal."""
    return [(broken(f"bank45{v}{frame}", t), broken(f"bank30{v}{frame}", t))
            for v in ("_0gal", "_200gal", "")]
early, late = compare(1.0), compare(4.0)
sooner = all(a45 > a30 for a45, a30 in early[:2])
more = all(a45 > a30 for a45, a30 in late[:2])
w("The cut keeps as many disks as the paper's does (the paper's banks came from a cliff of "
  "1000 disks). "
  + ("The 45 deg bank breaks sooner than the 30 deg one: at 1 s it has lost more of its "
     "bonds without shaking and under 200 gal. " if sooner else
     "The 45 deg bank does not break sooner than the 30 deg one at 1 s. ")
  + ("By 4 s it has also lost more. " if more else
     f"**By 4 s, though, the two have lost about the same share** ({late[0][0]:.0f} % and "
     f"{late[0][1]:.0f} % without shaking, {late[1][0]:.0f} % and {late[1][1]:.0f} % under "
     f"200 gal), where the paper finds the 45 deg bank the more broken. The 30 deg slope "
     f"face is longer (from x = 4.8 m, against 7 m for the 45 deg cut) and exposes more of "
     f"its network; we have not verified that this is the cause. ")
  + "At 800 gal both networks are destroyed within a second, as in case c.")
w("")
bond_figures(("bank45_200gal", "bank30_200gal"), (0.5, 4.0))
w(f"**Where we differ.** Even without shaking, both banks lose bonds once they are made "
  f"passive ({broken('bank45_0gal', 4.0):.0f} % and {broken('bank30_0gal', 4.0):.0f} % by "
  f"4 s): a slope steeper than the friction angle (11 deg) stands on its bonds' forces "
  f"alone, and making the bonds passive takes those forces away at t = 0, after which "
  f"Table 1's C_DEM cannot carry the slope again without breaking. Keeping the forces "
  f"(`stabilise.rereference = false`) does not save it: the bonds that held the slope "
  f"during the stage already exceed C_DEM and break at the first step. The paper's banks "
  f"stand until shaken; with Table 1's bond strength and the paper's law ours do not. "
  f"With corotational bonds they do (next section): the slump of a passive bank turns "
  f"pieces of its network a little, and it is that turn, loading eq. 7's tangential "
  f"springs, that breaks them.")
w("")
bond_figures(("bank45", "bank30"), (1.0, 4.0), " at 800 gal")
soft, n_soft = crest_settlement("bank45_soft")
hard, n_hard = crest_settlement("bank45_hard")
base, _ = crest_settlement("bank45_200gal")
w("### Soft against hard soil")
w("")
w("The 45 deg bank under 200 gal with its bond springs halved (soft: k_cn = 6e5, "
  "k_cs = 5e5 N/m) and doubled (hard: 2.4e6, 2.0e6 N/m), everything else equal. "
  f"Settlement of the crest: the mean downward displacement at 4 s of the disks that "
  f"started in the top 0.3 m of the crest ({n_hard} disks):")
w("")
w("| bank 45 deg, 200 gal | k_cn (N/m) | crest settlement at 4 s (m) | bonds broken at 4 s |")
w("| --- | --- | --- | --- |")
for label, name, k, v in (("soft", "bank45_soft", "6.0e5", soft),
                          ("Table 1", "bank45_200gal", "1.2e6", base),
                          ("hard", "bank45_hard", "2.4e6", hard)):
    w(f"| {label} | {k} | {v:.3f} | {broken(name, 4.0):.0f} % |")
w("")
if soft > hard:
    w("The soft bank sinks deeper than the hard one, as the paper found.")
else:
    w("**Where we differ.** The soft bank does not sink deeper than the hard one. The "
      "stiffer network breaks more (a given displacement makes larger forces against the "
      "same C_DEM), and once broken the bank is a frictional granular slope whatever its "
      "bonds were, so the crest drops as far or further.")
w("")
w(img("bank45_soft", "displacement", 4.0, "soft bank, displaced at 4 s") + "\n")
w(img("bank45_hard", "displacement", 4.0, "hard bank, displaced at 4 s") + "\n")
w("")
# Where the banks' cracks open, and how they move
WINDOWS = ((0.0, 0.25), (0.25, 0.5), (0.5, 1.0), (1.0, 2.0), (2.0, 4.0))


def crack_heights(name):
    """Mean height of the first 20 cracks, and of the cracks of each time window (count, z)."""
    cs = sorted(C[name], key=lambda c: c["time"])
    first = cs[:20]
    z_first = sum(c["z"] for c in first) / len(first) if first else float("nan")
    rows = []
    for a, b in WINDOWS:
        sel = [c for c in cs if a <= c["time"] < b]
        rows.append((len(sel), sum(c["z"] for c in sel) / len(sel) if sel else float("nan")))
    return z_first, rows


bank_top = max(p_[2] for p_ in frame("bank45_200gal", 0)[0])
w("### Where the cracks open")
w("")
w(f"The height z of the cracks (the midpoints of the bonds that broke) above the floor, the "
  f"banks being {bank_top:.1f} m high: the mean of the first twenty, then the mean of those "
  f"that opened in each window of time (how many in brackets).")
w("")
w("| bank | first 20 | " + " | ".join(f"{a:g}-{b:g} s" for a, b in WINDOWS) + " |")
w("| --- | --- | " + " | ".join("---" for _ in WINDOWS) + " |")
climbs, low = [], []
for name, label in (("bank45_200gal", "45 deg, 200 gal"), ("bank30_200gal", "30 deg, 200 gal"),
                    ("bank45", "45 deg, 800 gal"), ("bank30", "30 deg, 800 gal"),
                    ("bank45_200gal_corot", "45 deg, 200 gal, corotational"),
                    ("bank30_200gal_corot", "30 deg, 200 gal, corotational")):
    z0, rows = crack_heights(name)
    w(f"| {label} | {z0:.2f} m | "
      + " | ".join(f"{z:.2f} m ({n})" if n else "- (0)" for n, z in rows) + " |")
    dense = [z for n, z in rows if n >= 10]
    climbs.append(len(dense) >= 2 and dense[-1] > dense[0])
    low.append(z0 < bank_top / 3.0)
w("")
if all(low) and all(climbs):
    w("In every bank the first cracks open in the lowest third of its height, and the "
      "cracks of the later windows open higher up than those of the first: they start in "
      "the lower part and climb, as the paper describes. (The corotational rows are the "
      "variant of the next section.)")
else:
    w(f"The first cracks open in the lowest third in {sum(low)} of {len(low)} banks, and the "
      f"later cracks open higher up than the early ones in {sum(climbs)} of {len(climbs)}. "
      f"(The corotational rows are the variant of the next section.)")
w("")


def bond_directions(name):
    """Unit vectors of the bonds in the run's first bond frame (snapshots/bonds_*.vtp)."""
    data = snapshot(name, "bonds", 0)
    pts, lines = data.GetPoints(), data.GetLines()
    conn = [int(lines.GetData().GetValue(k)) for k in range(lines.GetData().GetNumberOfValues())]
    out, k = [], 0
    while k < len(conn):  # cells stored as (count, ids...)
        a, b = pts.GetPoint(conn[k + 1]), pts.GetPoint(conn[k + conn[k]])
        dx, dz = b[0] - a[0], b[2] - a[2]
        length = math.hypot(dx, dz)
        out.append((dx / length, dz / length))
        k += conn[k] + 1
    return out


def share_along(vectors, angle_deg):
    """The share of the vectors within 30 deg of the down-slope direction of a bank."""
    t = (math.cos(math.radians(angle_deg)), -math.sin(math.radians(angle_deg)))
    near = sum(abs(x * t[0] + z * t[1]) > math.cos(math.radians(30.0)) for x, z in vectors)
    return near / len(vectors) if vectors else float("nan")


orient = []
for name, angle in (("bank45_200gal", 45.0), ("bank30_200gal", 30.0)):
    broken_dirs = [(float(c["nx"]), float(c["nz"])) for c in
                   csv.DictReader(open(RUNS / name / "cracks.csv"))]
    orient.append((name, 100 * share_along(bond_directions(name), angle),
                   100 * share_along(broken_dirs, angle)))
w("The paper also finds the cracks of the banks perpendicular to the slope. A crack across "
  "a line of broken bonds runs at right angles to them, so cracks perpendicular to the "
  "slope would break mostly bonds that lie along it. They do not here: within 30 deg of the "
  "slope lie "
  + " and ".join(f"{b:.0f} % of the broken bonds against {a:.0f} % of all bonds at the start "
                 f"({n.replace('_200gal', '')}, 200 gal)" for n, a, b in orient)
  + ". Whether the crack lines, as lines, run perpendicular to the slope would need them "
  "traced through the broken bonds, which this report does not do.")
w("")

# The corotational variant
w("## With corotational bonds")
w("")
w("The same studies with `bonds.frame = \"corotational\"`: each bond's neutral vector turns "
  "with the rotations of its two disks, so that a rigid rotation of a piece of the network "
  "loads none of its bonds, and the bonds make the torques that keep angular momentum "
  "(docs/physics.md, \"The corotational variant\"). It is an option beside the paper's law; "
  "the paper's own law stays the default and gives every number above. Where the paper "
  "says its secondary structure \"does not take into account the effect of the rotation "
  "of particles\", eq. 7 also counts the turning of a whole piece of network as shear; "
  "these runs show what changes when it does not.")
w("")
w("| bank | bonds broken at 1 s / 4 s: no shaking | 200 gal | 800 gal | crest settlement at "
  "4 s, 200 gal (m) |")
w("| --- | --- | --- | --- | --- |")
for a_ in ("45", "30"):
    n = f"bank{a_}"
    cells = [f"{broken(v, 1.0):.0f} % / {broken(v, 4.0):.0f} %"
             for v in (f"{n}_0gal_corot", f"{n}_200gal_corot", f"{n}_corot")]
    w(f"| {a_} deg | " + " | ".join(cells)
      + f" | {crest_settlement(f'{n}_200gal_corot')[0]:.3f} |")
w("")
c_early, c_late = compare(1.0, "_corot")[1], compare(4.0, "_corot")[1]  # 200 gal
stands = max(compare(4.0, "_corot")[0])
w((f"Without shaking both banks now stand: at most {stands:.0f} % of their bonds break by "
   if stands < 5.0 else
   f"**Even so, the banks do not stand without shaking**: up to {stands:.0f} % of their "
   f"bonds break by ")
  + f"4 s, against {broken('bank45_0gal', 4.0):.0f} % with the paper's law. Under 200 gal "
  + ("the 45 deg bank breaks sooner and more than the 30 deg one, as in the paper: "
     if c_early[0] > c_early[1] and c_late[0] > c_late[1] else
     "**the 45 deg bank does not break both sooner and more than the 30 deg one**: ")
  + f"{c_early[0]:.0f} % against {c_early[1]:.0f} % at 1 s, {c_late[0]:.0f} % "
  f"against {c_late[1]:.0f} % at 4 s. "
  + (f"At 800 gal both networks are still destroyed ({min(compare(4.0, '_corot')[2]):.0f} % "
     f"or more of the bonds), for the reason given for case c, which is a matter of "
     f"strength, not of rotation: " if min(compare(4.0, "_corot")[2]) > 90.0 else
     f"At 800 gal they lose {compare(4.0, '_corot')[2][0]:.0f} % and "
     f"{compare(4.0, '_corot')[2][1]:.0f} % of their bonds; ")
  + f"case c with corotational bonds keeps {S['case_c_corot']['bonds_intact']} of its "
  f"{S['case_c_corot']['bonds_formed']} bonds at 4 s.")
w("")
bond_figures(("bank45_200gal_corot", "bank30_200gal_corot"), (0.5, 4.0))
w(img("bank45_0gal_corot", "bonds", 4.0, "bank 45 deg, corotational, no shaking, at 4 s")
  + "\n")
soft_c, _ = crest_settlement("bank45_soft_corot")
hard_c, _ = crest_settlement("bank45_hard_corot")
base_c, _ = crest_settlement("bank45_200gal_corot")
w("Soft against hard soil, as above (the 45 deg bank under 200 gal, bond springs halved "
  "and doubled), with corotational bonds:")
w("")
w("| bank 45 deg, 200 gal, corotational | k_cn (N/m) | crest settlement at 4 s (m) | "
  "bonds broken at 4 s | displaced (> 0.05 m) | slide reaches back to x (m) |")
w("| --- | --- | --- | --- | --- | --- |")
heads = {}
for label, name, k, v in (("soft", "bank45_soft_corot", "6.0e5", soft_c),
                          ("Table 1", "bank45_200gal_corot", "1.2e6", base_c),
                          ("hard", "bank45_hard_corot", "2.4e6", hard_c)):
    heads[label] = slide_head(name)
    w(f"| {label} | {k} | {v:.3f} | {broken(name, 4.0):.0f} % | "
      f"{100 * S[name]['displaced_fraction']:.0f} % | {heads[label]:.1f} |")
w("")
w("The last column is how far back into the bank the slide reached: the smallest starting "
  "x of the disks that started in its top 0.5 m and moved more than 0.05 m (the slope's "
  "upper edge is at x = 7 m).")
w("")
monotone = soft_c > base_c > hard_c
w(("The soft bank sinks deeper than the hard one, and its slide reaches further back "
   f"({heads['soft']:.1f} m against {heads['hard']:.1f} m). " if soft_c > hard_c else
   "**The soft bank does not sink deeper than the hard one** even so. ")
  + ("The trend is monotone." if monotone else
     f"**The trend is not monotone, though**: the bank with Table 1's springs sinks most "
     f"({base_c:.3f} m); its slide reached back to x = {heads['Table 1']:.1f} m, into the "
     f"crest that the settlement measure averages over. One packing is one sample and a "
     f"slide is all or nothing, so a trend needs several packings per stiffness, which we "
     f"have not run."))
w("")
w(img("bank45_soft_corot", "displacement", 4.0, "soft bank, corotational, displaced at 4 s")
  + "\n")
w(img("bank45_hard_corot", "displacement", 4.0, "hard bank, corotational, displaced at 4 s")
  + "\n")
w(img("case_b_corot", "cracks", 1.0, "case b, corotational bonds, cracks at 1 s") + "\n")
w("")
w("## Animations")
w("")
w("Each run of the study has its animations in `runs/paper/<case>/figures/<view>.mp4` "
  "(speed, displacement, bonds, cracks) and its charts over time in "
  "`runs/paper/<case>/figures/plot_*.png`; they are regenerated by `make paper`, not kept "
  "in the repository.")
w("")
REPORT.write_text("\n".join(out) + "\n")
# Only the figures shown go into the repository, beside the report.
fig_dir = REPORT.parent / FIG
fig_dir.mkdir(exist_ok=True)
for old in fig_dir.glob("*.png"):
    old.unlink()
for name, png in USED:
    shutil.copyfile(RUNS / name / "figures" / png, fig_dir / f"{name}_{png}")
print(f"paper_report: wrote {REPORT}")
