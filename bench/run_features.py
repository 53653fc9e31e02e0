#!/usr/bin/python3
"""What each optional feature costs, on and off.

bench_chute on the developed chute state tiled 2 x 2 (34 992 beads), 1 thread, each variant run
--repeats times interleaved (ABCD ABCD ...) so that slow phases of a shared machine hit every
variant alike; the median of particle-steps per second and its ratio to the baseline (all off).
Variants: energy ledger on; per-contact records of the base on; 8 walls far above the flow;
frictionless (no tangential law, no rotation: a different flow); sleeping on in the flowing chute
(nothing sleeps there: the cost of the bookkeeping); and, given --without-sleep BINARY (a
bench_chute built before sleeping existed), sleeping off against a build without it. A settled
bed at rest (angle 0, every bead at rest, 30 000 steps to settle) with sleeping off and on shows
what sleeping saves (on the untiled 8 748-bead state). With --drag, also the drag study's quick preset with its outputs (VTK,
plots) on against off. Writes docs/results/bench/features.json.

usage: bench/run_features.py --state FILE [--repeats 5] [--without-sleep BINARY] [--drag]
"""
import argparse, json, os, statistics, tempfile, time

from benchlib import ROOT, cpu_model, sh


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--state", required=True)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--warm", type=int, default=200)
    ap.add_argument("--without-sleep", default=None)
    ap.add_argument("--drag", action="store_true")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "results", "bench", "features.json"))
    a = ap.parse_args()
    bench = os.path.join(a.build, "bench", "bench_chute")
    env = dict(os.environ, OMP_NUM_THREADS="1", OMP_WAIT_POLICY="PASSIVE")
    common = ["--read-state", a.state, "--tile", "2", "--warmup", str(a.warm), "--steps", str(a.steps)]
    variants = {"baseline (all off)": [bench],
                "energy ledger on": [bench, "--energy"],
                "records of the base on": [bench, "--record"],
                "8 far walls": [bench, "--far-walls", "8"],
                "frictionless": [bench, "--frictionless"],
                "sleeping on (flowing: nothing sleeps)": [bench, "--sleep-speed", "0.005"]}
    if a.without_sleep:
        variants["build without sleeping"] = [a.without_sleep]
    rest = ["--read-state", a.state, "--tile", "1", "--angle", "0", "--at-rest", "--warmup", "30000", "--steps", str(a.steps)]
    bed = {"bed at rest, sleeping off": [bench], "bed at rest, sleeping on": [bench, "--sleep-speed", "0.005"]}
    runs = {k: [] for k in list(variants) + list(bed)}
    asleep = {}
    for r in range(a.repeats):
        for k, cmd in variants.items():
            rec = json.loads(sh(cmd + common, env)[0].strip().splitlines()[-1])
            runs[k].append(rec["particle_steps_per_s"])
        if r < 2:  # the bed needs 30 000 steps to settle: two repeats
            for k, cmd in bed.items():
                rec = json.loads(sh(cmd + rest, env)[0].strip().splitlines()[-1])
                runs[k].append(rec["particle_steps_per_s"])
                asleep[k] = rec.get("asleep_end", 0) / rec["particles"]
        print(r, {k: "%.3e" % v[-1] for k, v in runs.items()}, flush=True)
    base = statistics.median(runs["baseline (all off)"])
    res = {"state": os.path.basename(a.state) + " tiled 2 x 2 (34 992 beads)", "threads": 1, "steps": a.steps,
           "warmup": a.warm, "repeats": a.repeats, "started": time.ctime(), "machine": os.uname().nodename, "cpu": cpu_model(),
           "variants": {k: {"median": statistics.median(v), "min": min(v), "max": max(v), "runs": v,
                            "ratio_to_baseline": statistics.median(v) / base} for k, v in runs.items()},
           "bed_asleep_fraction": asleep.get("bed at rest, sleeping on", 0)}
    res["sleeping_saves_on_bed"] = (statistics.median(runs["bed at rest, sleeping on"]) /
                                    statistics.median(runs["bed at rest, sleeping off"]))
    if a.drag:
        exe = os.path.join(a.build, "apps", "drag_study", "drag_study")
        work = tempfile.mkdtemp(prefix="features_drag_")
        d = {"quick, outputs off": ["--set", "Output/VTK interval=0", "--set", "Output/Plots=false"],
             "quick, outputs on (VTK every 0.1 s, plots)": []}
        dr = {k: [] for k in d}
        for r in range(2):
            for k, extra in d.items():
                out = os.path.join(work, f"{len(dr[k])}_{abs(hash(k))}")
                t0 = time.time()
                sh([exe, "--preset", "quick", "--output", out, "--set", "Output/Checkpoint interval=0"] + extra,
                   dict(env, OMP_NUM_THREADS="2"))
                dr[k].append(time.time() - t0)
                print(k, "%.1f s" % dr[k][-1], flush=True)
        res["drag_quick_wall_s_2threads"] = {k: {"median": statistics.median(v), "runs": v} for k, v in dr.items()}
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(res, f, indent=1)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
