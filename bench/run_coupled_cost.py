#!/usr/bin/python3
"""The coupled structural response's cost against its rigid reference, back to back.

From checkpoints of one structural_response run in the flow phase, this resumes the rigid case
(the plate's mesh static) and the coupled case in turn on the same CPUs (taskset) and thread
count, interleaved R E E R R E ..., and measures each one's DEM steps per second over the same
simulated interval [--t0, --t1] (s; the rigid case's checkpoint may be earlier: it runs up to t0
first), from the progress lines (the simulated time advanced over dt, per wall second between
the first line at or after t0 and the first at or after t1). The cost ratio of a pair is
rate_rigid / rate_coupled; the result is the median over the pairs, with every run listed.

  rigid case folder:   <rigid>/{case.ckpt, engine-*.ckpt} (a copy of the run's
                       rigid_reference/checkpoint, at or before t0)
  coupled case folder: <coupled>/... (a copy of the run's checkpoint/, at or before t0) and
                       <rigid_done>/... (the rigid case's final checkpoint: the coupled case is the
                       study's second case, and its resume passes the finished rigid case's
                       reduction first)
  --standalone:        the two cases are two runs of one scene instead of one study: the rigid
                       one with Response/Rigid reference = only, the coupled one with none (each
                       folder a copy of its run's checkpoint/; no --rigid-done); --rigid-set and
                       --coupled-set add the --set options where the two runs' parameters differ

usage: bench/run_coupled_cost.py --binary B --rigid DIR --coupled DIR --rigid-done DIR
           --t0 T0 --t1 T1 [--recording interface_loads.bin] [--pairs 3] [--cpus 0,1]
           [--threads 2] [--standalone [--rigid-set S]... [--coupled-set S]...] --json OUT
           -- <the run's own options: --preset paper --set ... (without --output, --resume)>
       bench/run_coupled_cost.py --combine OUT_JSON RUN_JSON...
           (several calls' results on one binary, e.g. --pairs 1 alternated with another
           build's, as one: every pair, the medians over all)
       bench/run_coupled_cost.py --merge COST_JSON SUMMARY_JSON OUT_JSON
           (the run's summary.json with the measured coupled_over_rigid_wall_time added: the
           run's own two wall times are not comparable when it ran on a shared machine or in
           pieces)
"""
import argparse
import json
import os
import re
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time

LINE = re.compile(r"^\[structural_response( rigid)?\] t = ([0-9.]+) s\s+flow")


def run_case(args, extra, kind, scratch):
    out = os.path.join(scratch, "out")
    shutil.rmtree(out, ignore_errors=True)
    sets = args.rigid_set if kind == "rigid" else args.coupled_set
    if args.standalone:
        shutil.copytree(args.rigid if kind == "rigid" else args.coupled,
                        os.path.join(out, "checkpoint"))
    elif kind == "rigid":
        shutil.copytree(args.rigid, os.path.join(out, "rigid_reference", "checkpoint"))
    else:
        shutil.copytree(args.rigid_done, os.path.join(out, "rigid_reference", "checkpoint"))
        shutil.copytree(args.coupled, os.path.join(out, "checkpoint"))
    if kind != "rigid" and args.recording:  # Record loads: the resumed case appends to it
        shutil.copy(args.recording, os.path.join(out, "interface_loads.bin"))
    env = dict(os.environ, OMP_NUM_THREADS=str(args.threads), OMP_WAIT_POLICY="PASSIVE",
               DEAL_II_NUM_THREADS="1")
    cmd = ["taskset", "-c", args.cpus, args.binary] + extra + [
        a for s in sets for a in ("--set", s)] + [
        "--set", "Output/Checkpoint interval=0", "--set", "Output/Progress interval=2",
        "--output", out, "--resume"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    dt, first, last, lines = None, None, None, []
    for line in p.stdout:
        now = time.monotonic()
        lines.append(line)
        m = re.search(r"dt = ([0-9.eE+-]+) s", line)
        if m and dt is None:
            dt = float(m.group(1))
        m = LINE.match(line)
        if m and (m.group(1) is not None) == (kind == "rigid"):
            t = float(m.group(2))
            if t >= args.t0 and first is None:
                first = (now, t)
            if t >= args.t1 and first is not None:
                last = (now, t)
                p.send_signal(signal.SIGKILL)
                break
    p.wait()
    if dt is None or first is None or last is None or last[0] <= first[0]:
        sys.exit("run_coupled_cost: no usable progress lines from %s:\n%s" % (kind, "".join(lines[-20:])))
    rate = (last[1] - first[1]) / dt / (last[0] - first[0])
    return {"case": kind, "steps_per_s": rate, "wall_s": last[0] - first[0],
            "sim_t0_s": first[1], "sim_t1_s": last[1]}


def merge(cost_path, summary_path, out_path):
    cost = json.load(open(cost_path))
    summary = json.load(open(summary_path))
    summary["coupled_over_rigid_wall_time"] = cost["coupled_over_rigid_wall_time"]
    summary["coupled_over_rigid_wall_time_pairs"] = cost["ratios"]
    summary["coupled_over_rigid_wall_time_source"] = (
        "%s: back to back over t = %g-%g s, %d threads on CPUs %s, binary %s" % (
            os.path.basename(cost_path), cost["sim_interval_s"][0], cost["sim_interval_s"][1],
            cost["threads"], cost["cpus"], cost["binary"]))
    with open(out_path, "w") as f:
        json.dump(summary, f, indent=2)
        f.write("\n")


def combine(out_path, in_paths):
    """One result from several runs of this script on the same binary, options and interval
    (e.g. calls with --pairs 1 alternated with another build's): every pair kept, renumbered,
    the medians over all of them."""
    parts = [json.load(open(p)) for p in in_paths]
    keys = ("binary", "options", "sim_interval_s", "cpus", "threads", "standalone", "rigid_set",
            "coupled_set")
    for p, d in zip(in_paths[1:], parts[1:]):
        for k in keys:
            if d[k] != parts[0][k]:
                sys.exit("--combine: %s differs from %s in %s" % (p, in_paths[0], k))
    runs, ratios = [], []
    for d in parts:
        base = len(ratios)
        for r in d["runs"]:
            runs.append(dict(r, pair=base + r["pair"]))
        ratios += d["ratios"]
    res = {k: parts[0][k] for k in keys}
    res.update({"coupled_over_rigid_wall_time": statistics.median(ratios), "ratios": ratios,
                "rigid_steps_per_s_median": statistics.median(
                    r["steps_per_s"] for r in runs if r["case"] == "rigid"),
                "coupled_steps_per_s_median": statistics.median(
                    r["steps_per_s"] for r in runs if r["case"] == "elastic"),
                "combined_from": [os.path.basename(p) for p in in_paths], "runs": runs})
    with open(out_path, "w") as f:
        json.dump(res, f, indent=1)
    print("[run_coupled_cost] combined %d pairs: median %.3f" % (len(ratios),
                                                                 res["coupled_over_rigid_wall_time"]))


def main():
    argv = sys.argv[1:]
    if argv[:1] == ["--combine"]:
        if len(argv) < 3:
            sys.exit("usage: bench/run_coupled_cost.py --combine OUT_JSON RUN_JSON...")
        combine(argv[1], argv[2:])
        return 0
    if argv[:1] == ["--merge"]:
        if len(argv) != 4:
            sys.exit("usage: bench/run_coupled_cost.py --merge COST_JSON SUMMARY_JSON OUT_JSON")
        merge(*argv[1:])
        return 0
    extra = []
    if "--" in argv:
        k = argv.index("--")
        argv, extra = argv[:k], argv[k + 1:]
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", required=True)
    ap.add_argument("--rigid", required=True)
    ap.add_argument("--coupled", required=True)
    ap.add_argument("--rigid-done")
    ap.add_argument("--standalone", action="store_true")
    ap.add_argument("--rigid-set", action="append", default=[])
    ap.add_argument("--coupled-set", action="append", default=[])
    ap.add_argument("--recording", help="the run's interface_loads.bin (when it records loads)")
    ap.add_argument("--t0", type=float, required=True)
    ap.add_argument("--t1", type=float, required=True)
    ap.add_argument("--pairs", type=int, default=3)
    ap.add_argument("--cpus", default="0,1")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json", required=True)
    args = ap.parse_args(argv)
    if args.standalone == (args.rigid_done is not None):
        ap.error("give --rigid-done (the two cases of one study) or --standalone (two runs)")
    scratch = tempfile.mkdtemp(prefix="coupled_cost_")
    runs = []
    try:
        for k in range(args.pairs):
            order = ("rigid", "elastic") if k % 2 == 0 else ("elastic", "rigid")
            pair = {}
            for kind in order:
                r = run_case(args, extra, kind, scratch)
                print("[run_coupled_cost] pair %d %s: %.1f steps/s over %.0f s" %
                      (k, kind, r["steps_per_s"], r["wall_s"]), flush=True)
                runs.append(dict(r, pair=k))
                pair[kind] = r["steps_per_s"]
            runs[-1]["ratio"] = runs[-2]["ratio"] = pair["rigid"] / pair["elastic"]
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    ratios = [runs[2 * k]["ratio"] for k in range(args.pairs)]
    res = {"coupled_over_rigid_wall_time": statistics.median(ratios),
           "ratios": ratios,
           "rigid_steps_per_s_median": statistics.median(r["steps_per_s"] for r in runs if r["case"] == "rigid"),
           "coupled_steps_per_s_median": statistics.median(r["steps_per_s"] for r in runs if r["case"] == "elastic"),
           "cpus": args.cpus, "threads": args.threads, "sim_interval_s": [args.t0, args.t1],
           "binary": os.path.basename(args.binary), "options": extra,
           "standalone": args.standalone, "rigid_set": args.rigid_set,
           "coupled_set": args.coupled_set, "runs": runs}
    with open(args.json, "w") as f:
        json.dump(res, f, indent=1)
    print("[run_coupled_cost] coupled / rigid wall time per step: median %.3f over %d pairs (%s)" %
          (res["coupled_over_rigid_wall_time"], args.pairs, ", ".join("%.3f" % r for r in ratios)))


if __name__ == "__main__":
    main()
