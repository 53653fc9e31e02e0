#!/usr/bin/python3
"""Strong scaling of the engine over MPI ranks (dem/mpi/: slabs along the slope), side by side
with LAMMPS at the same rank counts, on bench/chute's developed state tiled k x k (default 2:
34 992 beads; the state is made by bench/run_chute.py's first step if it is missing).

Each repeat runs, back to back: ours on 1 rank (the engine alone, 1 OpenMP thread, pinned to
--cpu), ours on 2 ranks (mpirun -np 2 --bind-to core, 1 OpenMP thread each, --mpi-slabs), LAMMPS
on 1 rank (pinned to --cpu) and on 2 ranks (mpirun -np 2, its own spatial decomposition), and
ours on 1 thread pinned to each CPU (whether the two CPUs run alike: a 2-rank run goes at the
pace of the slower), and two independent 1-rank runs at once, one on each CPU (the machine's
ceiling for 2 ranks: ceiling_2ranks). speedup_2ranks is the median over the repeats of each repeat's own
2-rank / 1-rank ratio; the same for LAMMPS. Agreement: the mean v_x and the packing fraction
(5 d < z < 12 d) of ours on 1 and 2 ranks, sampled every --sample-every steps of each timed run,
their difference against the runs' spread; and (unless --no-agreement) the flow on 1 and 2 ranks
as two ensembles of --seeds perturbed runs, their means within the 95 % interval of the runs'
spread. Writes docs/results/bench/mpi.json.

usage: bench/run_mpi.py [--repeats 5] [--steps 2000] [--warm 200] [--tile 2]
"""
import argparse, json, math, os, statistics, subprocess, tempfile, time

import run_chute
from benchlib import ROOT, cpu_model, peer_command, peer_speed, sh


def git_head():
    try:
        return subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True).stdout.strip()
    except OSError:
        return "unknown"


def weak_scaling(a, bench, state, mca, env, work):
    """P ranks on the state tiled k x k (8 748 k^2 beads), P = k^2 (8 748 beads a rank) and 2 k^2
    for k = 1, 2, 4, equal slabs along x (the balance off); ranks beyond the cores oversubscribed,
    so only volumes are recorded: halo copies per rank against its owned particles, the bytes a
    rank sent per step (refreshes, and the exchanges and migrations of the list builds), and the
    list entries per bead (the pairs across the boundaries are evaluated twice)."""
    rows = []
    for k in (1, 2, 4):
        for p in sorted({k * k, 2 * k * k}):
            if p < 2 or p > 16:
                continue
            cmd = (["mpirun", "--allow-run-as-root", "--oversubscribe", "--bind-to", "none"] + mca +
                   ["-np", str(p), "-x", "OMP_NUM_THREADS=1", bench, "--mpi-slabs", "--balance-threshold", "0",
                    "--read-state", state, "--tile", str(k), "--steps", "200", "--warmup", "50", "--angle", str(a.angle)])
            rec = json.loads(sh(cmd, env, work)[0].strip().splitlines()[-1])
            steps = 250
            rows.append({"ranks": p, "tile": k, "beads": rec["particles"], "beads_per_rank": rec["particles"] / p,
                         "halo_copies_max": rec["halo_copies"], "owned_max": rec["owned_max"],
                         "halo_fraction": rec["halo_copies"] / rec["owned_max"],
                         "bytes_per_step_max": rec["bytes_sent_max"] / steps,
                         "list_entries_per_bead": rec["list_entries_per_bead"], "list_builds": rec["list_builds"]})
            print(f"weak: {p} ranks, tile {k}: halo {rows[-1]['halo_fraction']:.3f} of the owned, "
                  f"{rows[-1]['bytes_per_step_max'] / 1e3:.1f} kB a step", flush=True)
    return {"rows": rows, "steps": 250, "note": "equal slabs along x over the chute's periodic length; "
            "times not recorded (ranks beyond the 2 cores share them)"}


def ensemble_agreement(a, bench, state, mpirun, env, work):
    """The flow on 1 and on 2 ranks as two ensembles: the developed 8 748-bead state, each run's
    beads displaced by up to 1e-9 m with its own seed (bench_chute --perturb: decorrelated within
    some thousand steps), --agreement-steps steps sampled every 1000; a run's value is its time
    average. The ranks' ensemble mean against the one-process ensemble's, with the 95 % interval
    of the difference from the runs' spread (Welch, t quantile for the smaller df)."""
    t975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 10: 2.228}
    per = {1: {"vx": [], "packing": []}, 2: {"vx": [], "packing": []}}
    for seed in range(1, a.seeds + 1):
        for ranks in (1, 2):
            cmd = ["--read-state", state, "--warmup", "0", "--steps", str(a.agreement_steps), "--angle",
                   str(a.angle), "--perturb", "1e-9", "--seed", str(seed), "--sample-every", "1000"]
            cmd = (["taskset", "-c", str(a.cpu), bench] + cmd if ranks == 1
                   else mpirun + ["-x", "OMP_NUM_THREADS=1", bench, "--mpi-slabs"] + cmd)
            rec = json.loads(sh(cmd, env, work)[0].strip().splitlines()[-1])
            per[ranks]["vx"].append(rec["mean_vx_m_s"])
            per[ranks]["packing"].append(rec["packing"])
        print(f"agreement seed {seed}: vx {per[1]['vx'][-1]:.5f} / {per[2]['vx'][-1]:.5f}, packing "
              f"{per[1]['packing'][-1]:.5f} / {per[2]['packing'][-1]:.5f}", flush=True)
    out = {"state": "bench/chute developed state (8 748 beads), runs perturbed by up to 1e-9 m, seeds 1..%d" % a.seeds,
           "steps": a.agreement_steps, "sample_every": 1000}
    for key in ("vx", "packing"):
        one, two = per[1][key], per[2][key]
        n = len(one)
        se = math.sqrt(statistics.variance(one) / n + statistics.variance(two) / n)
        diff = statistics.mean(two) - statistics.mean(one)
        half = t975.get(n - 1, 2.0) * se
        out[key] = {"1rank_runs": one, "2ranks_runs": two, "1rank_mean": statistics.mean(one),
                    "2ranks_mean": statistics.mean(two), "difference": diff, "se": se,
                    "ci95_halfwidth": half, "inside_ci95": abs(diff) <= half}
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tile", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--warm", type=int, default=200)
    ap.add_argument("--sample-every", type=int, default=100)
    ap.add_argument("--angle", type=float, default=26.0)
    ap.add_argument("--cpu", type=int, default=max(os.sched_getaffinity(0)))
    ap.add_argument("--no-peers", action="store_true")
    ap.add_argument("--seeds", type=int, default=4, help="agreement: runs per rank count")
    ap.add_argument("--agreement-steps", type=int, default=40000)
    ap.add_argument("--no-agreement", action="store_true")
    ap.add_argument("--weak-only", action="store_true",
                    help="only the weak-scaling figures (oversubscribed ranks: volumes, not times), into --out")
    ap.add_argument("--agreement-only", action="store_true",
                    help="only the ensembles (no timing: a busy machine does not matter), into the existing --out")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "results", "bench", "mpi.json"))
    a = ap.parse_args()
    head = git_head()  # (at the start: the tree the binary was built from, if it was built first)
    bench = os.path.join(a.build, "bench", "bench_chute")
    work = tempfile.mkdtemp(prefix="mpi_bench_")
    run_chute.BENCH, run_chute.WORK = bench, work
    a.state_dir = os.path.join(a.build, "bench")
    state = run_chute.make_state(a)
    data = run_chute.peer_data(state, a.tile)
    # OpenMPI's shared-memory transport without its single-copy path (CMA: a system call per
    # message, slow in this VM: the halo's refresh took 1.7 x as long with it)
    mca = ["--mca", "btl_vader_single_copy_mechanism", "none"]
    mpirun = ["mpirun", "--allow-run-as-root", "--oversubscribe", "--bind-to", "core"] + mca + ["-np", "2"]
    env1 = dict(os.environ, OMP_NUM_THREADS="1", OMP_PROC_BIND="false")
    def merge_into_out(key, part):
        """One part of the results (a run that times nothing), into the existing --out."""
        result = json.load(open(a.out))
        result[key] = dict(part, build_commit=head)
        with open(a.out, "w") as f:
            json.dump(result, f, indent=1)

    if a.weak_only:
        return merge_into_out("weak_scaling", weak_scaling(a, bench, state, mca, env1, work))
    if a.agreement_only:
        part = ensemble_agreement(a, bench, state, mpirun, env1, work)
        print(json.dumps({k: part[k]["inside_ci95"] for k in ("vx", "packing")}))
        return merge_into_out("agreement_ensemble", part)
    common = ["--read-state", state, "--tile", str(a.tile), "--steps", str(a.steps), "--warmup", str(a.warm),
              "--angle", str(a.angle), "--sample-every", str(a.sample_every)]

    def ours(ranks, cpu=None):
        if ranks == 1:
            cmd = ["taskset", "-c", str(a.cpu if cpu is None else cpu), bench] + common
        else:
            cmd = mpirun + ["-x", "OMP_NUM_THREADS=1", bench, "--mpi-slabs"] + common
        out, _ = sh(cmd, env1, work)
        return json.loads(out.strip().splitlines()[-1])

    def lammps(ranks):
        cmd = peer_command("lmp", data, a.angle, a.warm, a.steps, ranks=ranks)
        if ranks == 1:
            cmd = ["taskset", "-c", str(a.cpu)] + cmd
        out, _ = sh(cmd, env1, work)
        return peer_speed(out)

    cpus = sorted(os.sched_getaffinity(0))
    runs = {"ours_1rank": [], "ours_2ranks": [], "lammps_1rank": [], "lammps_2ranks": []}
    for c in cpus:
        runs[f"ours_cpu{c}"] = []
    runs["two_independent_1rank_sum"] = []
    records = {"ours_1rank": [], "ours_2ranks": []}
    for r in range(a.repeats):
        for name, ranks in (("ours_1rank", 1), ("ours_2ranks", 2)):
            rec = ours(ranks)
            runs[name].append(rec["particle_steps_per_s"])
            records[name].append(rec)
        if not a.no_peers:
            runs["lammps_1rank"].append(lammps(1))
            runs["lammps_2ranks"].append(lammps(2))
        for c in cpus:
            runs[f"ours_cpu{c}"].append(ours(1, c)["particle_steps_per_s"])
        # the machine's ceiling: two independent 1-rank runs at once, one on each CPU
        procs = [subprocess.Popen(["taskset", "-c", str(c), bench] + common, stdout=subprocess.PIPE,
                                  stderr=subprocess.DEVNULL, text=True, env=env1, cwd=work) for c in cpus[:2]]
        outs = [p.communicate()[0] for p in procs]
        runs["two_independent_1rank_sum"].append(
            sum(json.loads(o.strip().splitlines()[-1])["particle_steps_per_s"] for o in outs))
        print(f"repeat {r + 1}/{a.repeats}: " + ", ".join(f"{k} {v[-1]:.3e}" for k, v in runs.items() if v),
              flush=True)

    def stats(v):
        return {"median": statistics.median(v), "min": min(v), "max": max(v), "runs": v} if v else None

    def paired(num, den):
        return statistics.median(x / y for x, y in zip(runs[num], runs[den])) if runs[num] else None

    def agreement(key, sd_key):
        # each run: the mean over its samples; the spread: sd of the samples / sqrt(samples) and
        # the spread of the run means over the repeats
        one = [rec[key] for rec in records["ours_1rank"]]
        two = [rec[key] for rec in records["ours_2ranks"]]
        n = len(one)
        diff = statistics.mean(two) - statistics.mean(one)
        sd = math.sqrt(statistics.pvariance(one) / n + statistics.pvariance(two) / n) if n > 1 else float("nan")
        return {"1rank_mean": statistics.mean(one), "2ranks_mean": statistics.mean(two), "difference": diff,
                "difference_sd_over_repeats": sd,
                "within_sample_sd_1rank": statistics.mean(rec[sd_key] for rec in records["ours_1rank"]),
                "note": "every run starts from the same state and the ranks differ from one process "
                        "only by the order of the force sums: over the timed steps the trajectories have "
                        "not yet parted (the test scenes part by 1e-9 m after some thousand steps), so "
                        "this shows the decomposition changes nothing, not two independent samples"}

    c_speeds = [statistics.median(runs[f"ours_cpu{c}"]) for c in cpus]
    result = {
        "scene": f"bench/chute developed state tiled {a.tile} x {a.tile} ({records['ours_1rank'][0]['particles']:.0f} beads), "
                 f"hooke, dt 5e-6 s, incline {a.angle} deg",
        "machine": os.uname().nodename, "cpu": cpu_model(), "cores": os.cpu_count(), "started": time.ctime(),
        "build_commit": head,  # (bench_chute does not name its build: run on a clean, built tree)
        "steps_timed": a.steps, "warmup_steps": a.warm, "repeats": a.repeats,
        "ranks_1": f"ours: bench_chute alone (no MPI), 1 OpenMP thread, pinned to CPU {a.cpu}; LAMMPS: 1 rank pinned there",
        "ranks_2": "mpirun -np 2 --bind-to core --mca btl_vader_single_copy_mechanism none, 1 OpenMP "
                   "thread a rank; ours in slabs along x (--mpi-slabs, the balance at its defaults), "
                   "LAMMPS its own spatial decomposition (benchlib's mpirun line)",
        "compilers": {"ours": "g++ 12 -O3 -march=native (CMake Release), Debian OpenMPI 4.1",
                      "lammps": "Debian lammps 20220106 package (generic x86-64 build), Debian OpenMPI 4.1"},
        "runs": {k: stats(v) for k, v in runs.items()},
        "speedup_2ranks": paired("ours_2ranks", "ours_1rank"),
        "lammps_speedup_2ranks": paired("lammps_2ranks", "lammps_1rank"),
        "ceiling_2ranks": paired("two_independent_1rank_sum", "ours_1rank"),
        "efficiency_vs_ceiling": paired("ours_2ranks", "two_independent_1rank_sum"),
        "ratio_vs_lammps_2ranks": paired("ours_2ranks", "lammps_2ranks"),
        "cpus_1thread_median": dict(zip([f"cpu{c}" for c in cpus], c_speeds)),
        "cpus_alike_within": max(c_speeds) / min(c_speeds) - 1,
        "agreement": {"mean_vx_m_s": agreement("mean_vx_m_s", "sd_vx_m_s"),
                      "packing": agreement("packing", "sd_packing")},
        "mpi_2ranks": {k: statistics.median(r[k] for r in records["ours_2ranks"]) for k in
                       ("halo_copies", "mpi_s_max", "compute_s_max", "compute_s_min", "rebalances", "wall_s")},
        "halo": {"list_entries_per_bead_1rank": statistics.mean(r["list_entries_per_bead"] for r in records["ours_1rank"]),
                 "list_entries_per_bead_2ranks": statistics.mean(r["list_entries_per_bead"] for r in records["ours_2ranks"])},
    }
    if not a.no_agreement:
        result["agreement_ensemble"] = ensemble_agreement(a, bench, state, mpirun, env1, work)
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(result, f, indent=1)
    print(json.dumps({k: result[k] for k in ("speedup_2ranks", "lammps_speedup_2ranks", "ceiling_2ranks",
                                             "cpus_alike_within")}))


if __name__ == "__main__":
    main()
