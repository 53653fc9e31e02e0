#!/usr/bin/python3
"""The drag study's paper preset against the chute benchmark: bead-steps per second, same build.

Runs, back to back on the same CPUs and thread count (taskset, OMP_NUM_THREADS; OpenMP's wait
policy as the user gets it unless --omp-wait-policy):
  1. bench_chute on the developed chute state tiled 4 x 4 (139 968 beads; the state of
     bench/run_chute.py, made here if missing), --chute-repeats times;
  2. drag_study --preset paper from scratch (deposition, then the flow; no VTK, no plots, the
     progress line every --progress seconds), timing every progress line as it arrives: between
     two lines the steps are the simulated time advanced over dt and the beads the mean of the two
     lines' "in canal" counts, so each phase's bead-steps per second is sum(beads x steps) / sum(wall);
  3. bench_chute again, --chute-repeats times.
The ratio of a phase is its bead-steps per second over the median of the chute runs before and
after it; the run's own end-to-end wall time (setup, both phases, the reduction and its files) is
recorded beside it. A benchmark: run it alone.

usage: bench/run_paper_scene.py [--build build] [--cpus 0,1] [--threads 2] [--chute-repeats 3]
           [--progress 2] [--set 'Section/Entry=value']... [--out docs/results/bench/paper_scene.json]
"""
import argparse, json, os, re, statistics, subprocess, sys, tempfile, time

from benchlib import ROOT, cpu_model, sh

LINE = re.compile(r"^\[drag_study\] t = ([0-9.]+) s\s+(deposition|flow)\S*.*?in canal (\d+)")
DT = re.compile(r"^\[drag_study\] dt = ([0-9.eE+-]+) s")


def chute(a, env, state, repeats):
    cmd = ["taskset", "-c", a.cpus, os.path.join(a.build, "bench", "bench_chute"), "--read-state", state,
           "--tile", "4", "--steps", str(a.chute_steps), "--warmup", "200"]
    out = []
    for _ in range(repeats):
        rec = json.loads(sh(cmd, env, a.work)[0].strip().splitlines()[-1])
        out.append(rec["particle_steps_per_s"])
        print(f"[run_paper_scene] chute (139 968 beads): {out[-1]:.4g} bead-steps/s", flush=True)
    return out


def chute_state(a, env):
    """bench/run_chute.py's developed state (two legs of 100 000 steps from the lattice)."""
    d = os.path.join(a.build, "bench")
    leg1, leg2 = os.path.join(d, "chute_leg1.data"), os.path.join(d, "chute_developed.data")
    bench = os.path.join(a.build, "bench", "bench_chute")
    one = dict(env, OMP_NUM_THREADS="1")
    if not os.path.exists(leg2):
        print("[run_paper_scene] making the developed chute state (about 2 minutes)", flush=True)
        if not os.path.exists(leg1):
            sh([bench, "--particles", "8748", "--warmup", "0", "--steps", "100000", "--write-state", leg1 + ".tmp"],
               one, a.work)
            os.replace(leg1 + ".tmp", leg1)
        sh([bench, "--read-state", leg1, "--warmup", "0", "--steps", "100000", "--write-state", leg2 + ".tmp"],
           one, a.work)
        os.replace(leg2 + ".tmp", leg2)
    return leg2


def paper(a, env):
    out = os.path.join(a.work, "paper")
    cmd = ["taskset", "-c", a.cpus, os.path.join(a.build, "apps", "drag_study", "drag_study"), "--preset", "paper",
           "--output", out, "--set", "Output/VTK interval=0", "--set", "Output/Plots=false",
           "--set", f"Output/Progress interval={a.progress}"]
    for s in a.set:
        cmd += ["--set", s]
    t_start = time.monotonic()
    p = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1)
    dt, last, segs, log = None, None, [], []
    for line in p.stdout:
        now = time.monotonic()
        log.append(line.rstrip("\n"))
        m = DT.match(line)
        if m:
            dt = float(m.group(1))
        m = LINE.match(line)
        if m and dt:
            t, phase, n = float(m.group(1)), m.group(2), int(m.group(3))
            if last and t > last[0]:
                steps = round((t - last[0]) / dt)
                segs.append({"phase": phase, "wall_s": now - last[3], "steps": steps,
                             "bead_steps": 0.5 * (n + last[2]) * steps})
            last = (t, phase, n, now)
            print(line.rstrip("\n"), flush=True)
    rc = p.wait()
    wall = time.monotonic() - t_start
    if rc != 0:
        sys.exit("run_paper_scene: drag_study failed (exit %d):\n%s" % (rc, "\n".join(log[-20:])))
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    res = {"end_to_end_wall_s": wall, "summary_build_commit": summary.get("build_commit"),
           "n_particles": summary.get("n_particles")}
    for phase in ("deposition", "flow"):
        s = [x for x in segs if x["phase"] == phase]
        w = sum(x["wall_s"] for x in s)
        res[phase] = {"bead_steps_per_s": sum(x["bead_steps"] for x in s) / w if w else None,
                      "steps_per_s": sum(x["steps"] for x in s) / w if w else None,
                      "steps": sum(x["steps"] for x in s), "timed_wall_s": w}
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--cpus", default="0,1")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--chute-repeats", type=int, default=3)
    ap.add_argument("--chute-steps", type=int, default=1000)
    ap.add_argument("--progress", type=float, default=2.0, help="drag_study's progress interval (s)")
    ap.add_argument("--omp-wait-policy", default="")
    ap.add_argument("--set", action="append", default=[], help="a --set option of the paper run")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "results", "bench", "paper_scene.json"))
    a = ap.parse_args()
    a.work = tempfile.mkdtemp(prefix="paper_scene_")
    env = dict(os.environ, OMP_NUM_THREADS=str(a.threads))
    env.pop("OMP_WAIT_POLICY", None)
    if a.omp_wait_policy:
        env["OMP_WAIT_POLICY"] = a.omp_wait_policy
    state = chute_state(a, env)
    started = time.ctime()
    before = chute(a, env, state, a.chute_repeats)
    run = paper(a, env)
    after = chute(a, env, state, a.chute_repeats)
    med = statistics.median(before + after)
    # the build: the commit the drag_study binary names (bench_chute is of the same build folder)
    res = {"build_commit": run["summary_build_commit"], "machine": os.uname().nodename, "cpu": cpu_model(),
           "cores": os.cpu_count(), "cpus": a.cpus, "threads": a.threads, "started": started,
           "omp_wait_policy": a.omp_wait_policy or "unset (OpenMP's default)",
           "compiler": "g++ 12 -O3 -march=native (CMake Release)",
           "paper_set": a.set,
           "chute": {"beads": 139968, "bead_steps_per_s_before": before, "bead_steps_per_s_after": after,
                     "median": med},
           "paper": run}
    for phase in ("deposition", "flow"):
        b = run[phase]["bead_steps_per_s"]
        res[f"{phase}_over_chute"] = b / med if b else None
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out + ".tmp", "w") as f:
        json.dump(res, f, indent=1)
    os.replace(a.out + ".tmp", a.out)
    print(f"[run_paper_scene] deposition {res['deposition_over_chute']:.3f} x, flow "
          f"{res['flow_over_chute']:.3f} x the chute's {med:.4g} bead-steps/s; the paper run took "
          f"{run['end_to_end_wall_s'] / 60:.1f} min; written {a.out}", flush=True)


if __name__ == "__main__":
    main()
