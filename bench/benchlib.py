"""What the bench/run_*.py scripts share: the chute's physics constants as the peers need them,
the peers' command line (bench/peers/in.lammps, in.liggghts), the bead-steps per second a peer
reports, and running a command that must succeed."""
import math, os, re, subprocess, sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
R, RHO, KN, E_N = 2.466e-3, 2500.0, 25000.0, 0.5  # bench/chute.cpp's beads and normal law
D = 2 * R
MASS = RHO * 4 / 3 * math.pi * R ** 3
ZETA = -math.log(E_N) / math.sqrt(math.pi ** 2 + math.log(E_N) ** 2)  # damping ratio giving e_n


def chute_dt_critical():
    """The engine's critical step of the chute's linear spring-dashpot pair (m* = m/2):
    2 / w (sqrt(1 + zeta^2) - zeta)."""
    return 2 / math.sqrt(KN / (MASS / 2)) * (math.sqrt(1 + ZETA ** 2) - ZETA)


def peer_gammas():
    """gamma_n for the peers, which multiply it by m*: 2 zeta sqrt(kn / m*) with m* = m/2 for pairs,
    and m* = m for the base wall (gamma / sqrt 2), so that e_n = 0.5 on every contact."""
    g = 2 * ZETA * math.sqrt(KN / (MASS / 2))
    return g, g / math.sqrt(2)


def peer_command(exe, data, angle_deg, warm, steps, ranks=1, sample=100000, seed=1, perturb=0.0,
                 script="in.lammps", skin_d=0.2):
    """The command line running bench/peers/<script> with `exe` on `ranks` MPI ranks; the packing
    slab is 5 d < z < 12 d, as bench_chute's default; the neighbour skin skin_d diameters."""
    th = math.radians(angle_deg)
    g, gw = peer_gammas()
    cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks), exe] if ranks > 1 else [exe]
    return cmd + ["-in", os.path.join(ROOT, "bench", "peers", script), "-log", "none", "-var", "DATA", data,
                  "-var", "ANGLE_SIN", f"{math.sin(th):.12f}", "-var", "ANGLE_COS", f"{math.cos(th):.12f}",
                  "-var", "WARM", str(warm), "-var", "STEPS", str(steps), "-var", "GAMMA", f"{g:.10f}",
                  "-var", "GAMMA_WALL", f"{gw:.10f}", "-var", "SAMPLE", str(sample),
                  "-var", "ZLO", f"{5 * D:.10g}", "-var", "ZHI", f"{12 * D:.10g}",
                  "-var", "SEED", str(seed), "-var", "PERTURB", str(perturb),
                  "-var", "SKIN", f"{skin_d * D:.10g}"]


def peer_speed(log):
    """Bead-steps per second of the last run in a LAMMPS/LIGGGHTS log."""
    t, _, steps, atoms = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms",
                                    log)[-1]
    return int(atoms) * int(steps) / float(t)


def sh(cmd, env=None, cwd=None):
    """Runs cmd; exits with its output's tail if it fails; returns (stdout, stderr)."""
    out = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=cwd)
    if out.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{out.stdout[-3000:]}\n{out.stderr[-3000:]}")
    return out.stdout, out.stderr


def cpu_model():
    """The processor as /proc/cpuinfo names it, with its family and model numbers (the VM's
    host can change between runs; speeds of different hosts are not comparable)."""
    try:
        info = open("/proc/cpuinfo").read()
    except OSError:
        return "unknown"
    field = lambda k: (re.findall(rf"^{k}\s*:\s*(.*)$", info, re.M) or ["?"])[0].strip()
    return f"{field('model name')} (family {field('cpu family')}, model {field('model')})"
