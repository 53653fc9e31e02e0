#!/usr/bin/python3
"""Runs bench/chute with this engine, LAMMPS and LIGGGHTS side by side on this machine.

1. The developed state: 8 748 beads (18 x 18 lattice columns, 20 d deep, a box of 19.8 d) run
   from a jittered lattice for 2 x 0.5 s (two legs of 100 000 steps; the springs restart at the
   second leg) to a dense flow (packing 0.60, mean v_x 2 m/s); written once to --state-dir.
2. Speed: the state tiled k x k along x and y (a periodic state tiled is a state of the larger
   box): k = 2 (34 992 beads) and 4 (139 968), each code on the same file with the same parameters
   (peers/in.lammps, peers/in.liggghts; the tangential laws differ in detail: docs/performance.md), 1 and 2 threads (ours: OpenMP) or MPI ranks (the Debian
   packages have no OpenMP styles), --repeats times each, interleaved; the median and spread of
   particle-steps per second, and the ratios, go to docs/results/bench/chute.json. Each code runs
   at its script's skin (ours 0.1 d, bench_chute's default; the peers 0.2 d) and, on 1 thread,
   also at the other's (ours at 0.2 d, LAMMPS at 0.1 d): ratio_vs_lammps_1thread is against
   LAMMPS at the faster of its two. Each repeat runs 1 and then 2 threads (so that a slow phase
   of a shared host hits both; speedup_2threads_paired: the median of the repeats' own 2-thread speed-ups).
3. Scaling (--scaling; --scaling-only skips step 2): ours and LAMMPS (unless --no-peers),
   1 thread, k = 1, 2, 4, 11 (8 748 to 1 058 508 beads), the sizes in turn in each of --repeats
   rounds (1e6: 300 timed steps after 50): cost per particle-step, memory per bead and how much
   of it is on huge pages, to docs/results/bench/chute_scaling.json.
Our runs use OpenMP's default wait policy unless --omp-wait-policy is given (2 threads are also
timed under PASSIVE). Every code's 1-thread / 1-rank runs are pinned to one CPU (--cpu, default the
last); ours also runs on 1 thread on every CPU in each repeat (ours_cpu<c>), which shows whether the
host's CPUs run alike (a 2-thread run goes at the pace of the slower one).

usage: bench/run_chute.py [--repeats 3] [--steps 1000] [--warm 200] [--scaling | --scaling-only]
"""
import argparse, json, os, re, statistics, tempfile, time

from benchlib import ROOT, cpu_model, peer_command, peer_speed, sh
PATCH = 8748


def run(cmd, env=None):
    return sh(cmd, with_thp(env), WORK)[0]


HUGEPAGES = False


def with_thp(env):
    """--hugepages: glibc's malloc asks for transparent huge pages (every code alike)."""
    env = dict(env if env is not None else os.environ)
    if HUGEPAGES:
        env["GLIBC_TUNABLES"] = "glibc.malloc.hugetlb=1"
    return env


def make_state(a):
    """The developed patch: two legs of 100 000 steps from the lattice (1 thread: bitwise
    reproducible on one machine)."""
    os.makedirs(a.state_dir, exist_ok=True)
    leg1, leg2 = os.path.join(a.state_dir, "chute_leg1.data"), os.path.join(a.state_dir, "chute_developed.data")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    if not os.path.exists(leg1):
        print("making the developed state, leg 1 of 2 (about 2 minutes)", flush=True)
        run([BENCH, "--particles", str(PATCH), "--warmup", "0", "--steps", "100000", "--write-state", leg1 + ".tmp"], env)
        os.replace(leg1 + ".tmp", leg1)
    if not os.path.exists(leg2):
        print("making the developed state, leg 2 of 2", flush=True)
        run([BENCH, "--read-state", leg1, "--warmup", "0", "--steps", "100000", "--write-state", leg2 + ".tmp"], env)
        os.replace(leg2 + ".tmp", leg2)
    return leg2


def make_rough_state(a):
    """The nearly steady flow for the agreement check: the same 8 748 beads over a rough base (289
    fixed beads) at 21.5 deg, 400 000 steps (2 s) from the lattice, 1 thread (11 minutes)."""
    os.makedirs(a.state_dir, exist_ok=True)
    path = os.path.join(a.state_dir, "chute_rough_21.5.data")
    if not os.path.exists(path):
        print("making the rough-base state (about 11 minutes)", flush=True)
        run([BENCH, "--particles", str(PATCH), "--rough-base", "--angle", "21.5", "--warmup", "0", "--steps",
             "400000", "--write-state", path + ".tmp"], dict(os.environ, OMP_NUM_THREADS="1"))
        os.replace(path + ".tmp", path)
    return path


def scaling_steps(k, a):
    """Timed and warm-up steps of the scaling study at tile k: a.steps and a.warm, but at most
    300 and 50 for the 1e6-bead state."""
    return (a.steps, a.warm) if k < 11 else (min(a.steps, 300), min(a.warm, 50))


def pin(cmd, threads, a, cpu=None):
    """A 1-thread (1-rank) command pinned to --cpu (or cpu): every code's 1-thread runs on the
    same CPU. (Unpinned, OMP_PROC_BIND=true puts our 1-thread runs on CPU 0 and the peers
    wherever the scheduler chooses; on the AMD host of docs/performance.md CPU 0 ran either code
    1.4-1.5x slower than CPU 1.)"""
    return ["taskset", "-c", str(a.cpu if cpu is None else cpu)] + cmd if threads == 1 else cmd


def ours(state, tile, threads, a, extra=(), steps=None, warm=None, wait_policy=None, cpu=None):
    """Our bead-steps/s and bench_chute's record. OpenMP's wait policy: wait_policy, else
    --omp-wait-policy, else OpenMP's default (spin a while, then sleep: what a user gets).
    1 thread: on --cpu (or cpu)."""
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), OMP_PROC_BIND="true")
    env.pop("OMP_WAIT_POLICY", None)
    if wait_policy or a.omp_wait_policy:
        env["OMP_WAIT_POLICY"] = wait_policy or a.omp_wait_policy
    cmd = ["/usr/bin/time", "-f", "MAXRSS %M"] + pin([BENCH, "--read-state", state, "--tile", str(tile), "--steps",
           str(steps or a.steps), "--warmup", str(a.warm if warm is None else warm), "--angle", str(a.angle)] + list(extra),
        threads, a, cpu)
    out, err = sh(cmd, with_thp(env), WORK)
    rec = json.loads(out.strip().splitlines()[-1])
    rec["max_rss_kb"] = int(re.findall(r"MAXRSS (\d+)", err)[-1])
    return rec["particle_steps_per_s"], rec


def peer_data(state, k):
    """The state tiled k x k as a LAMMPS data file for the peers (written once per run)."""
    data = os.path.join(WORK, f"chute_tile{k}.data")
    if not os.path.exists(data):
        run([BENCH, "--read-state", state, "--tile", str(k), "--steps", "0", "--warmup", "0",
             "--write-initial", data], dict(os.environ, OMP_NUM_THREADS="1"))
    return data


def peer(exe, script, ranks, data, a, skin_d=0.2):
    return peer_speed(run(pin(peer_command(exe, data, a.angle, a.warm, a.steps, ranks=ranks, script=script,
                                           skin_d=skin_d), ranks, a)))


def stats(v):
    return {"median": statistics.median(v), "min": min(v), "max": max(v), "runs": v}


def paired_ratio(codes):
    """The median over the repeats of ours / LAMMPS within a repeat (the codes run back to back in
    each repeat, so a slow phase of the shared machine that outlasts a repeat cancels out), LAMMPS at
    its faster skin of the repeat."""
    return statistics.median(o / max(l, ls) for o, l, ls in
                             zip(codes["ours"]["runs"], codes["lammps"]["runs"], codes["lammps_skin0.1"]["runs"]))


def main():
    global WORK, BENCH, HUGEPAGES
    ap = argparse.ArgumentParser()
    ap.add_argument("--tiles", default="2,4")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--warm", type=int, default=200)
    ap.add_argument("--angle", type=float, default=26.0)
    ap.add_argument("--scaling", action="store_true", help="also the scaling study (ours, 1 thread)")
    ap.add_argument("--no-peers", action="store_true", help="skip the side-by-side part")
    ap.add_argument("--scaling-only", action="store_true",
                    help="the scaling study only (with LAMMPS at every size), no side by side")
    ap.add_argument("--rough", action="store_true", help="also make the rough-base state (agreement)")
    ap.add_argument("--hugepages", action="store_true",
                    help="run every code with GLIBC_TUNABLES=glibc.malloc.hugetlb=1 (transparent huge pages)")
    ap.add_argument("--omp-wait-policy", default="",
                    help="OMP_WAIT_POLICY for our runs (default: unset, OpenMP's own default)")
    ap.add_argument("--tag", default="", help="suffix of the output files (e.g. _hugepages)")
    ap.add_argument("--cpu", type=int, default=max(os.sched_getaffinity(0)),
                    help="the CPU of every code's 1-thread / 1-rank runs (default: the last one)")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--state-dir", default=None, help="where the developed state is kept (default: BUILD/bench)")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "results", "bench"))
    a = ap.parse_args()
    BENCH = os.path.join(a.build, "bench", "bench_chute")
    HUGEPAGES = a.hugepages
    a.state_dir = a.state_dir or os.path.join(a.build, "bench")
    WORK = tempfile.mkdtemp(prefix="chute_bench_")
    state = make_state(a)
    if a.rough:
        make_rough_state(a)
    os.makedirs(a.out, exist_ok=True)
    meta = {"scene": "periodic chute, monodisperse R = 2.466 mm, rho 2500, hooke kn 25000 N/m e_n 0.5 "
                     "kt 5250 N/m mu tan30, dt 5e-6 s, incline %.1f deg, 20 d deep, from the developed state "
                     "(2 x 0.5 s from a lattice: packing 0.60, mean v_x 2 m/s) tiled k x k" % a.angle,
            "machine": os.uname().nodename, "cpu": cpu_model(), "cores": os.cpu_count(), "started": time.ctime(),
            "steps_timed": a.steps, "warmup_steps": a.warm, "repeats": a.repeats,
            "cpu_1thread": f"every code's 1-thread / 1-rank runs pinned to CPU {a.cpu} (taskset)",
            "omp_wait_policy_ours": a.omp_wait_policy or "unset (OpenMP's default: spin, then sleep); "
                                    "2 threads also with PASSIVE (ours_passive)",
            "transparent_huge_pages": "GLIBC_TUNABLES=glibc.malloc.hugetlb=1 for every code" if a.hugepages else "ours: the engine's own madvise(MADV_HUGEPAGE) on its arrays of 2 MiB and more (dem/big_array.h); the peers: none (the system's madvise mode)",
            "compilers": {"ours": "g++ 12 -O3 -march=native (CMake Release)",
                          "lammps": "Debian lammps 20220106 package (generic x86-64 build)",
                          "liggghts": "Debian liggghts 3.8.0 package"}}
    cpus = sorted(os.sched_getaffinity(0))
    if not a.no_peers and not a.scaling_only:
        result = dict(meta, sizes={})
        for k in [int(s) for s in a.tiles.split(",")]:
            data = peer_data(state, k)
            n = PATCH * k * k
            res = {"tile": k}
            allruns = {}
            for threads in (1, 2):
                runs = {"ours": [], "lammps": [], "liggghts": []}
                if threads > 1:
                    runs["ours_passive"] = []
                else:  # each code also at the other's skin: ours at 0.2 d, LAMMPS at 0.1 d
                    runs["ours_skin0.2"], runs["lammps_skin0.1"] = [], []
                    for c in cpus:  # ours on every CPU: how alike the CPUs are
                        runs[f"ours_cpu{c}"] = []
                allruns[threads] = runs
            # each repeat runs 1 and then 2 threads, so that a phase of the shared machine that
            # outlasts a repeat hits both (with all 1-thread repeats first, the 2-thread speed-up
            # would compare two phases of the host)
            for r in range(a.repeats):
                for threads in (1, 2):
                    runs = allruns[threads]
                    runs["ours"].append(ours(state, k, threads, a)[0])
                    if threads > 1:  # sleeping threads at every barrier: the cost on a shared machine
                        runs["ours_passive"].append(ours(state, k, threads, a, wait_policy="PASSIVE")[0])
                    else:
                        runs["ours_skin0.2"].append(ours(state, k, threads, a, extra=("--skin", "0.2"))[0])
                        runs["lammps_skin0.1"].append(peer("lmp", "in.lammps", threads, data, a, skin_d=0.1))
                        for c in cpus:
                            runs[f"ours_cpu{c}"].append(ours(state, k, threads, a, cpu=c)[0])
                    runs["lammps"].append(peer("lmp", "in.lammps", threads, data, a))
                    runs["liggghts"].append(peer("liggghts", "in.liggghts", threads, data, a))
                    print(n, threads, r, {c: "%.3e" % v[-1] for c, v in runs.items()}, flush=True)
            for threads in (1, 2):
                res[f"{threads}_thread"] = {c: stats(v) for c, v in allruns[threads].items()}
            o1, l1 = res["1_thread"]["ours"]["median"], res["1_thread"]["lammps"]["median"]
            l1s = res["1_thread"]["lammps_skin0.1"]["median"]
            # against LAMMPS at its faster skin of the two (0.2 d: its script's; 0.1 d: ours)
            res["ratio_vs_lammps_1thread"] = o1 / max(l1, l1s)
            res["ratio_vs_lammps_1thread_paired"] = paired_ratio(res["1_thread"])
            res["ratio_vs_lammps_1thread_both_skin0.2"] = res["1_thread"]["ours_skin0.2"]["median"] / l1
            res["lammps_skin0.1_vs_0.2"] = l1s / l1
            res["ratio_vs_liggghts_1thread"] = o1 / res["1_thread"]["liggghts"]["median"]
            res["speedup_2threads"] = res["2_thread"]["ours"]["median"] / o1
            res["speedup_2threads_paired"] = statistics.median(
                b / a_ for a_, b in zip(allruns[1]["ours"], allruns[2]["ours"]))
            res["speedup_2threads_passive"] = res["2_thread"]["ours_passive"]["median"] / o1
            res["lammps_speedup_2ranks"] = res["2_thread"]["lammps"]["median"] / l1
            # a host whose CPUs differ: a 2-thread run goes at the pace of its slower CPU
            by_cpu = {c: res["1_thread"][f"ours_cpu{c}"]["median"] for c in cpus}
            res["ours_1thread_slowest_cpu_vs_fastest"] = min(by_cpu.values()) / max(by_cpu.values())
            result["sizes"][str(n)] = res
        with open(os.path.join(a.out, f"chute{a.tag}.json"), "w") as f:
            json.dump(result, f, indent=1)
        print("wrote", os.path.join(a.out, f"chute{a.tag}.json"))
    if a.scaling or a.scaling_only:
        # the sizes interleaved in each round (a shared machine's slow phases hit every size alike);
        # the 1e6 state is timed over fewer steps (each costs 0.1 s)
        sizes = (1, 2, 4, 11)
        sc = dict(meta, threads=1, steps_timed={str(PATCH * k * k): scaling_steps(k, a) for k in sizes},
                  interleaved="sizes run in turn in each of the repeats", sizes={})
        speeds = {k: [] for k in sizes}
        recs = {k: [] for k in sizes}
        # LAMMPS (1 rank) over the same sizes: is a rising cost at 1e6 this engine's or the machine's?
        lammps = {k: [] for k in sizes}
        datas = {} if a.no_peers else {k: peer_data(state, k) for k in sizes}
        for r in range(a.repeats):
            for k in sizes:
                st, wu = scaling_steps(k, a)
                s_, rec = ours(state, k, 1, a, steps=st, warm=wu)
                speeds[k].append(s_)
                recs[k].append(rec)
                line = ["scaling", PATCH * k * k, r, "%.3e" % s_, "rss %.0f MB" % (rec["max_rss_kb"] / 1024),
                        "huge pages %.0f MB" % (rec.get("huge_pages_end_kB", 0) / 1024)]
                if datas:
                    lammps[k].append(peer_speed(run(pin(peer_command("lmp", datas[k], a.angle, wu, st, ranks=1), 1, a))))
                    line += ["lammps %.3e" % lammps[k][-1]]
                print(*line, flush=True)
        for k in sizes:
            n = PATCH * k * k
            sc["sizes"][str(n)] = {"particle_steps_per_s": stats(speeds[k]),
                                   "ns_per_particle_step": 1e9 / statistics.median(speeds[k]),
                                   "peak_rss_MB": max(r["max_rss_kb"] for r in recs[k]) / 1024,
                                   "rss_end_MB": max(r["rss_end_kB"] for r in recs[k]) / 1024,
                                   "huge_pages_end_MB": max(r.get("huge_pages_end_kB", 0) for r in recs[k]) / 1024,
                                   "bytes_per_bead": max(r["rss_end_kB"] for r in recs[k]) * 1024 / n}
            if lammps[k]:
                sc["sizes"][str(n)]["lammps_particle_steps_per_s"] = stats(lammps[k])
                sc["sizes"][str(n)]["lammps_ns_per_particle_step"] = 1e9 / statistics.median(lammps[k])
                sc["sizes"][str(n)]["ratio_vs_lammps"] = statistics.median(speeds[k]) / statistics.median(lammps[k])
        costs = [v["ns_per_particle_step"] for v in sc["sizes"].values()]
        ref = statistics.median(costs)
        sc["cost_spread_vs_median"] = {n: v["ns_per_particle_step"] / ref - 1 for n, v in sc["sizes"].items()}
        if all(lammps.values()):
            lc = [v["lammps_ns_per_particle_step"] for v in sc["sizes"].values()]
            sc["lammps_cost_spread_vs_median"] = {n: v["lammps_ns_per_particle_step"] / statistics.median(lc) - 1
                                                  for n, v in sc["sizes"].items()}
        sc["within_20_percent"] = all(abs(x) <= 0.2 for x in sc["cost_spread_vs_median"].values())
        with open(os.path.join(a.out, f"chute_scaling{a.tag}.json"), "w") as f:
            json.dump(sc, f, indent=1)
        print("wrote", os.path.join(a.out, f"chute_scaling{a.tag}.json"))
    # the plots (chute.png, chute_scaling.png) of what this run wrote
    import plot_chute
    if not a.no_peers and not a.scaling_only:
        plot_chute.speeds_plot(os.path.join(a.out, f"chute{a.tag}.json"), os.path.join(a.out, f"chute{a.tag}.png"))
    if a.scaling or a.scaling_only:
        plot_chute.scaling_plot(os.path.join(a.out, f"chute_scaling{a.tag}.json"),
                                os.path.join(a.out, f"chute_scaling{a.tag}.png"))


if __name__ == "__main__":
    main()
