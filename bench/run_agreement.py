#!/usr/bin/python3
"""Does the chute flow of this engine agree with LAMMPS' from the same state?

Both codes start from one developed chute state (a data file written by bench_chute), each as an
ensemble of runs whose beads are displaced by up to --perturb (1e-9 m, LAMMPS' displace_atoms
random) with different seeds, and record the mean x velocity of all beads and the packing
fraction of the slab 5 d < z < 12 d every --sample steps. A code's value is the time average over
the window; its spread is the standard deviation over the ensemble. Writes
docs/results/bench/chute_agreement.json and chute_agreement.png.

usage: bench/run_agreement.py --state FILE [--seeds 4] [--steps 40000] [--sample 1000]
"""
import argparse, json, math, os, re, statistics, time

from benchlib import ROOT, peer_command, peer_speed, sh


def ours(a, seed):
    env = dict(os.environ, OMP_NUM_THREADS=str(a.threads))
    out, _ = sh([a.bench, "--read-state", a.state, "--warmup", "0", "--steps", str(a.steps), "--angle", str(a.angle),
                 "--perturb", str(a.perturb), "--seed", str(seed), "--series", "--sample-every", str(a.sample)], env)
    series = [json.loads(l) for l in out.splitlines() if l.startswith('{"sample"')]
    rec = json.loads(out.strip().splitlines()[-1])
    return [s["vx"] for s in series], [s["packing"] for s in series], rec["particle_steps_per_s"]


def lammps(a, seed):
    out, _ = sh(peer_command("lmp", a.state, a.angle, 0, a.steps, sample=a.sample, seed=1000 + seed,
                             perturb=a.perturb))
    block = out[out.rfind("Step"):]
    rows = [l.split() for l in block.splitlines()[1:]]
    rows = [r for r in rows if len(r) == 3 and re.match(r"^\d+$", r[0]) and int(r[0]) > 0]
    return [float(r[1]) for r in rows], [float(r[2]) for r in rows], peer_speed(out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--state", required=True)
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--steps", type=int, default=40000)
    ap.add_argument("--sample", type=int, default=1000)
    ap.add_argument("--angle", type=float, default=26.0)
    ap.add_argument("--perturb", type=float, default=1e-9)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "results", "bench", "chute_agreement.json"))
    a = ap.parse_args()
    a.bench = os.path.join(a.build, "bench", "bench_chute")
    runs = {"ours": [], "lammps": []}
    for seed in range(1, a.seeds + 1):
        for code, fn in (("ours", ours), ("lammps", lammps)):
            vx, pk, speed = fn(a, seed)
            runs[code].append({"seed": seed, "vx": vx, "packing": pk, "particle_steps_per_s": speed})
            print(code, seed, "vx %.4f packing %.4f" % (statistics.mean(vx), statistics.mean(pk)), flush=True)
    res = {"state": os.path.basename(a.state), "steps": a.steps, "dt_s": 5e-6, "sample_every": a.sample,
           "perturb_m": a.perturb, "slab_d": [5, 12], "started": time.ctime(), "codes": {}}
    for code, rs in runs.items():
        mv = [statistics.mean(r["vx"]) for r in rs]
        mp = [statistics.mean(r["packing"]) for r in rs]
        res["codes"][code] = {"mean_vx_m_s": statistics.mean(mv), "sd_vx_m_s": statistics.stdev(mv),
                              "packing": statistics.mean(mp), "sd_packing": statistics.stdev(mp), "runs": rs}
    o, l = res["codes"]["ours"], res["codes"]["lammps"]
    for q, sd in (("mean_vx_m_s", "sd_vx_m_s"), ("packing", "sd_packing")):
        diff = o[q] - l[q]
        # standard error of the difference of two ensemble means
        se = math.sqrt(o[sd] ** 2 / len(runs["ours"]) + l[sd] ** 2 / len(runs["lammps"]))
        res[q + "_difference"] = {"ours_minus_lammps": diff, "relative": diff / l[q], "standard_error": se,
                                  "within_2_standard_errors": abs(diff) <= 2 * se}
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(res, f, indent=1)
    print("wrote", a.out)
    plot(res, a, os.path.splitext(a.out)[0] + ".png")


def plot(res, a, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for code, col in (("ours", "C0"), ("lammps", "C3")):
        for k, r in enumerate(res["codes"][code]["runs"]):
            t = [(i + 1) * a.sample * 5e-6 for i in range(len(r["vx"]))]
            ax[0].plot(t, r["vx"], color=col, lw=1, label=code if k == 0 else None)
            ax[1].plot(t, r["packing"], color=col, lw=1, label=code if k == 0 else None)
    ax[0].set_xlabel("t from the common state (s)")
    ax[0].set_ylabel("mean bead velocity v_x (m/s)")
    ax[1].set_xlabel("t from the common state (s)")
    ax[1].set_ylabel("packing fraction, 5 d < z < 12 d")
    for x in ax:
        x.legend()
        x.grid(alpha=0.3)
    fig.suptitle("chute from one state: this engine and LAMMPS, %d perturbed runs each" % len(res["codes"]["ours"]["runs"]))
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print("wrote", path)


if __name__ == "__main__":
    main()
