#!/usr/bin/env python3
"""The drag study's obstacle sweep (drag_study --sweep) on a reduced quick scene (2 000 beads,
0.6 s of flow): 2 shapes x 2 heights.

usage: sweep_resume.py DRAG_STUDY_EXECUTABLE SCRATCH_FOLDER

Checks: summary.csv has one row per case, in order, with h_o = ratio x the flow depth; every case
starts from the one deposit the first case settled (its checkpoint/deposit.ckpt, named in the
other cases' parameters.prm; the same beads and gate time in every summary), with its own obstacle
(shape and height in its summary); run again with --resume, the sweep goes straight to the
reductions and rewrites summary.csv byte for byte; a height the scene cannot take is refused,
naming the case, before any folder is made.
"""
import csv
import json
import os
import shutil
import subprocess
import sys

ARGS = ["--preset", "quick",
        "--set", "Grains/Number of particles=2000",
        "--set", "Time/Deposition maximum time=0.1",
        "--set", "Time/Flow time=0.6",
        "--set", "Output/VTK interval=0",
        "--set", "Output/Progress interval=5",
        "--set", "Output/Plots=false"]
SWEEP = ["--sweep", "--ratios", "0.5,1", "--flow-depth", "0.03", "--shapes", "frontal,45deg"]


def run(exe, out, extra):
    env = dict(os.environ, OMP_NUM_THREADS="2", OMP_WAIT_POLICY="PASSIVE")
    return subprocess.run([exe] + ARGS + SWEEP + extra + ["--output", out], env=env,
                          capture_output=True, text=True)


def fail(msg):
    print("sweep_resume: FAILED:", msg)
    sys.exit(1)


def main():
    exe, scratch = sys.argv[1], sys.argv[2]
    shutil.rmtree(scratch, ignore_errors=True)
    os.makedirs(scratch)
    out = os.path.join(scratch, "sweep")
    p = run(exe, out, [])
    if p.returncode != 0:
        fail("the sweep exited %d:\n%s%s" % (p.returncode, p.stdout[-3000:], p.stderr))
    table = open(os.path.join(out, "summary.csv")).read()
    rows = list(csv.DictReader(table.splitlines()))
    expected = [("frontal", 0.5), ("frontal", 1.0), ("45deg", 0.5), ("45deg", 1.0)]
    if [(r["shape"], float(r["target_ratio"])) for r in rows] != expected:
        fail("summary.csv rows: %s" % [(r["shape"], r["target_ratio"]) for r in rows])
    first = os.path.join(out, rows[0]["case"])
    deposit = os.path.join(first, "checkpoint", "deposit.ckpt")
    if not os.path.exists(deposit):
        fail("the first case wrote no deposit")
    sums = []
    for (shape, ratio), r in zip(expected, rows):
        case = os.path.join(out, r["case"])
        s = json.load(open(os.path.join(case, "summary.json")))
        sums.append(s)
        if abs(float(r["h_o_m"]) - ratio * 0.03) > 1e-12 or abs(s["h_o_m"] - ratio * 0.03) > 1e-12:
            fail("%s: h_o %s, expected %g" % (r["case"], r["h_o_m"], ratio * 0.03))
        if s["obstacle_shape"] != shape:
            fail("%s: shape %s" % (r["case"], s["obstacle_shape"]))
        prm = open(os.path.join(case, "parameters.prm")).read()
        if case != first and deposit not in prm:
            fail("%s does not start from the first case's deposit" % r["case"])
    for key in ("n_particles", "gate_time_s", "deposit_volume_m3"):
        if len({s[key] for s in sums}) != 1:
            fail("%s differs between the cases: %s" % (key, [s[key] for s in sums]))
    if len({s["h_o_m"] for s in sums}) != 2:
        fail("the cases' obstacles: %s" % [s["h_o_m"] for s in sums])
    # the flow reached each obstacle, and each obstacle took its own load
    loads = [float(r["F_N"]) for r in rows]
    if min(loads) <= 0 or len(set(loads)) != 4:
        fail("the cases' loads: %s" % loads)
    # resumed: straight to the reductions, the same table
    p = run(exe, out, ["--resume"])
    if p.returncode != 0:
        fail("the resumed sweep exited %d:\n%s%s" % (p.returncode, p.stdout[-3000:], p.stderr))
    if open(os.path.join(out, "summary.csv")).read() != table:
        fail("the resumed sweep's summary.csv differs")
    # a height beyond the scene's allowed range: refused before anything is made
    bad = os.path.join(scratch, "bad")
    p = subprocess.run([exe] + ARGS + ["--sweep", "--ratios", "0.5,40", "--flow-depth", "0.03",
                                       "--output", bad], capture_output=True, text=True)
    if p.returncode == 0 or "sweep case frontal_r40" not in p.stderr or "Obstacle/Height" not in p.stderr:
        fail("a 1.2 m obstacle: exit %d, %s" % (p.returncode, p.stderr))
    if os.path.exists(bad):
        fail("the refused sweep made its folder")
    print("sweep_resume: 4 cases from one deposit, resumed to the same summary.csv, a bad height "
          "refused before any work")


if __name__ == "__main__":
    main()
