#!/usr/bin/python3
"""A bad input never touches an earlier results folder (docs/reliability.md, the bad-input
catalogue): drag_study is pointed at a folder holding a finished run's files with one bad entry
at a time; each must exit non-zero with an error naming the entry and its value, and leave every
file of the folder byte for byte as it was, with nothing added.

Usage: bad_input_keeps_results.py DRAG_STUDY SCRATCH_DIR
"""
import hashlib
import os
import shutil
import subprocess
import sys


def snapshot(folder):
    out = {}
    for root, _, files in os.walk(folder):
        for f in files:
            p = os.path.join(root, f)
            with open(p, "rb") as fh:
                out[os.path.relpath(p, folder)] = hashlib.sha256(fh.read()).hexdigest()
    return out


def main():
    app, scratch = sys.argv[1], sys.argv[2]
    shutil.rmtree(scratch, ignore_errors=True)
    results = os.path.join(scratch, "results")
    os.makedirs(os.path.join(results, "checkpoint"))
    for name, text in [("summary.json", '{"Cd": 2.0}\n'), ("parameters.prm", "# earlier run\n"),
                       ("force_history.csv", "t_s,F_raw_N,F_avg_N\n0,1,1\n"),
                       ("checkpoint/deposit.ckpt", "DEMCKPT5 not really\n")]:
        with open(os.path.join(results, name), "w") as f:
            f.write(text)
    garbage = os.path.join(scratch, "garbage.ckpt")
    with open(garbage, "wb") as f:
        f.write(b"DEMCKPT5" + bytes(range(256)))
    before = snapshot(results)
    cases = [
        (["--set", "Canal/Slope=95"], ["Canal/Slope", "95"]),
        (["--set", "Canal/Gate opening=0.9"], ["gate_opening", "0.9", "wall_height"]),
        (["--set", "Time/Deposit file=" + os.path.join(scratch, "missing.ckpt")],
         ["Time/Deposit file", "missing.ckpt"]),
        (["--set", "Time/Deposit file=" + garbage], ["garbage.ckpt"]),
        (["--prm", os.path.join(scratch, "missing.prm")], ["missing.prm"]),
        (["--set", "Grains/Number of particles=-5"], ["Number of particles", "-5"]),
    ]
    failures = []
    for args, words in cases:
        cmd = [app, "--preset", "quick", "--output", results] + args
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
        text = p.stdout + p.stderr
        if p.returncode == 0:
            failures.append(f"{args}: exit status 0")
        missing = [w for w in words if w not in text]
        if missing:
            failures.append(f"{args}: the error does not name {missing}: {text.strip()[-300:]}")
        after = snapshot(results)
        if after != before:
            changed = sorted(set(after.items()) ^ set(before.items()))
            failures.append(f"{args}: the results folder changed: {changed}")
        print(f"{args}: exit {p.returncode}: {text.strip().splitlines()[-1] if text.strip() else ''}")
    if failures:
        print("\n".join(failures))
        sys.exit(1)
    print(f"all {len(cases)} bad inputs refused; the earlier results untouched")


if __name__ == "__main__":
    main()
