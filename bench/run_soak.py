#!/usr/bin/env python3
"""Soak: the drag study's quick preset run end to end with different seeds (the radius and
jitter generator, Grains/Seed), one after the other, with the engine's energy ledger booked
(Output/Energy ledger). For each run: the exit status, the mass balance (summary.json's
mass_balance_error_kg against the inserted mass), the impulse audit (impulse_residual_rel: the
particles' momentum change against the impulses of the walls and gravity, less the momentum the
removed beads carried out), the energy ledger's balance (energy_ledger_residual_rel), the peak
resident memory of the process (getrusage of the child), the wall time and the steady load.
A run passes when it exits 0, its mass balance closes to 1e-12, its impulse audit to 1e-10 and
its energy ledger to 1e-2 of the terms' size (the ledger closes to the integrator's O(dt^2)
error, not to rounding). Writes docs/results/reliability/soak.json (or --json) with the build
(git commit) and the processor.

usage: bench/run_soak.py [--exe build/apps/drag_study/drag_study] [--runs 10] [--threads 2]
"""
import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def processor():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--exe", default=os.path.join(ROOT, "build/apps/drag_study/drag_study"))
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json", default=os.path.join(ROOT, "docs/results/reliability/soak.json"))
    a = ap.parse_args()
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    runs = []
    with tempfile.TemporaryDirectory() as scratch:
        for seed in range(1, a.runs + 1):
            out = os.path.join(scratch, f"seed{seed}")
            cmd = [a.exe, "--preset", "quick", "--set", f"Grains/Seed={seed}",
                   "--set", "Output/Plots=false", "--set", "Output/VTK interval=0",
                   "--set", "Output/Energy ledger=true",
                   "--output", out]
            t0 = time.time()
            log = open(out + ".log", "w")
            p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT,
                                 env=dict(os.environ, OMP_NUM_THREADS=str(a.threads),
                                          OMP_WAIT_POLICY="PASSIVE"))
            _, status, usage = os.wait4(p.pid, 0)
            wall = time.time() - t0
            rc = os.waitstatus_to_exitcode(status)
            r = {"seed": seed, "exit_code": rc, "wall_s": round(wall, 2),
                 "peak_rss_MiB": round(usage.ru_maxrss / 1024, 1)}
            if rc == 0:
                s = json.load(open(os.path.join(out, "summary.json")))
                r["mass_balance_error_kg"] = s["mass_balance_error_kg"]
                r["mass_balance_error_rel"] = s["mass_balance_error_kg"] / s["mass_inserted_kg"]
                r["impulse_residual_rel"] = s["impulse_residual_rel"]
                r["impulse_audit_exact"] = bool(s["impulse_audit_exact"])
                r["energy_ledger_residual_rel"] = s["energy_ledger_residual_rel"]
                r["energy_dissipated_J"] = s["energy_dissipated_J"]
                r["steady_force_N"] = s["steady_force_N"]
                r["Cd"] = s["Cd"]
                r["build_commit"] = s.get("build_commit", "")
            r["closed"] = (rc == 0 and abs(r["mass_balance_error_rel"]) <= 1e-12
                           and r["impulse_audit_exact"] and r["impulse_residual_rel"] <= 1e-10
                           and r["energy_ledger_residual_rel"] <= 1e-2) if rc == 0 else False
            runs.append(r)
            print(json.dumps(r), flush=True)
    rss = [r["peak_rss_MiB"] for r in runs]
    result = {"commit": commit, "processor": processor(), "threads": a.threads,
              "runs": runs, "all_exit_0": all(r["exit_code"] == 0 for r in runs),
              "all_closed": all(r["closed"] for r in runs),
              "max_impulse_residual_rel": max(r.get("impulse_residual_rel", 1) for r in runs),
              "max_energy_ledger_residual_rel": max(r.get("energy_ledger_residual_rel", 1)
                                                    for r in runs),
              "max_mass_balance_error_rel": max(abs(r.get("mass_balance_error_rel", 1))
                                                for r in runs),
              "peak_rss_MiB_min_max": [min(rss), max(rss)]}
    os.makedirs(os.path.dirname(a.json), exist_ok=True)
    with open(a.json + ".tmp", "w") as f:
        json.dump(result, f, indent=1)
    os.replace(a.json + ".tmp", a.json)
    print("wrote", a.json)
    return 0 if result["all_exit_0"] and result["all_closed"] else 1


if __name__ == "__main__":
    sys.exit(main())
