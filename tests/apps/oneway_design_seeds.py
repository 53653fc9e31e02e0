#!/usr/bin/python3
"""scripts/structural_oneway's design sweep over seeds, on a stand-in for structural_response.

The stand-in writes each replay's summary.json from the recording's seed s (1, 2, 4: three
recordings) and the plate: hot-spot stress s x 1 MPa x (5 mm / t), peak load 10 s N, max
deflection s um / E in GPa; each recording's case summary gives a steady force of 2 s N. The
sweep must hold, per plate, the median, minimum and maximum over the three seeds (s = 2, 1, 4
scaled), the utilisations against the summary's yield strength, every seed's row in
sweep_seeds.csv, and the plot.

usage: oneway_design_seeds.py <scripts/structural_oneway> <scratch folder>
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys

STAND_IN = r'''#!/usr/bin/python3
import json, os, sys
a = sys.argv[1:]
rec = a[a.index("--replay") + 1]
out = a[a.index("--output") + 1]
sets = dict(a[i + 1].split("=", 1) for i, v in enumerate(a) if v == "--set")
s = json.load(open(os.path.join(os.path.dirname(rec), "seed.json")))["s"]
t = float(sets["Obstacle/Thickness"])
steel = sets["Structure/Material"] == "steel"
E = 210.0 if steel else 70.0
fy = 355e6 if steel else 240e6
hot = s * 1e6 * 0.005 / t
keys = ["max_deflection_x_m", "root_bending_moment_max_Nm", "nominal_root_stress_max_Pa",
        "hot_spot_stress_Pa", "hot_spot_stress_range_Pa", "peak_von_mises_recovered_Pa",
        "peak_von_mises_recovered_y_m", "max_clamp_reaction_N", "base_torque_max_Nm",
        "peak_load_x_N", "final_load_x_N", "final_root_bending_moment_Nm", "dynamic_load_factor",
        "natural_frequency_1_hz", "dofs", "structure_dt_s", "steps", "wall_time_s",
        "dropped_vertices", "dropped_impulse_x_N_s", "impulse_x_N_s"]
d = {k: 1.0 for k in keys}
d.update(max_deflection_x_m=s * 1e-6 / E, hot_spot_stress_Pa=hot, hot_spot_stress_range_Pa=2 * hot,
         nominal_root_stress_max_Pa=0.5 * hot, peak_load_x_N=10.0 * s, final_load_x_N=0.1 * s,
         natural_frequency_1_hz=1000.0 * t / 0.005, dofs=100, yield_strength_Pa=fy,
         build_commit="standin")
os.makedirs(out, exist_ok=True)
json.dump(d, open(os.path.join(out, "summary.json"), "w"))
'''


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def close(a, b, what):
    if not math.isclose(float(a), b, rel_tol=1e-9):
        fail("%s: %s, expected %r" % (what, a, b))


def main():
    script, scratch = sys.argv[1:3]
    shutil.rmtree(scratch, ignore_errors=True)
    os.makedirs(scratch)
    binary = os.path.join(scratch, "stand_in")
    open(binary, "w").write(STAND_IN)
    os.chmod(binary, 0o755)
    recs = []
    for s in (1, 2, 4):
        d = os.path.join(scratch, "rec_seed_%d" % s)
        os.makedirs(d)
        open(os.path.join(d, "interface_loads.bin"), "wb").close()
        json.dump({"s": s}, open(os.path.join(d, "seed.json"), "w"))
        json.dump({"steady_force_N": 2.0 * s}, open(os.path.join(d, "summary.json"), "w"))
        recs.append(os.path.join(d, "interface_loads.bin"))
    results = os.path.join(scratch, "results")
    subprocess.run([script, binary, ",".join(recs), os.path.join(scratch, "plates"),
                    results, "design"], check=True)
    rows = list(csv.DictReader(open(os.path.join(results, "sweep.csv"))))
    if len(rows) != 6:
        fail("sweep.csv has %d plates, expected 6" % len(rows))
    for r in rows:
        t = float(r["thickness_m"])
        steel = r["material"] == "steel"
        E, fy = (210.0, 355e6) if steel else (70.0, 240e6)
        hot = 1e6 * 0.005 / t
        what = "%s %s mm" % (r["material"], 1000 * t)
        if r["seeds"] != "3":
            fail(what + ": seeds " + r["seeds"])
        close(r["hot_spot_stress_Pa"], 2 * hot, what + " median hot-spot stress")
        close(r["hot_spot_stress_Pa_min"], hot, what + " min hot-spot stress")
        close(r["hot_spot_stress_Pa_max"], 4 * hot, what + " max hot-spot stress")
        close(r["max_deflection_x_m"], 2e-6 / E, what + " median deflection")
        close(r["peak_load_x_N_max"], 40.0, what + " max impact peak")
        close(r["steady_force_N"], 4.0, what + " median steady force")
        close(r["steady_force_N_min"], 2.0, what + " min steady force")
        close(r["utilisation_hot_spot"], 2 * hot / fy, what + " hot-spot utilisation")
        close(r["utilisation_nominal_root_max"], 0.5 * 4 * hot / fy, what + " max root utilisation")
    seeds = list(csv.DictReader(open(os.path.join(results, "sweep_seeds.csv"))))
    if sorted({r["seed"] for r in seeds}) != ["rec_seed_1", "rec_seed_2", "rec_seed_4"] or len(seeds) != 18:
        fail("sweep_seeds.csv: %d rows, seeds %s" % (len(seeds), sorted({r["seed"] for r in seeds})))
    if not os.path.getsize(os.path.join(results, "sweep.png")):
        fail("no sweep.png")
    print("design sweep over 3 seeds: medians, extremes and utilisations as constructed")


if __name__ == "__main__":
    main()
