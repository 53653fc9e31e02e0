#!/usr/bin/python3
"""Run time against error: the accuracy knobs of the engine, measured.

For the drag study's quick scene and for the chute, runs the same case with the time step as a
fraction of the critical step and with the neighbour skin varied, and with several seeds at the
default settings (the run-to-run spread: a difference below it is noise, not error). The error of
each quantity is its relative difference from the reference run (the smallest time step). Writes
docs/results/bench/pareto_<scene>.json and pareto_<scene>.png (error against wall time).

usage: bench/run_pareto.py --scene drag|chute [--threads 1] [--state FILE (chute)]
A run already in the JSON (same scene, same knob values, same executable) is not repeated: the
script can be interrupted and started again. A JSON written with another executable (another
build) is moved aside to <name>.json.prev and the runs start afresh.
"""
import argparse, hashlib, json, math, os, statistics, sys, tempfile, time

from benchlib import ROOT, chute_dt_critical, cpu_model, sh

DRAG_QUANTITIES = ["steady_force_N", "h_top_m", "U_mean_m_s", "phi_mean", "Cd"]
CHUTE_QUANTITIES = ["mean_vx_m_s", "packing"]


def drag_case(a, knobs, work):
    out = os.path.join(work, "drag_%s" % "_".join(f"{k}{v}" for k, v in sorted(knobs.items())))
    cmd = [os.path.join(a.build, "apps", "drag_study", "drag_study"), "--preset", "quick", "--output", out,
           "--set", "Output/VTK interval=0", "--set", "Output/Plots=false", "--set", "Output/Checkpoint interval=0",
           "--set", f"Time/Time step fraction={knobs['dt_fraction']}", "--set", f"Time/Verlet skin={knobs['skin']}",
           "--set", f"Grains/Seed={knobs['seed']}"]
    env = dict(os.environ, OMP_NUM_THREADS=str(a.threads), OMP_WAIT_POLICY="PASSIVE")
    t0 = time.time()
    sh(cmd, env)
    wall = time.time() - t0
    s = json.load(open(os.path.join(out, "summary.json")))
    rec = {q: s[q] for q in DRAG_QUANTITIES}
    rec.update(wall_s=wall, steps=s["steps"], dt_s=s["dt_s"])
    return rec


def chute_case(a, knobs, work):
    dt = knobs["dt_fraction"] * a.chute_dt_critical
    steps = int(round(a.chute_time / dt))
    cmd = [os.path.join(a.build, "bench", "bench_chute"), "--read-state", a.state, "--warmup", "0",
           "--steps", str(steps), "--dt", repr(dt), "--skin", str(knobs["skin"]), "--perturb", "1e-9",
           "--seed", str(knobs["seed"]), "--sample-every", str(max(1, steps // 20))]
    env = dict(os.environ, OMP_NUM_THREADS=str(a.threads), OMP_WAIT_POLICY="PASSIVE")
    t0 = time.time()
    r = json.loads(sh(cmd, env)[0].strip().splitlines()[-1])
    wall = time.time() - t0
    return {"mean_vx_m_s": r["mean_vx_m_s"], "packing": r["packing"], "wall_s": wall, "steps": steps, "dt_s": dt}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", choices=["drag", "chute"], required=True)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--state", help="chute: the developed state to start from")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=None)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--plot-only", action="store_true", help="redraw the PNG from the JSON")
    a = ap.parse_args()
    a.out = a.out or os.path.join(ROOT, "docs", "results", "bench", f"pareto_{a.scene}.json")
    if a.plot_only:
        res = json.load(open(a.out))
        q = DRAG_QUANTITIES if a.scene == "drag" else CHUTE_QUANTITIES
        analyse(res, q)
        save(res, a.out)
        return plot(res, q, os.path.splitext(a.out)[0] + ".png")
    if a.scene == "drag":
        # the quick preset's defaults: dt fraction 0.2, skin 0 (= 0.2 d); reference 0.05
        default = {"dt_fraction": 0.2, "skin": 0, "seed": 1}
        reference = dict(default, dt_fraction=0.05)
        sweep = [dict(default, dt_fraction=f) for f in (0.1, 0.3, 0.4, 0.5)]
        sweep += [dict(default, skin=s) for s in (0.1, 0.4, 0.8)]
        case, quantities = drag_case, DRAG_QUANTITIES
    else:
        if not a.state:
            sys.exit("--scene chute needs --state (a developed chute state written by bench_chute)")
        a.chute_dt_critical = chute_dt_critical()
        a.chute_time = 0.1
        # bench_chute's defaults: dt 5e-6 s, skin 0.1 d
        default = {"dt_fraction": round(5e-6 / a.chute_dt_critical, 4), "skin": 0.1, "seed": 1}
        reference = dict(default, dt_fraction=0.01)
        sweep = [dict(default, dt_fraction=f) for f in (0.03, 0.15, 0.3, 0.45)]
        sweep += [dict(default, skin=s) for s in (0.05, 0.2, 0.4, 0.8)]
        case, quantities = chute_case, CHUTE_QUANTITIES
    seeds = [dict(default, seed=s) for s in range(2, a.seeds + 1)]
    exe = os.path.join(a.build, "apps", "drag_study", "drag_study") if a.scene == "drag" else \
        os.path.join(a.build, "bench", "bench_chute")
    with open(exe, "rb") as f:
        exe_hash = hashlib.sha256(f.read()).hexdigest()
    res = json.load(open(a.out)) if os.path.exists(a.out) else {"scene": a.scene, "runs": []}
    if res["runs"] and res.get("executable_sha256") != exe_hash:
        os.replace(a.out, a.out + ".prev")  # another build's runs: not mixed with this one's
        print("runs of another executable moved to %s.prev" % a.out, flush=True)
        res = {"scene": a.scene, "runs": []}
    res.update(threads=a.threads, machine=os.uname().nodename, cpu=cpu_model(), default=default, reference=reference,
               executable_sha256=exe_hash)
    work = tempfile.mkdtemp(prefix=f"pareto_{a.scene}_")
    for knobs in [reference, default] + seeds + sweep:
        if any(r["knobs"] == knobs for r in res["runs"]):
            continue
        rec = case(a, knobs, work)
        res["runs"].append({"knobs": knobs, **rec})
        print(knobs, {k: (round(v, 5) if isinstance(v, float) else v) for k, v in rec.items()}, flush=True)
        save(res, a.out)
    analyse(res, quantities)
    save(res, a.out)
    plot(res, quantities, os.path.splitext(a.out)[0] + ".png")


def analyse(res, quantities):
    """Errors against the reference run, and the seed spread sigma at the default settings. A
    run's error is the difference of two single runs, each with spread sigma: it is called noise
    when it is within 2 sqrt(2) sigma."""
    ref = next(r for r in res["runs"] if r["knobs"] == res["reference"])
    d = res["default"]
    dflt = [r for r in res["runs"] if r["knobs"]["dt_fraction"] == d["dt_fraction"] and r["knobs"]["skin"] == d["skin"]]
    res["seed_spread_relative"] = {q: statistics.stdev([r[q] for r in dflt]) / abs(statistics.mean([r[q] for r in dflt]))
                                   for q in quantities} if len(dflt) > 1 else {}
    res["noise_band_relative"] = {q: 2 * math.sqrt(2) * v for q, v in res["seed_spread_relative"].items()}
    for r in res["runs"]:
        r["error_relative"] = {q: (r[q] - ref[q]) / abs(ref[q]) for q in quantities}
        r["within_noise"] = {q: abs(r["error_relative"][q]) <= res["noise_band_relative"].get(q, 0) for q in quantities}
        r.pop("within_seed_spread", None)


def save(res, path):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(res, f, indent=1)
    os.replace(tmp, path)


def plot(res, quantities, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ncol = min(3, len(quantities))
    nrow = (len(quantities) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.6 * ncol, 3.8 * nrow), squeeze=False)
    for ax in axes.flat[len(quantities):]:
        ax.axis("off")
    d = res["default"]
    for ax, q in zip(axes.flat, quantities):
        band = res["noise_band_relative"].get(q, 0) * 100
        ax.axhspan(0, band, color="0.85", label="noise: 2 sqrt2 x seed spread")
        for r in res["runs"]:
            k = r["knobs"]
            is_ref = k == res["reference"]
            if k["skin"] != d["skin"]:
                style, lab = dict(marker="s", color="C1"), "skin %g d" % (k["skin"] or 0.2)
            elif k["seed"] != d["seed"]:
                style, lab = dict(marker="x", color="k"), "seed %d" % k["seed"]
            else:
                style, lab = dict(marker="o", color="C0"), "dt %g dt_c" % k["dt_fraction"]
            if k == d:
                lab += " (default)"
            if is_ref:
                lab += " (reference)"
            err = abs(r["error_relative"][q]) * 100
            ax.scatter(r["wall_s"], err, **style)
            ax.annotate(lab, (r["wall_s"], err), fontsize=6, xytext=(3, 2), textcoords="offset points")
        ax.set_xscale("log")
        ax.set_ylim(bottom=0)
        ax.set_xlabel("wall time (s, %d thread%s)" % (res["threads"], "s" if res["threads"] > 1 else ""))
        ax.set_ylabel("|error| vs reference (%)")
        ax.set_title(q, fontsize=9)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7, loc="upper left")
    fig.suptitle("%s: run time against error (circles: time step, squares: skin, crosses: seeds)" % res["scene"])
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print("wrote", path)


if __name__ == "__main__":
    main()
