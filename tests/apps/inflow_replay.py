#!/usr/bin/env python3
"""The drag study's inflow record and replay (Measurements/Inflow record distance, Time/Inflow
file) on a reduced quick scene (2 000 beads, 0.6 s of flow, windows within 7.5 l_o of the face).

usage: inflow_replay.py DRAG_STUDY_EXECUTABLE SCRATCH_FOLDER

Checks: the recording run writes inflow.bin and names its section, grain count and slab frames;
the replay (Time/Inflow mode = slab, the default: a short canal from upstream of that section, no
tank, the recorded slab driving the flow) applies every frame at its time (none skipped), adds
every grain (none pending or lost), closes its mass balance (the run completes: the engine's
balance check stops it otherwise), and gives the recorded run's steady load and h_top within 6 %
(measured: +1.9 % and +1.4 %; the crossings replay of the same record: -6 % and +6 %); a replay
interrupted (SIGKILL after its first checkpoints) and resumed ends with the uninterrupted
replay's summary, every entry but the wall time; a replay with Time/Deposit file, or with
windows upstream of the section, is refused naming the entries; a sweep on the replay (--sweep
with Time/Inflow file, an obstacle half the flow's depth and one twice it) replays every grain
into each case, with no deposit, each case with its own obstacle, the immersed one taking the
smaller load.
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import time

COMMON = ["--preset", "quick",
          "--set", "Grains/Number of particles=2000",
          "--set", "Time/Deposition maximum time=0.1",
          "--set", "Time/Flow time=0.6",
          "--set", "Output/VTK interval=0",
          "--set", "Output/Progress interval=30",
          "--set", "Output/Plots=false",
          "--set", "Measurements/Window positions=2.5, 5",
          "--set", "Measurements/Fine window last=7",
          "--set", "Measurements/Influence reference windows=7"]
ENV = dict(os.environ, OMP_NUM_THREADS="1", OMP_WAIT_POLICY="PASSIVE")


def run(exe, args, check=True):
    p = subprocess.run([exe] + COMMON + args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True, env=ENV)
    if check and p.returncode != 0:
        sys.exit("FAIL: %s exited %d:\n%s" % (" ".join(args), p.returncode, p.stdout[-3000:]))
    return p


def summary(folder):
    with open(os.path.join(folder, "summary.json")) as f:
        return json.load(f)


def main(exe, scratch):
    shutil.rmtree(scratch, ignore_errors=True)
    os.makedirs(scratch)
    rec, rep, rep2 = (os.path.join(scratch, n) for n in ("rec", "rep", "rep_resumed"))
    run(exe, ["--set", "Measurements/Inflow record distance=0.35", "--output", rec])
    a = summary(rec)
    inflow = os.path.join(rec, "inflow.bin")
    assert os.path.exists(inflow), "no inflow.bin"
    assert abs(a["inflow_record_section_x_m"] - 0.6) < 1e-12, a["inflow_record_section_x_m"]
    assert a["inflow_recorded_grains"] > 500, a["inflow_recorded_grains"]

    run(exe, ["--set", "Time/Inflow file=" + inflow, "--output", rep])
    b = summary(rep)
    assert a["inflow_slab_frames"] > 1000, a["inflow_slab_frames"]
    print("recorded %d grains and %d slab frames; replay: %d grains added, %d pending, %d lost, "
          "%d frames applied, %d skipped" %
          (a["inflow_recorded_grains"], a["inflow_slab_frames"], b["inflow_replayed_grains"],
           b["inflow_pending_grains"], b["inflow_lost_grains"], b["inflow_frames_applied"],
           b["inflow_frames_skipped"]))
    print("steady load %.4f N recorded, %.4f N replayed; h_top %.4g m, %.4g m; U %.3f, %.3f m/s" %
          (a["steady_force_N"], b["steady_force_N"], a["h_top_m"], b["h_top_m"],
           a["U_mean_m_s"], b["U_mean_m_s"]))
    assert b["inflow_mode"] == "slab"
    assert b["inflow_replayed_grains"] >= a["inflow_recorded_grains"], "grains lost"
    assert b["inflow_pending_grains"] == 0 and b["inflow_lost_grains"] == 0
    assert b["inflow_frames_applied"] == a["inflow_slab_frames"], "frames"
    assert b["inflow_frames_skipped"] == 0
    assert abs(b["steady_force_N"] / a["steady_force_N"] - 1) < 0.06, "load"
    assert abs(b["h_top_m"] / a["h_top_m"] - 1) < 0.06, "h_top"

    # interrupted after its first checkpoints (every 0.6 s of wall time), then resumed
    p = subprocess.Popen([exe] + COMMON + ["--set", "Time/Inflow file=" + inflow,
                                           "--set", "Output/Checkpoint interval=0.01",
                                           "--output", rep2],
                         stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT, env=ENV)
    ckpt = os.path.join(rep2, "checkpoint", "study.ckpt")
    t0 = time.time()
    while not os.path.exists(ckpt) and time.time() - t0 < 60 and p.poll() is None:
        time.sleep(0.05)
    time.sleep(0.3)
    if p.poll() is None:
        p.send_signal(signal.SIGKILL)
    p.wait()
    assert os.path.exists(ckpt), "no checkpoint before the kill"
    run(exe, ["--set", "Time/Inflow file=" + inflow, "--set", "Output/Checkpoint interval=0.01",
              "--output", rep2, "--resume"])
    c = summary(rep2)
    diff = [k for k in b if k != "wall_time_s" and b[k] != c.get(k)]
    assert not diff, "resumed replay differs in %s" % diff

    # refusals
    p = run(exe, ["--set", "Time/Inflow file=" + inflow,
                  "--set", "Time/Deposit file=" + inflow, "--output", os.path.join(scratch, "x")],
            check=False)
    assert p.returncode != 0 and "Time/Deposit file" in p.stdout, p.stdout[-500:]
    p = run(exe, ["--set", "Time/Inflow file=" + inflow, "--set", "Measurements/Fine window last=12",
                  "--output", os.path.join(scratch, "y")], check=False)
    assert p.returncode != 0 and "upstream of the replayed section" in p.stdout, p.stdout[-500:]

    # the obstacle sweep on the replay: every case replays the one record into its own canal
    sw = os.path.join(scratch, "sweep")
    run(exe, ["--set", "Time/Inflow file=" + inflow, "--sweep", "--ratios", "0.5,2",
              "--flow-depth", "0.007", "--shapes", "frontal", "--output", sw])
    loads = []
    for r in (0.5, 2):
        s = summary(os.path.join(sw, "frontal_r%g" % r))
        assert s["inflow_replayed_grains"] == b["inflow_replayed_grains"], "sweep case lost grains"
        assert abs(s["h_o_m"] - 0.007 * r) < 1e-12, s["h_o_m"]
        prm = open(os.path.join(sw, "frontal_r%g" % r, "parameters.prm")).read().splitlines()
        dep = [l.split("=", 1)[1].strip() for l in prm if l.strip().startswith("set Deposit file")]
        assert dep == [""], "sweep case on the replay given a deposit: %s" % dep
        loads.append(s["steady_force_N"])
    assert loads[1] > loads[0] > 0, "sweep loads %s" % loads
    print("sweep on the replay: loads %s N" % loads)
    print("OK")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
