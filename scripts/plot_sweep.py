#!/usr/bin/python3
"""Draws a drag-study sweep (drag_study --sweep): C_d against the measured h_o / h_top for each
obstacle shape, with each case's 95 % interval, beside what Favier et al. 2009 state for their
fig. 9: C_d in 1.5-2.5 at Fr about 5.5, the full-scale law C_d = 10.8 Fr^-1.3 (1.18 at Fr 5.5),
immersed obstacles' C_d rising as h_o / h_top falls, emerged ones rising from h_o / h_top = 1 to 2
and flat beyond, the frontal obstacle about 1.3 times the 45 deg one.

Usage: scripts/plot_sweep.py SWEEP_DIR   (reads SWEEP_DIR/summary.csv, writes
SWEEP_DIR/cd_vs_ho_htop.png)
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {"frontal": ("o", "C0", "frontal"), "45deg": ("s", "C3", "45 deg")}


def number(s):
    try:
        return float(s)
    except (TypeError, ValueError):
        return float("nan")


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    rows = list(csv.DictReader(open(os.path.join(d, "summary.csv"))))
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    ax.axhspan(1.5, 2.5, color="0.85", zorder=0, label="paper: $C_d$ 1.5-2.5 (Fr about 5.5)")
    ax.axhline(1.18, color="0.3", ls="--", lw=1,
               label="full-scale law $10.8\\,Fr^{-1.3}$ at Fr 5.5 (paper)")
    ax.axvline(1.0, color="0.5", ls=":", lw=1)
    ax.text(1.02, 0.02, "$h_o = h_{top}$", transform=ax.get_xaxis_transform(), fontsize=8,
            color="0.4")
    for shape, (marker, colour, label) in STYLE.items():
        pts = [(number(r["h_o_over_h_top"]), number(r["Cd"]), number(r["Cd_ci95"]))
               for r in rows if r["shape"] == shape]
        pts = sorted(p for p in pts if p[0] == p[0] and p[1] == p[1])
        if not pts:
            continue
        x, y, e = zip(*pts)
        e = [v if v == v else 0 for v in e]
        ax.errorbar(x, y, yerr=e, fmt=marker + "-", color=colour, capsize=3, label=label)
    ax.set_xlabel("$h_o / h_{top}$ (measured in each case)")
    ax.set_ylabel("$C_d$ (eq. 8)")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.set_title("Obstacle height and shape (paper fig. 9)", fontsize=10)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    tmp = os.path.join(d, "cd_vs_ho_htop.tmp.png")
    fig.savefig(tmp, dpi=130)
    os.replace(tmp, os.path.join(d, "cd_vs_ho_htop.png"))
    print("[plot_sweep] wrote", os.path.join(d, "cd_vs_ho_htop.png"))


if __name__ == "__main__":
    main()
