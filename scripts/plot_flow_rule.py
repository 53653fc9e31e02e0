#!/usr/bin/python3
"""Plots a flow-rule check (drag_study --flow-rule): <out>/flow_rule.png.

Left: theta_stop against the layer's h / d (bracket half-widths as error bars) and the fitted
arrest law tan theta_stop = tan theta_1 + (tan theta_2 - tan theta_1) / (1 + h / L).
Right: Fr = u / sqrt(g h) against h / h_stop(theta) for the steady stages, the fitted line, and
the published glass-bead flow rule Fr = 0.136 h / h_stop (Pouliquen 1999, GDR MiDi 2004).

usage: scripts/plot_flow_rule.py <flow-rule output folder>
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rows(path):
    with open(path) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def main(out):
    s = json.load(open(os.path.join(out, "summary.json")))
    stops = rows(os.path.join(out, "h_stop.csv"))
    points = rows(os.path.join(out, "flow_rule_points.csv"))
    stages = rows(os.path.join(out, "flow_rule.csv"))
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.5))
    br = [r for r in stops if r["status_0_bracketed_1_arrested_first_2_flowing_last"] == 0]
    a.errorbar([r["h_over_d"] for r in br], [r["theta_stop_deg"] for r in br],
               yerr=[r["theta_stop_half_width_deg"] for r in br], fmt="o", color="C0",
               capsize=3, label="arrest bracketed (this model)")
    if s.get("theta1_deg") is not None and s.get("hstop_fit_ok") == 1:
        L = s["L_over_d"]
        t1, t2 = math.tan(math.radians(s["theta1_deg"])), math.tan(math.radians(s["theta2_deg"]))
        hmax = max([r["h_over_d"] for r in br] + [10]) * 1.3
        hs = [0.3 + k * hmax / 200 for k in range(201)]
        a.plot(hs, [math.degrees(math.atan(t1 + (t2 - t1) / (1 + h / L))) for h in hs], "C0-",
               label="fit: theta1 %.1f, theta2 %.1f deg, L %.2f d" % (s["theta1_deg"], s["theta2_deg"], L))
    a.set_xlabel("h / d (layer at its last flowing stage)")
    a.set_ylabel("theta_stop (deg)")
    a.set_title("arrest angle of a layer")
    a.legend(fontsize=8)
    a.grid(alpha=0.3)
    heights = sorted({r["height_d"] for r in stages})
    # the steady points by layer (the fitted set: steady, theta_1 < theta < theta_2)
    b.plot([p["h_over_hstop"] for p in points], [p["Fr"] for p in points], "o", color="C1",
           label="steady stages (%d)" % len(points))
    if points:
        xmax = max(p["h_over_hstop"] for p in points) * 1.1
        xs = [0, xmax]
        if s.get("beta") is not None:
            b.plot(xs, [s["beta"] * x - s["gamma"] for x in xs], "C1-",
                   label="fit: beta %.3f +- %.3f, gamma %.3f +- %.3f" % (
                       s["beta"], s["beta_ci95"] or float("nan"), s["gamma"], s["gamma_ci95"] or float("nan")))
        b.plot(xs, [0.136 * x for x in xs], "k--", label="glass beads: Fr = 0.136 h / h_stop (Pouliquen 1999)")
    b.set_xlabel("h / h_stop(theta)")
    b.set_ylabel("Fr = u / sqrt(g h)")
    b.set_title("flow rule (layers %s d)" % ", ".join("%g" % h for h in heights))
    b.legend(fontsize=8)
    b.grid(alpha=0.3)
    fig.suptitle("periodic rough incline, the drag study's grains (build %s)" % s.get("build_commit", "?"),
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "flow_rule.png"), dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
