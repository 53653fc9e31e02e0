#!/usr/bin/python3
"""The drag study's quick preset on one process and on 2 MPI ranks (apps/common/processes.h: the
DEM in slabs along the canal): for each seed of the bead generator (Grains/Seed) the same study
once on 1 process (1 OpenMP thread) and once on 2 ranks (1 thread each), one after the other.

The two runs of one seed start from the same lattice and part by rounding (a pair's force summed
in another order), which the surge's chaos amplifies into two realisations: the difference of a
seed's pair is a draw of that chaos. Per quantity (the steady load F, Cd, h_top at D_c, <U_x>,
<Phi>) the mean of the paired differences (2 ranks - 1 process) with its 95 % interval (Student's
t over the seeds), against the spread of the quantity over the seeds; the runs agree when the
interval holds 0. Also the wall times (the machine's other load recorded beside them) and the
balances of every run. Writes the `drag_study_agreement` entry of docs/results/bench/mpi.json.

With --speed REPEATS it times instead: seed 1 on 1 process and on 2 ranks, alternated, REPEATS
times each, nothing else running (the entry `drag_study_speed`: the wall times and the median of
each repeat's own ratio).

usage: bench/run_drag_ranks.py [--seeds 6] [--exe build/apps/drag_study/drag_study] [--speed 3]
"""
import argparse, json, math, os, statistics, subprocess, tempfile, time

from benchlib import ROOT, cpu_model

QUANTITIES = ["steady_force_N", "Cd", "h_top_m", "ux_mean_m_s", "phi_mean", "Fr"]
# Student's t, two-sided 95 %, by degrees of freedom
T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262,
       10: 2.228, 11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145, 15: 2.131, 16: 2.120, 17: 2.110,
       18: 2.101, 19: 2.093, 20: 2.086, 21: 2.080, 22: 2.074, 23: 2.069, 24: 2.064, 25: 2.060,
       26: 2.056, 27: 2.052, 28: 2.048, 29: 2.045, 30: 2.042, 40: 2.021, 60: 2.000}


def t95(dof):
    return T95.get(dof) or T95[max(k for k in T95 if k <= dof)]


def load_average():
    return os.getloadavg()[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--exe", default=os.path.join(ROOT, "build", "apps", "drag_study", "drag_study"))
    ap.add_argument("--seeds", type=int, default=6)
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "results", "bench", "mpi.json"))
    ap.add_argument("--work", default=None, help="folder for the runs (default: a temporary one)")
    ap.add_argument("--speed", type=int, default=0, help="time REPEATS pairs of seed 1 instead")
    ap.add_argument("--previous", default=None,
                    help="a JSON this script wrote: its runs (other seeds, the same build) join these")
    a = ap.parse_args()
    work = a.work or tempfile.mkdtemp(prefix="drag_ranks_")
    env = dict(os.environ, OMP_NUM_THREADS="1", OMP_WAIT_POLICY="PASSIVE", OMPI_ALLOW_RUN_AS_ROOT="1",
               OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_btl="self,vader",
               OMPI_MCA_btl_vader_single_copy_mechanism="none")
    common = ["--preset", "quick", "--set", "Output/Plots=false", "--set", "Output/VTK interval=0"]
    def one(seed, ranks, tag=""):
        out = os.path.join(work, f"seed{seed}_ranks{ranks}{tag}")
        cmd = ([a.exe] if ranks == 1 else ["mpiexec", "-n", "2", "--oversubscribe", a.exe])
        cmd += common + ["--set", f"Grains/Seed={seed}", "--output", out]
        load0, t0 = load_average(), time.time()
        with open(out + ".log", "w") as log:
            rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
        wall = time.time() - t0
        if rc != 0:
            raise SystemExit(f"seed {seed}, {ranks} rank(s): exit {rc} (see {out}.log)")
        return json.load(open(os.path.join(out, "summary.json"))), wall, load0

    if a.speed:
        rows = []
        for k in range(a.speed):
            row = {}
            for ranks in (1, 2):
                s, wall, load0 = one(1, ranks, f"_speed{k}")
                row[str(ranks)] = {"wall_s": wall, "load_average_before": load0,
                                   "build_commit": s["build_commit"]}
                print(f"repeat {k}, {ranks} rank(s): {wall:.1f} s", flush=True)
            rows.append(row)
        ratios = [r["1"]["wall_s"] / r["2"]["wall_s"] for r in rows]
        part = {"what": "the drag study's quick preset, seed 1, on 1 process and on 2 ranks (1 OpenMP "
                        "thread each), alternated; wall time of the whole run (deposition, flow, files)",
                "build_commit": rows[0]["1"]["build_commit"], "processor": cpu_model(),
                "repeats": rows, "speedup_2ranks_median": statistics.median(ratios),
                "speedup_2ranks_range": [min(ratios), max(ratios)]}
        result = json.load(open(a.out)) if os.path.exists(a.out) else {}
        result["drag_study_speed"] = part
        with open(a.out, "w") as f:
            json.dump(result, f, indent=1)
        print(f"2 ranks / 1 process: median {part['speedup_2ranks_median']:.3f}, range {min(ratios):.3f}-{max(ratios):.3f}")
        return
    runs = []
    for seed in range(a.first_seed, a.first_seed + a.seeds):
        row = {"seed": seed}
        for ranks in (1, 2):
            s, wall, load0 = one(seed, ranks)
            row[str(ranks)] = {k: s[k] for k in QUANTITIES + [
                "build_commit", "processes", "mass_balance_error_kg", "mass_inserted_kg",
                "impulse_residual_rel", "n_removed", "steps"]}
            row[str(ranks)].update(wall_s=wall, load_average_before=load0)
            print(f"seed {seed}, {ranks} rank(s): F {s['steady_force_N']:.4f} N, Cd {s['Cd']:.4f}, "
                  f"wall {wall:.1f} s", flush=True)
        runs.append(row)
    previous = json.load(open(a.previous))["drag_study_agreement"]["runs"] if a.previous else []
    runs = previous + runs
    # the build of the runs: the one their summaries name (the binary's, not the tree's)
    builds = {r[k]["build_commit"] for r in runs for k in ("1", "2")}
    if len(builds) != 1:
        raise SystemExit(f"the runs name several builds: {sorted(builds)}")
    head = builds.pop()
    agreement = {}
    for q in QUANTITIES:
        d = [r["2"][q] - r["1"][q] for r in runs if math.isfinite(r["2"][q]) and math.isfinite(r["1"][q])]
        ones = [r["1"][q] for r in runs if math.isfinite(r["1"][q])]
        if len(d) < 2:
            continue
        mean, sd = statistics.mean(d), statistics.stdev(d)
        half = t95(len(d) - 1) * sd / math.sqrt(len(d))
        agreement[q] = {"mean_one_process": statistics.mean(ones), "sd_over_seeds": statistics.stdev(ones),
                        "mean_difference": mean, "difference_ci95": half,
                        "inside_ci95": abs(mean) <= half, "pairs": len(d)}
        print(f"{q}: 2 ranks - 1 process = {mean:.4g} +- {half:.4g} (95 %); over the seeds "
              f"{statistics.mean(ones):.4g}, sd {statistics.stdev(ones):.4g}")
    closed = all(abs(r[k]["mass_balance_error_kg"]) <= 1e-12 * r[k]["mass_inserted_kg"] and
                 r[k]["impulse_residual_rel"] <= 1e-10 for r in runs for k in ("1", "2"))
    walls = {k: statistics.median(r[k]["wall_s"] for r in runs) for k in ("1", "2")}
    part = {"what": "the drag study's quick preset (10 000 beads) per seed on 1 process and on 2 ranks "
                    "(1 OpenMP thread each); paired differences, 2 ranks - 1 process, 95 % t interval",
            "build_commit": head, "processor": cpu_model(), "seeds": len(runs),
            "quantities": agreement, "balances_closed": closed,
            # (the ensemble's wall times are not a speed measurement: builds may run beside it,
            # and 2 ranks that poll in MPI suffer most; --speed times alone)
            "wall_s_median_not_a_timing": walls, "runs": runs}
    result = json.load(open(a.out)) if os.path.exists(a.out) else {}
    result["drag_study_agreement"] = part
    with open(a.out, "w") as f:
        json.dump(result, f, indent=1)
    print(f"balances closed: {closed}; wall time medians {walls}; written to {a.out}")


if __name__ == "__main__":
    main()
