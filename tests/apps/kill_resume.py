#!/usr/bin/env python3
"""Kill and resume: a drag study killed with SIGKILL at random moments resumes from its last
checkpoint and ends with the same results as an uninterrupted run (bitwise at the same thread
count), and no output file is ever half written.

usage: kill_resume.py DRAG_STUDY_EXECUTABLE SCRATCH_FOLDER [SEED]

A reduced quick preset (2 000 beads, 0.25 s of flow, a checkpoint every 0.12 s of wall time) runs
once uninterrupted, then once killed twice at random moments and resumed each time. Every file
the killed run left (but the *.tmp it was writing) must parse: JSON, CSV, the VTK XML files. At
the end every CSV and VTK file equals the uninterrupted run's byte for byte, and summary.json
equals it in every key but the wall-clock ones.
"""
import csv
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

ARGS = ["--preset", "quick",
        "--set", "Grains/Number of particles=2000",
        "--set", "Time/Deposition maximum time=0.1",
        "--set", "Time/Flow time=0.25",
        "--set", "Output/VTK interval=0.05",
        "--set", "Output/Checkpoint interval=0.002",
        "--set", "Output/Progress interval=1",
        "--set", "Output/Plots=false"]
WALL_CLOCK_KEYS = {"wall_time_s", "steps_per_second", "wall_time_per_step_s"}


def run(exe, out, resume=False):
    """Starts a leg, its console to out + '.log' (a pipe left unread could stall it)."""
    cmd = [exe] + ARGS + ["--output", out] + (["--resume"] if resume else [])
    log = open(out + ".log", "a")
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT,
                            env=dict(os.environ, OMP_NUM_THREADS="2"))


def finish(p, out, what):
    if p.wait() != 0:
        print(open(out + ".log").read())
        raise SystemExit(what + " failed")


def check_whole(folder):
    """Every file but a *.tmp parses."""
    for root, _, files in os.walk(folder):
        for name in files:
            path = os.path.join(root, name)
            if name.endswith(".tmp"):
                continue
            if name.endswith(".json"):
                json.load(open(path))
            elif name.endswith(".csv"):
                with open(path, newline="") as f:
                    rows = list(csv.reader(f))
                widths = {len(r) for r in rows if r and not r[0].startswith("#")}
                if len(widths) > 1:
                    raise AssertionError(f"{path}: rows of different widths {widths}")
            elif name.endswith((".vtu", ".vtp", ".pvd")):
                ET.parse(path)


def files(folder):
    out = {}
    for root, _, names in os.walk(folder):
        for name in names:
            if name.endswith((".csv", ".vtu", ".vtp", ".pvd")):
                rel = os.path.relpath(os.path.join(root, name), folder)
                out[rel] = open(os.path.join(root, name), "rb").read()
    return out


def main():
    exe, scratch = sys.argv[1], sys.argv[2]
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else int(time.time())
    rng = random.Random(seed)
    print(f"kill_resume: seed {seed}")
    shutil.rmtree(scratch, ignore_errors=True)
    ref, killed = os.path.join(scratch, "ref"), os.path.join(scratch, "killed")
    t0 = time.time()
    os.makedirs(scratch)
    finish(run(exe, ref), ref, "the uninterrupted run")
    t_ref = time.time() - t0
    print(f"kill_resume: uninterrupted run {t_ref:.1f} s")

    resume = False
    for k in range(2):
        p = run(exe, killed, resume)
        ckpt = os.path.join(killed, "checkpoint", "study.ckpt")
        t_start = time.time()
        # wait for a checkpoint of this leg, then a random moment of the rest of the run
        while p.poll() is None and not (os.path.exists(ckpt) and
                                        os.path.getmtime(ckpt) > t_start):
            time.sleep(0.02)
        delay = rng.uniform(0.0, 0.3 * t_ref)
        time.sleep(delay)
        if p.poll() is not None:
            if k == 0:
                raise SystemExit(f"the first leg ended before its kill ({delay:.2f} s after a "
                                 "checkpoint): the scene is too small for the machine")
            print(f"kill_resume: leg {k} ended before its kill")
            break
        p.send_signal(signal.SIGKILL)
        p.wait()
        print(f"kill_resume: killed leg {k} {time.time() - t_start:.2f} s after its start")
        check_whole(killed)
        resume = True
    finish(run(exe, killed, True), killed, "the resumed run")
    check_whole(killed)

    a, b = files(ref), files(killed)
    assert a.keys() == b.keys(), f"different files: {sorted(a.keys() ^ b.keys())}"
    differ = [n for n in a if a[n] != b[n]]
    assert not differ, f"files that differ from the uninterrupted run: {differ}"
    sa = json.load(open(os.path.join(ref, "summary.json")))
    sb = json.load(open(os.path.join(killed, "summary.json")))
    keys = (sa.keys() | sb.keys()) - WALL_CLOCK_KEYS
    differ = [k for k in keys if sa.get(k) != sb.get(k)]
    assert not differ, f"summary keys that differ: {[(k, sa.get(k), sb.get(k)) for k in differ]}"
    print(f"kill_resume: {len(a)} files and {len(keys)} summary entries equal the uninterrupted"
          " run's")
    shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    main()
