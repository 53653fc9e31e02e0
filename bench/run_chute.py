#!/usr/bin/python3
"""Runs bench/chute with this engine, LAMMPS and LIGGGHTS side by side on this machine.

Same initial state (written by bench_chute), same physics (linear spring-dashpot, see
peers/in.lammps), 1 and 2 threads (ours: OpenMP; peers: MPI ranks, the Debian packages have no
OpenMP styles), several repeats each; writes docs/results/bench/chute.json with the median and
spread of particle-steps per second and the ratios.

usage: bench/run_chute.py [--sizes 30000,135000] [--repeats 3] [--steps 1000] [--warm 2000]
"""
import argparse, json, math, os, re, statistics, subprocess, sys, tempfile, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(cmd, env=None):
    out = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=WORK)
    if out.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{out.stdout[-2000:]}\n{out.stderr[-2000:]}")
    return out.stdout


def ours(n, threads, a):
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), OMP_PROC_BIND="true")
    line = run([BENCH, str(n), str(a.steps), str(a.warm), str(a.angle), "hooke", "1.0"], env)
    rec = json.loads(line.strip().splitlines()[-1])
    return rec["particle_steps_per_s"], rec


def peer(exe, script, n, ranks, data, a):
    th = math.radians(a.angle)
    m_eff = 2500 * 4 / 3 * math.pi * 2.466e-3 ** 3 / 2
    zeta = -math.log(0.5) / math.sqrt(math.pi ** 2 + math.log(0.5) ** 2)
    gamma = 2 * zeta * math.sqrt(25000 / m_eff)  # 1/s, times m* inside the peers
    cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks), exe] if ranks > 1 else [exe]
    cmd += ["-in", script, "-log", "none", "-var", "DATA", data, "-var", "ANGLE_SIN", f"{math.sin(th):.10f}",
            "-var", "ANGLE_COS", f"{math.cos(th):.10f}", "-var", "WARM", str(a.warm), "-var", "STEPS",
            str(a.steps), "-var", "GAMMA", f"{gamma:.6f}"]
    txt = run(cmd)
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", txt)
    t, _, steps, atoms = loops[-1]
    return int(atoms) * int(steps) / float(t)


def main():
    global WORK, BENCH
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="30000,135000")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--warm", type=int, default=2000)
    ap.add_argument("--angle", type=float, default=26.0)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "results", "bench", "chute.json"))
    a = ap.parse_args()
    BENCH = os.path.join(a.build, "bench", "bench_chute")
    WORK = tempfile.mkdtemp(prefix="chute_bench_")
    result = {"scene": "periodic chute, monodisperse R = 2.466 mm, rho 2500, hooke kn 25000 N/m e_n 0.5 "
                       "kt 5250 N/m mu tan30, dt 5e-6 s, incline %.1f deg, flow ~20 d deep" % a.angle,
              "machine": os.uname().nodename, "cores": os.cpu_count(), "started": time.ctime(),
              "steps_timed": a.steps, "warmup_steps": a.warm, "repeats": a.repeats,
              "compilers": {"ours": "g++ 12 -O3 -march=native (CMake Release)",
                            "lammps": "Debian lammps 20220106 package (generic x86-64 build)",
                            "liggghts": "Debian liggghts 3.8.0 package"},
              "sizes": {}}
    for n in [int(s) for s in a.sizes.split(",")]:
        data = os.path.join(WORK, f"chute_{n}.data")
        env = dict(os.environ, OMP_NUM_THREADS="1", BENCH_WRITE_LAMMPS_DATA=data)
        run([BENCH, str(n), "1", "0", str(a.angle), "hooke", "1.0"], env)
        res = {}
        for threads in (1, 2):
            runs = {"ours": [], "lammps": [], "liggghts": []}
            for r in range(a.repeats):
                runs["ours"].append(ours(n, threads, a)[0])
                runs["lammps"].append(peer("lmp", os.path.join(ROOT, "bench", "peers", "in.lammps"), n, threads, data, a))
                runs["liggghts"].append(peer("liggghts", os.path.join(ROOT, "bench", "peers", "in.liggghts"), n, threads, data, a))
                print(n, threads, r, {k: "%.3e" % v[-1] for k, v in runs.items()}, flush=True)
            res[f"{threads}_thread"] = {k: {"median": statistics.median(v), "min": min(v), "max": max(v), "runs": v}
                                        for k, v in runs.items()}
        o1, l1 = res["1_thread"]["ours"]["median"], res["1_thread"]["lammps"]["median"]
        res["ratio_vs_lammps_1thread"] = o1 / l1
        res["ratio_vs_liggghts_1thread"] = o1 / res["1_thread"]["liggghts"]["median"]
        res["speedup_2threads"] = res["2_thread"]["ours"]["median"] / o1
        res["lammps_speedup_2ranks"] = res["2_thread"]["lammps"]["median"] / l1
        result["sizes"][str(n)] = res
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(result, f, indent=1)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
