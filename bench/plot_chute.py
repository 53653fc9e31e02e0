#!/usr/bin/python3
"""Plots of the chute benchmark's JSON files (bench/run_chute.py writes them and calls this).

  chute.json         -> chute.png: bead-steps per second of each code, 1 and 2 threads/ranks,
                        median with the min-max of the repeats, per size
  chute_scaling.json -> chute_scaling.png: ns per bead-step against the number of beads, ours and
                        LAMMPS (1 thread), median with min-max, and the +-20 % band about our median

usage: plot_chute.py [--dir docs/results/bench] [--tag TAG]
"""
import argparse
import json
import os
import statistics


def speeds_plot(path, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    d = json.load(open(path))
    sizes = list(d["sizes"])
    fig, axes = plt.subplots(1, len(sizes), figsize=(5 * len(sizes), 4), squeeze=False)
    codes = [("ours", "C0"), ("ours_skin0.2", "C1"), ("ours_passive", "C9"), ("lammps", "C3"),
             ("lammps_skin0.1", "C6"), ("liggghts", "C2")]
    names = {"ours": "ours (skin 0.1 d)", "ours_skin0.2": "ours, skin 0.2 d", "lammps": "LAMMPS (0.2 d)",
             "lammps_skin0.1": "LAMMPS, skin 0.1 d", "liggghts": "LIGGGHTS (0.2 d)", "ours_passive": "ours, PASSIVE"}
    for ax, n in zip(axes[0], sizes):
        r = d["sizes"][n]
        for t, threads in enumerate(("1_thread", "2_thread")):
            cpu_runs = sorted(c for c in r[threads] if c.startswith("ours_cpu"))
            present = [(c, col) for c, col in codes if c in r[threads]] + \
                [(c, f"C{4 + i}") for i, c in enumerate(cpu_runs)]
            for k, (c, col) in enumerate(present):
                s = r[threads][c]
                w = 0.8 / max(len(present), 4)
                x = t + (k - (len(present) - 1) / 2) * w
                ax.bar(x, s["median"], width=0.9 * w, color=col,
                       label=names.get(c, c.replace("ours_cpu", "ours on CPU ")))
                ax.plot([x, x], [s["min"], s["max"]], color="k", lw=1)
        ax.set_xticks([0, 1], ["1 thread / rank", "2 threads / ranks"])
        ax.set_ylabel("bead-steps per second")
        ax.set_title(f"{int(n):,} beads: ours/LAMMPS {r['ratio_vs_lammps_1thread']:.2f}, "
                     f"2-thread {r['speedup_2threads']:.2f}x")
        handles, labels = ax.get_legend_handles_labels()
        uniq = dict(zip(labels, handles))
        ax.legend(uniq.values(), uniq.keys(), fontsize=8)
    fig.suptitle("periodic chute, side by side (median, bars: min-max of the repeats)")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print("wrote", out)


def scaling_plot(path, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    d = json.load(open(path))
    ns = sorted(int(n) for n in d["sizes"])
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for key, label, col in (("particle_steps_per_s", "ours", "C0"),
                            ("lammps_particle_steps_per_s", "LAMMPS", "C3")):
        if not all(key in d["sizes"][str(n)] for n in ns):
            continue
        med = [1e9 / d["sizes"][str(n)][key]["median"] for n in ns]
        lo = [1e9 / d["sizes"][str(n)][key]["max"] for n in ns]
        hi = [1e9 / d["sizes"][str(n)][key]["min"] for n in ns]
        ax.errorbar(ns, med, yerr=[[m - l for m, l in zip(med, lo)], [h - m for m, h in zip(med, hi)]],
                    marker="o", color=col, capsize=3, label=label)
    ours = [d["sizes"][str(n)]["ns_per_particle_step"] for n in ns]
    ref = statistics.median(ours)
    ax.axhspan(0.8 * ref, 1.2 * ref, color="C0", alpha=0.12, label="+-20 % of our median")
    ax.set_xscale("log")
    ax.set_xlabel("beads")
    ax.set_ylabel("ns per bead-step (1 thread)")
    ax.set_ylim(bottom=0)
    ax.set_title("chute scaling (median, bars: min-max of the rounds)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print("wrote", out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", default=os.path.join(os.path.dirname(__file__), "..", "docs", "results", "bench"))
    ap.add_argument("--tag", default="")
    a = ap.parse_args()
    for name, fn in (("chute", speeds_plot), ("chute_scaling", scaling_plot)):
        path = os.path.join(a.dir, f"{name}{a.tag}.json")
        if os.path.exists(path):
            fn(path, os.path.join(a.dir, f"{name}{a.tag}.png"))


if __name__ == "__main__":
    main()
