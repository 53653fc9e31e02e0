#!/usr/bin/python3
"""Draws a drag-study sweep (drag_study --sweep): C_d against the measured h_o / h_top for each
obstacle shape, with each case's 95 % interval, beside what Favier et al. 2009 state for their
fig. 9: C_d in 1.5-2.5 at Fr about 5.5, the full-scale law C_d = 10.8 Fr^-1.3 (1.18 at Fr 5.5),
immersed obstacles' C_d rising as h_o / h_top falls, emerged ones rising from h_o / h_top = 1 to 2
and flat beyond, the frontal obstacle about 1.3 times the 45 deg one.

Usage: scripts/plot_sweep.py SWEEP_DIR   (reads SWEEP_DIR/summary.csv and each case's
centreline.csv, writes SWEEP_DIR/cd_vs_ho_htop.png and SWEEP_DIR/sweep_report.json)

sweep_report.json holds what the paper's claims are read against:
  frontal_over_45deg   per target ratio present for both shapes: C_d frontal / C_d 45 deg, its
                       95 % half width from the two cases' C_d intervals (first order:
                       ratio x sqrt((e_f / C_f)^2 + (e_45 / C_45)^2)), and the mean over the heights
  tallest_over_unity   per shape: C_d of the tallest case over C_d of the case whose measured
                       h_o / h_top is nearest 1 (the paper: about 1.3)
  common_flow          per case: C_d with the flow at D_c (Phi U^2 h_top) replaced by its mean
                       over the cases, C_d x (Phi U^2 h_top) / mean(Phi U^2 h_top): all cases share
                       one inflow, and each reads the flow in its own steady phase (the central
                       three fifths of its own load history), so this is the answer's sensitivity
                       to that choice
  far_field            per case: the centre line's bulk velocity at the farthest windows
                       (D_s / l_o >= 10, from its centreline.csv) and its relative difference from
                       the mean over the cases: an obstacle whose influence reached that far
                       would slow it there (the sweep's replayed inflow lies farther upstream)
"""
import csv
import json
import math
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
    curves = {}
    for shape, (marker, colour, label) in STYLE.items():
        pts = [(number(r["h_o_over_h_top"]), number(r["Cd"]), number(r["Cd_ci95"]))
               for r in rows if r["shape"] == shape]
        pts = sorted(p for p in pts if p[0] == p[0] and p[1] == p[1])
        if not pts:
            continue
        x, y, e = zip(*pts)
        e = [v if v == v else 0 for v in e]
        ax.errorbar(x, y, yerr=e, fmt=marker + "-", color=colour, capsize=3, label=label)
        curves[shape] = (x, y)
    # the paper's statements on the curve's shape, drawn from this sweep's own points: the tallest
    # about 30 % above the point at h_o = h_top, and the frontal obstacle about 1.3 x the 45 deg one
    for shape, (marker, colour, label) in STYLE.items():
        if shape not in curves:
            continue
        x, y = curves[shape]
        k = min(range(len(x)), key=lambda i: abs(x[i] - 1))
        if x[-1] > 1.5:
            ax.plot([x[-1]], [1.3 * y[k]], marker="_", ms=18, mew=2, color=colour, ls="none",
                    label="paper: tallest about 1.3 x $C_d$ at $h_o = h_{top}$ (%s)" % label)
    if "45deg" in curves:
        x, y = curves["45deg"]
        ax.plot(x, [1.3 * v for v in y], ls="--", lw=1, color="C0", alpha=0.6,
                label="paper: frontal about 1.3 x 45 deg (1.3 x this 45 deg curve)")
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
    report(d, rows)


def report(d, rows):
    """sweep_report.json (module docstring)."""
    by = {}
    for r in rows:
        by[(r["shape"], number(r["target_ratio"]))] = r
    out = {"frontal_over_45deg": [], "tallest_over_unity": {}, "far_field": []}
    ratios = []
    for (shape, t), r in sorted(by.items()):
        if shape != "frontal" or ("45deg", t) not in by:
            continue
        q = by[("45deg", t)]
        cf, ef, c4, e4 = (number(r["Cd"]), number(r["Cd_ci95"]), number(q["Cd"]),
                          number(q["Cd_ci95"]))
        ratio = cf / c4
        ratios.append(ratio)
        out["frontal_over_45deg"].append({
            "target_ratio": t, "h_o_over_h_top_frontal": number(r["h_o_over_h_top"]),
            "h_o_over_h_top_45deg": number(q["h_o_over_h_top"]), "ratio": ratio,
            "ci95": ratio * math.hypot(ef / cf, e4 / c4)})
    if ratios:
        out["frontal_over_45deg_mean"] = sum(ratios) / len(ratios)
        out["frontal_over_45deg_range"] = [min(ratios), max(ratios)]
    for shape in STYLE:
        pts = [r for r in rows if r["shape"] == shape]
        if len(pts) < 2:
            continue
        tallest = max(pts, key=lambda r: number(r["h_o_m"]))
        unity = min(pts, key=lambda r: abs(number(r["h_o_over_h_top"]) - 1))
        out["tallest_over_unity"][shape] = {
            "tallest_case": tallest["case"], "unity_case": unity["case"],
            "ratio": number(tallest["Cd"]) / number(unity["Cd"])}
    q = [number(r["phi_mean"]) * number(r["U_mean_m_s"]) ** 2 * number(r["h_top_m"]) for r in rows]
    if q:
        qm = sum(q) / len(q)
        out["common_flow"] = [{"case": r["case"], "Cd": number(r["Cd"]),
                               "Cd_common_flow": number(r["Cd"]) * qi / qm,
                               "flow_over_mean": qi / qm} for r, qi in zip(rows, q)]
    far = []
    for r in rows:
        path = os.path.join(d, r["case"], "centreline.csv")
        if not os.path.exists(path):
            continue
        cl = [c for c in csv.DictReader(open(path)) if number(c["ds_over_lo"]) >= 10]
        if cl:
            u = sum(number(c["ux_bulk_m_s"]) for c in cl) / len(cl)
            ds = [number(c["ds_over_lo"]) for c in cl]
            far.append({"case": r["case"], "ds_over_lo_range": [min(ds), max(ds)],
                        "ux_bulk_m_s": u})
    if far:
        mean = sum(f["ux_bulk_m_s"] for f in far) / len(far)
        for f in far:
            f["rel_diff_from_mean"] = f["ux_bulk_m_s"] / mean - 1
        out["far_field"] = far
        out["far_field_max_abs_rel_diff"] = max(abs(f["rel_diff_from_mean"]) for f in far)
    path = os.path.join(d, "sweep_report.json")
    with open(path + ".tmp", "w") as f:
        json.dump(out, f, indent=1)
    os.replace(path + ".tmp", path)
    print("[plot_sweep] wrote", path)


if __name__ == "__main__":
    main()
