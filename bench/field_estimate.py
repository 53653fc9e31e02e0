#!/usr/bin/python3
"""The cost of a field-scale avalanche path on a cluster, on paper, from this engine's measured
per-bead costs (docs/scaling.md, "A field-scale path"). Reads the cost per bead-step and the
memory per bead of the largest chute of docs/results/bench/chute_scaling.json, the 2-rank
efficiency of docs/results/bench/mpi.json, and writes docs/results/bench/field_estimate.json.

The flow: a released volume V of snow (bulk density rho_b) moving for T seconds as a flow of
depth H and width W down the path, its front-to-tail extent X; coarse grains of diameter d at
solid fraction phi (grain density rho_b / phi). The contact stiffness scales with d so that the
overlap under the flow's own weight stays the fraction eps of d (k = rho_b g H d / eps: linear in
d, the scaling of Thakur et al. 2016); the step is 0.1 of the critical step 2 / sqrt(k / m*),
m* = m / 2 (the drag study's fraction). Ranks: slabs along the path over the flow's extent
(the balance follows the flow), as many as keep the halo at most 5 % of a slab; at most 256.

usage: bench/field_estimate.py [--volume 3000] [--duration 60]
"""
import argparse, json, math, os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RES = os.path.join(ROOT, "docs", "results", "bench")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--volume", type=float, default=3000.0, help="released snow volume (m^3)")
    ap.add_argument("--depth", type=float, default=1.0, help="flow depth H (m)")
    ap.add_argument("--width", type=float, default=20.0, help="flow width W (m)")
    ap.add_argument("--extent", type=float, default=150.0, help="flow extent along the path X (m)")
    ap.add_argument("--duration", type=float, default=60.0, help="simulated time T (s)")
    ap.add_argument("--speed", type=float, default=10.0, help="flow speed, for the inertial number (m/s)")
    ap.add_argument("--bulk-density", type=float, default=300.0, help="rho_b (kg/m^3)")
    ap.add_argument("--phi", type=float, default=0.58, help="solid fraction of the coarse grains")
    ap.add_argument("--eps", type=float, default=1e-3, help="overlap under the flow's weight / d")
    ap.add_argument("--diameters", default="0.2,0.1,0.05,0.01", help="coarse grain diameters d (m)")
    a = ap.parse_args()
    scaling = json.load(open(os.path.join(RES, "chute_scaling.json")))
    largest = max(scaling["sizes"], key=int)
    ns = scaling["sizes"][largest]["ns_per_particle_step"]
    bpb = scaling["sizes"][largest]["bytes_per_bead"]
    mpi = json.load(open(os.path.join(RES, "mpi.json")))
    eff = mpi["speedup_2ranks"] / 2
    g = 9.81
    rows = []
    for d in [float(x) for x in a.diameters.split(",")]:
        rho_s = a.bulk_density / a.phi
        n = a.phi * a.volume / (math.pi / 6 * d ** 3)
        m = rho_s * math.pi / 6 * d ** 3
        k = a.bulk_density * g * a.depth * d / a.eps
        dt = 0.1 * 2 / math.sqrt(k / (m / 2))
        steps = a.duration / dt
        bead_steps = n * steps
        core_h = bead_steps * ns * 1e-9 / 3600
        halo_w = 2.2 * d  # 2 r + the skin (0.2 d)
        ranks = max(1, min(256, int(a.extent / (2 * halo_w / 0.05))))
        wall_h = core_h / ranks / eff
        copies = 2 * a.phi * a.width * a.depth * halo_w / (math.pi / 6 * d ** 3)  # per rank, both faces
        step_s = wall_h * 3600 / steps
        net = copies * 72 / step_s  # x, v, w: 9 doubles a copy, each step
        p_base = a.bulk_density * g * a.depth
        inertial = (a.speed / a.depth) * d / math.sqrt(p_base / rho_s)
        rows.append({"d_m": d, "grains": n, "grain_mass_kg": m, "k_n_N_m": k, "dt_s": dt, "steps": steps,
                     "bead_steps": bead_steps, "core_hours": core_h, "ranks_slabs": ranks,
                     "wall_hours": wall_h, "memory_GB": n * bpb / 1e9, "memory_per_rank_MB": n * bpb / ranks / 1e6,
                     "halo_copies_per_rank": copies, "network_MB_s_per_rank": net / 1e6,
                     "inertial_number_at_base": inertial})
    out = {"inputs": vars(a), "measured": {"ns_per_bead_step_1thread": ns, "at_beads": int(largest),
                                           "bytes_per_bead": bpb, "efficiency_2ranks": eff,
                                           "from": ["chute_scaling.json", "mpi.json"]},
           "rows": rows}
    with open(os.path.join(RES, "field_estimate.json"), "w") as f:
        json.dump(out, f, indent=1)
    for r in rows:
        print(f"d {r['d_m']:.2f} m: {r['grains']:.2e} grains, dt {r['dt_s']:.1e} s, {r['steps']:.1e} steps, "
              f"{r['core_hours']:.3g} core-h, {r['ranks_slabs']} ranks -> {r['wall_hours']:.3g} h, "
              f"{r['memory_GB']:.3g} GB, {r['network_MB_s_per_rank']:.3g} MB/s a rank, I {r['inertial_number_at_base']:.2f}")


if __name__ == "__main__":
    main()
