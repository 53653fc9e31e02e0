#!/usr/bin/env python3
"""The drag study over 2 MPI ranks (apps/common/processes.h): the ranks' run writes what one
process writes, its balances close over the ranks, and its measurements of a state are one
process's measurements of the same state.

usage: drag_study_ranks.py MPIEXEC DRAG_STUDY_EXECUTABLE SCRATCH_FOLDER

1. A reduced quick preset (3 000 beads, 0.6 s of flow) on 2 ranks: it exits 0, writes the same
   files as the run on one process (CSV, JSON, VTK series, checkpoints), says processes = 2, and
   its mass balance (beads in the canal plus removed against inserted: 1e-12 of the mass) and
   impulse audit (1e-10 of the terms' size) close over the ranks.
2. From that run's deposit (written by 2 ranks), 0.02 s of flow on one process and on 2 ranks,
   a VTK snapshot every 0.01 s. Both start from the same state and part only by rounding (a
   bead's forces summed in another order), which the collapsing deposit's chaos amplifies (by
   0.03 s to 1e-4 m and more): the deposit's measurements (solid volume, bulk volume from the
   column tops) agree to 1e-12, and the snapshot 0.01 s after the gate, gathered from both ranks,
   holds every bead once with one process's positions to 1e-9 m and velocities to 1e-6 m/s
   (measured: 4e-14 m; the run on one process with 2 OpenMP threads instead of 1 is 2e-5 m
   apart by then; a bead missing or counted twice fails the count).
"""
import base64
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET
import zlib

ARGS = ["--preset", "quick",
        "--set", "Grains/Number of particles=3000",
        "--set", "Time/Deposition maximum time=0.1",
        "--set", "Output/VTK interval=0.05",
        "--set", "Output/Progress interval=5",
        "--set", "Output/Plots=false"]
ENV = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1",
           OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_btl="self,vader",
           OMPI_MCA_btl_vader_single_copy_mechanism="none")


def run(cmd, out):
    with open(out + ".log", "w") as log:
        rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT, env=ENV)
    if rc != 0:
        print(open(out + ".log").read())
        raise SystemExit(f"{' '.join(cmd)}: exit {rc}")
    return json.load(open(os.path.join(out, "summary.json")))


def files(folder):
    found = set()
    for root, _, names in os.walk(folder):
        for n in names:
            if not n.endswith(".tmp"):
                found.add(os.path.relpath(os.path.join(root, n), folder))
    return found


def read_vtp(path):
    """{array name: list of tuples} of a vtkXMLPolyDataWriter file (binary, zlib, UInt32 headers)."""
    arrays = {}
    for da in ET.parse(path).getroot().iter("DataArray"):
        text = "".join(da.text.split())
        blocks = struct.unpack("<I", base64.b64decode(text[:8])[:4])[0]
        head_len = 4 * ((4 * (3 + blocks) + 2) // 3)  # the header's own base64
        head = struct.unpack(f"<{3 + blocks}I", base64.b64decode(text[:head_len])[:4 * (3 + blocks)])
        data, raw, at = base64.b64decode(text[head_len:]), b"", 0
        for size in head[3:]:
            raw += zlib.decompress(data[at:at + size])
            at += size
        fmt = {"Float64": "d", "Int64": "q", "Int32": "i", "UInt64": "Q", "UInt8": "B"}[da.get("type")]
        vals = struct.unpack(f"<{len(raw) // struct.calcsize(fmt)}{fmt}", raw)
        k = int(da.get("NumberOfComponents", "1"))
        arrays[da.get("Name") or "Points"] = [vals[i:i + k] for i in range(0, len(vals), k)]
    return arrays


def beads(path):
    """id -> (position, velocity) of a particle snapshot."""
    a = read_vtp(path)
    return {i[0]: (x, v) for i, x, v in zip(a["id"], a["Points"], a["velocity"])}


def main():
    mpiexec, exe, scratch = sys.argv[1:4]
    shutil.rmtree(scratch, ignore_errors=True)
    os.makedirs(scratch)
    two = [mpiexec, "-n", "2", "--oversubscribe", exe]
    fails = []

    # 1. the whole study on 2 ranks against one process
    flow = ["--set", "Time/Flow time=0.6"]
    a1 = os.path.join(scratch, "one")
    a2 = os.path.join(scratch, "two")
    s1 = run([exe] + ARGS + flow + ["--output", a1], a1)
    s2 = run(two + ARGS + flow + ["--output", a2], a2)
    if s1.get("processes") != 1 or s2.get("processes") != 2:
        fails.append(f"processes: {s1.get('processes')}, {s2.get('processes')}; expected 1, 2")
    if files(a1) != files(a2):
        fails.append(f"files only on one process: {sorted(files(a1) - files(a2))}, only on 2 "
                     f"ranks: {sorted(files(a2) - files(a1))}")
    n = s2["n_particles"]
    if n != 3000 or s2["n_in_canal_end"] + s2["n_removed"] != n:
        fails.append(f"2 ranks: {s2['n_in_canal_end']} in canal + {s2['n_removed']} removed "
                     f"against {n} inserted (3000)")
    if not abs(s2["mass_balance_error_kg"]) <= 1e-12 * s2["mass_inserted_kg"]:
        fails.append(f"2 ranks: mass balance error {s2['mass_balance_error_kg']} kg")
    if not (s2["impulse_audit_exact"] == 1 and s2["impulse_residual_rel"] <= 1e-10):
        fails.append(f"2 ranks: impulse audit {s2['impulse_residual_rel']} of its terms (1e-10)")
    if s2["n_removed"] == 0:
        fails.append("2 ranks: no bead left the canal (the test needs a flow)")

    # 2. one state, measured on one process and on 2 ranks
    deposit = os.path.join(a2, "checkpoint", "deposit.ckpt")
    dep = ["--set", f"Time/Deposit file={deposit}", "--set", "Time/Flow time=0.02",
           "--set", "Output/VTK interval=0.01"]
    b1 = os.path.join(scratch, "deposit_one")
    b2 = os.path.join(scratch, "deposit_two")
    t1 = run([exe] + ARGS + dep + ["--output", b1], b1)
    t2 = run(two + ARGS + dep + ["--output", b2], b2)
    for key in ("deposit_solid_volume_m3", "deposit_volume_m3"):
        if not abs(t1[key] - t2[key]) <= 1e-12 * abs(t1[key]):
            fails.append(f"{key}: {t1[key]} on one process, {t2[key]} on 2 ranks")
    snap = os.path.join("vtk", "particles_00001.vtp")  # 0.01 s after the gate opened
    p1, p2 = beads(os.path.join(b1, snap)), beads(os.path.join(b2, snap))
    if len(p1) != n or sorted(p1) != sorted(p2):
        fails.append(f"snapshot: {len(p1)} beads on one process, {len(p2)} on 2 ranks "
                     f"({len(set(p1) ^ set(p2))} ids in one only; {n} inserted)")
    else:
        dx = max(max(abs(a - b) for a, b in zip(p1[i][0], p2[i][0])) for i in p1)
        dv = max(max(abs(a - b) for a, b in zip(p1[i][1], p2[i][1])) for i in p1)
        print(f"snapshot 0.01 s after the gate: {n} beads, positions within {dx:.3g} m, "
              f"velocities within {dv:.3g} m/s")
        if not (dx <= 1e-9 and dv <= 1e-6):
            fails.append(f"snapshot: positions {dx:.3g} m apart (1e-9), velocities {dv:.3g} m/s (1e-6)")
    if fails:
        print("\n".join(fails))
        raise SystemExit(1)
    print("drag study on 2 ranks: same files, balances closed, the same state measured alike")


if __name__ == "__main__":
    main()
