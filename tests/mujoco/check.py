#!/usr/bin/env python3
"""Checks every model of `linkage models` in MuJoCo.

For each model and each starting angle, `linkage export mjcf` writes the model built in its
pose at that angle; MuJoCo (RK4, timestep 1e-5 s) lets it swing freely from rest for 1 s, and
the input joint's qpos is compared every 1 ms with `linkage simulate` from the same state. The
largest |q_mujoco - q_linkage| must be <= 1e-6 rad, and MuJoCo must keep every loop closed (the
distance between the two sides of each connect, sampled every 1 ms) to < 1e-9 m. A model whose
export MuJoCo rejects fails too. Exit status 0 only if every model passes.

    python tests/mujoco/check.py [--linkage target/release/linkage] [--angles 0 120]
"""

import argparse
import csv
import io
import os
import subprocess
import sys
import tempfile
import time

import mujoco
import numpy as np

TIMESTEP = 1e-5
DURATION = 1.0
SAMPLE = 1e-3
MAX_DQ = 1e-6  # rad
MAX_GAP = 1e-9  # m


def run(linkage, *args):
    return subprocess.run([linkage, *args], check=True, capture_output=True, text=True).stdout


def models(linkage):
    return [line.split()[0] for line in run(linkage, "models").splitlines() if line.strip()]


def linkage_swing(linkage, model, q0_deg):
    text = run(linkage, "--model", model, "simulate", "--q0-deg", str(q0_deg),
               "--duration", str(DURATION), "--rate", str(1.0 / SAMPLE))
    rows = list(csv.reader(io.StringIO(text)))
    assert rows[0] == ["t", "q", "qd"], rows[0]
    return np.array([[float(v) for v in r] for r in rows[1:]])


def connect_gaps(m, d):
    """Distance between the two sides of every connect, m."""
    gaps = []
    for i in range(m.neq):
        if m.eq_type[i] != mujoco.mjtEq.mjEQ_CONNECT:
            continue
        b1, b2 = m.eq_obj1id[i], m.eq_obj2id[i]
        a1, a2 = m.eq_data[i, 0:3], m.eq_data[i, 3:6]
        p1 = d.xpos[b1] + d.xmat[b1].reshape(3, 3) @ a1
        p2 = d.xpos[b2] + d.xmat[b2].reshape(3, 3) @ a2
        gaps.append(np.linalg.norm(p1 - p2))
    return np.array(gaps)


def mujoco_swing(path, q0):
    m = mujoco.MjModel.from_xml_path(path)
    if m.opt.integrator != mujoco.mjtIntegrator.mjINT_RK4 or m.opt.timestep != TIMESTEP:
        raise RuntimeError("the export does not ask for RK4 at 1e-5 s")
    if m.nu != 1:
        raise RuntimeError(f"{m.nu} actuators, expected 1")
    joint = m.actuator_trnid[0, 0]
    adr = m.jnt_qposadr[joint]
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    if abs(d.qpos[adr] - q0) > 1e-15:
        raise RuntimeError(f"qpos0 {d.qpos[adr]} is not q0 = {q0}")
    steps = round(SAMPLE / TIMESTEP)
    n = round(DURATION / SAMPLE)
    q = np.empty(n + 1)
    q[0] = d.qpos[adr]
    gap = connect_gaps(m, d).max(initial=0.0)
    for k in range(1, n + 1):
        mujoco.mj_step(m, d, nstep=steps)
        q[k] = d.qpos[adr]
        gap = max(gap, connect_gaps(m, d).max(initial=0.0))
    return q, gap, m.neq


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--linkage", default=os.path.join(here, "..", "..", "target", "release", "linkage"))
    parser.add_argument("--angles", type=float, nargs="+", default=[0.0, 120.0],
                        help="starting crank angles, degrees")
    args = parser.parse_args()
    print(f"mujoco {mujoco.__version__}; free swing from rest, {DURATION} s, RK4 at {TIMESTEP} s; "
          f"pass: max |dq| <= {MAX_DQ} rad and closure gap < {MAX_GAP} m")
    print(f"{'model':<26}{'q0_deg':>8}{'max_dq_rad':>14}{'max_gap_m':>14}{'connects':>10}{'swing_rad':>11}  result")
    failed = []
    with tempfile.TemporaryDirectory() as tmp:
        for model in models(args.linkage):
            for a in args.angles:
                start = time.time()
                path = os.path.join(tmp, f"{model}_{a:g}.xml")
                try:
                    run(args.linkage, "--model", model, "export", "mjcf", "--q0-deg", str(a), "--out", path)
                    ref = linkage_swing(args.linkage, model, a)
                    q, gap, neq = mujoco_swing(path, ref[0, 1])
                except (subprocess.CalledProcessError, ValueError, RuntimeError) as e:
                    msg = e.stderr.strip() if isinstance(e, subprocess.CalledProcessError) else str(e)
                    print(f"{model:<26}{a:>8g}  FAIL: {msg}")
                    failed.append((model, a))
                    continue
                if len(q) != len(ref):
                    print(f"{model:<26}{a:>8g}  FAIL: {len(q)} MuJoCo samples, {len(ref)} from linkage")
                    failed.append((model, a))
                    continue
                dq = np.abs(q - ref[:, 1]).max()
                swing = ref[:, 1].max() - ref[:, 1].min()
                ok = dq <= MAX_DQ and gap < MAX_GAP
                if not ok:
                    failed.append((model, a))
                print(f"{model:<26}{a:>8g}{dq:>14.3e}{gap:>14.3e}{neq:>10}{swing:>11.3f}  "
                      f"{'ok' if ok else 'FAIL'} ({time.time() - start:.1f} s)")
    if failed:
        print(f"FAILED: {failed}")
        return 1
    print("all models pass")
    return 0


if __name__ == "__main__":
    sys.exit(main())
