#!/usr/bin/env python3
"""Checks every model of `linkage models` in MuJoCo.

For each model and each starting input (`--angles` in degrees for a crank, `--positions` in
metres for a linear input; `linkage models` names each model's input unit), `linkage export
mjcf` writes the model built in its pose there, and MuJoCo (RK4, timestep 1e-5 s) runs it from
rest for 1 s twice: a free swing (ctrl = 0), and driven by a constant effort T on its motor
(ctrl = T: N m on a crank, N on a linear input) against `linkage simulate --torque T`. T is
HOLD_FRACTION = 1/2 of the effort that holds the model still in its start pose, measured in
MuJoCo as a generalised force on the input joint (not through the motor): the model falls the
way it does freely, half as hard, and turns back before the free swing does, so it meets no loop
limit that the free swing does not. Each run compares the input joint's qpos every 1 ms with
`linkage simulate` from the same state: the largest |q_mujoco - q_linkage| must be <= 1e-6
(rad, or m for a linear input), and MuJoCo must keep every loop closed (the distance between
the two sides of each connect, sampled every 1 ms) to < 1e-9 m. The driven run must also leave
the free one (both from `linkage simulate`) by at least 1e3 times that tolerance, so that a
motor applying no effort misses by as much; one with the wrong sign or gain misses by the same
order. The export must be what the check assumes: the motor on a hinge (crank) or a slide
(linear input) at qpos0 = q0, and hinges + slides - 2 connects = 1 degree of freedom. A model
whose export MuJoCo rejects, or whose run `linkage simulate` refuses (at a loop that cannot
close), fails too. Exit status 0 only if every model passes.

    python tests/mujoco/check.py [--linkage target/release/linkage] [--angles 0 120]
                                 [--positions 0 0.3] [--report docs/results/mujoco.md]

`--report FILE` also writes the measured table as Markdown, with the machine, the date and the
versions, atomically (the committed `docs/results/mujoco.md` is such a file).
"""

import argparse
import csv
import datetime
import io
import os
import platform
import subprocess
import sys
import tempfile
import time

import mujoco
import numpy as np

TIMESTEP = 1e-5
DURATION = 1.0
SAMPLE = 1e-3
MAX_DQ = 1e-6  # rad, or m for a linear input
MAX_GAP = 1e-9  # m
# The driven effort, as a fraction of the effort that holds the model still in its start pose.
HOLD_FRACTION = 0.5
# The least max |q_driven - q_free| (both from `linkage simulate`) a driven run must show, rad or
# m: a motor that applies no effort then misses by 1e3 times the tolerance.
MIN_APART = 1e3 * MAX_DQ


def run(linkage, *args):
    return subprocess.run([linkage, *args], check=True, capture_output=True, text=True).stdout


def models(linkage):
    """(CLI name, input unit) of every model: "rad" for a crank, "m" for a linear input."""
    out = []
    for line in run(linkage, "models").splitlines():
        if not line.strip():
            continue
        words = line.split()
        unit = words[words.index("input:") + 1] if "input:" in words else "rad"
        if unit not in ("rad", "m"):
            raise RuntimeError(f"unknown input unit {unit!r} in: {line}")
        out.append((words[0], unit))
    return out


def start_args(unit, start):
    """The CLI's starting-input option: degrees for a crank, metres (`--q0`) for a linear input."""
    return ["--q0-deg", str(start)] if unit == "rad" else ["--q0", str(start)]


def linkage_swing(linkage, model, start, effort):
    """`linkage simulate` from rest under the constant `effort` (N m, or N): rows t, q, qd."""
    text = run(linkage, "--model", model, "simulate", *start, "--torque", repr(effort),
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


def load(path, q0, unit):
    """The exported model, checked to be what the check assumes; returns it, the input joint
    and its (hinges, slides, connects)."""
    m = mujoco.MjModel.from_xml_path(path)
    if m.opt.integrator != mujoco.mjtIntegrator.mjINT_RK4 or m.opt.timestep != TIMESTEP:
        raise RuntimeError("the export does not ask for RK4 at 1e-5 s")
    if m.nu != 1:
        raise RuntimeError(f"{m.nu} actuators, expected 1")
    joint = m.actuator_trnid[0, 0]
    want = mujoco.mjtJoint.mjJNT_HINGE if unit == "rad" else mujoco.mjtJoint.mjJNT_SLIDE
    if m.jnt_type[joint] != want:
        raise RuntimeError(f"the motor's joint is a {mujoco.mjtJoint(m.jnt_type[joint]).name}, "
                           f"expected {want.name} for an input in {unit}")
    hinges = int(np.sum(m.jnt_type == mujoco.mjtJoint.mjJNT_HINGE))
    slides = int(np.sum(m.jnt_type == mujoco.mjtJoint.mjJNT_SLIDE))
    connects = int(np.sum(m.eq_type == mujoco.mjtEq.mjEQ_CONNECT))
    if hinges + slides != m.njnt or connects != m.neq or hinges + slides - 2 * connects != 1:
        raise RuntimeError(f"{m.njnt} joints ({hinges} hinges, {slides} slides), {m.neq} equalities "
                           f"({connects} connects): not one planar degree of freedom")
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    if abs(d.qpos[m.jnt_qposadr[joint]] - q0) > 1e-15:
        raise RuntimeError(f"qpos0 {d.qpos[m.jnt_qposadr[joint]]} is not q0 = {q0}")
    return m, joint, (hinges, slides, connects)


def holding_effort(m, joint):
    """The effort on the input (N m, or N) that holds the model still in its built pose: from
    the input's acceleration at rest with no effort and with a unit generalised force on its
    joint (`qfrc_applied`, not the motor), d11 qdd = effort - hold."""
    d = mujoco.MjData(m)
    dof = m.jnt_dofadr[joint]
    mujoco.mj_forward(m, d)
    free = d.qacc[dof]
    d.qfrc_applied[dof] = 1.0
    mujoco.mj_forward(m, d)
    return float(-free / (d.qacc[dof] - free))


def mujoco_swing(m, joint, ctrl):
    """The input's qpos every SAMPLE s from rest with the motor's ctrl held at `ctrl`, and the
    largest loop gap."""
    adr = m.jnt_qposadr[joint]
    d = mujoco.MjData(m)
    d.ctrl[0] = ctrl
    mujoco.mj_forward(m, d)
    steps = round(SAMPLE / TIMESTEP)
    n = round(DURATION / SAMPLE)
    q = np.empty(n + 1)
    q[0] = d.qpos[adr]
    gap = connect_gaps(m, d).max(initial=0.0)
    for k in range(1, n + 1):
        mujoco.mj_step(m, d, nstep=steps)
        q[k] = d.qpos[adr]
        gap = max(gap, connect_gaps(m, d).max(initial=0.0))
    return q, gap


def failure(e):
    """The message of a failed export, run or load."""
    return e.stderr.strip() if isinstance(e, subprocess.CalledProcessError) else str(e)


def check_start(linkage, model, unit, a, path, table):
    """The free and the driven run of `model` from the start `a` (deg, or m for a linear
    input), one printed row each, also appended to `table` (a dict each); returns the runs that
    failed."""
    q0 = f"{a:g} {'deg' if unit == 'rad' else 'm'}"
    effort_unit = "N m" if unit == "rad" else "N"
    start = start_args(unit, a)
    label = f"{model:<26}{q0:>10}"
    began = time.time()
    try:
        run(linkage, "--model", model, "export", "mjcf", *start, "--out", path)
        free = linkage_swing(linkage, model, start, 0.0)
        m, joint, (hinges, slides, connects) = load(path, free[0, 1], unit)
    except (subprocess.CalledProcessError, ValueError, RuntimeError) as e:
        print(f"{label}  FAIL: {failure(e)}")
        return [(model, q0)]
    failed = []
    for driven in (False, True):
        effort = HOLD_FRACTION * holding_effort(m, joint) if driven else 0.0
        row = f"{label}{effort:>11.4g} {effort_unit:<4}"
        this = (model, q0, f"{effort:.4g} {effort_unit}")
        try:
            ref = linkage_swing(linkage, model, start, effort) if driven else free
            q, gap = mujoco_swing(m, joint, effort)
        except (subprocess.CalledProcessError, ValueError, RuntimeError) as e:
            print(f"{row}  FAIL: {failure(e)}")
            failed.append(this)
            continue
        if len(q) != len(ref):
            print(f"{row}  FAIL: {len(q)} MuJoCo samples, {len(ref)} from linkage")
            failed.append(this)
            continue
        dq = np.abs(q - ref[:, 1]).max()
        swing = ref[:, 1].max() - ref[:, 1].min()
        apart = np.abs(ref[:, 1] - free[:, 1]).max()
        ok = dq <= MAX_DQ and gap < MAX_GAP and (apart >= MIN_APART or not driven)
        if not ok:
            failed.append(this)
        table.append({"model": model, "q0": q0, "run": "driven" if driven else "free",
                      "effort": f"{effort:.3g} {effort_unit}", "dq": f"{dq:.1e} {unit}",
                      "gap": f"{gap:.1e} m", "swing": f"{swing:.3g} {unit}",
                      "apart": f"{apart:.3g} {unit}" if driven else "-",
                      "result": "ok" if ok else "FAIL"})
        shown = f"{apart:>10.3e} {unit:<3}" if driven else f"{'-':>10}    "
        print(f"{row}{dq:>11.3e} {unit:<3}{gap:>11.3e}{hinges:>7}{slides:>7}{connects:>9}"
              f"{swing:>7.3f} {unit:<3}{shown} {'ok' if ok else 'FAIL'} "
              f"({time.time() - began:.1f} s)")
        began = time.time()
    return failed


def write_report(path, table, linkage):
    """The measured table as Markdown, with the machine, the date and the versions, written to a
    temporary name beside `path` and renamed."""
    columns = [("model", "model"), ("q0", "q0"), ("run", "run"), ("effort", "effort T"),
               ("dq", "max \\|dq\\|"), ("gap", "max loop gap"), ("swing", "swing"),
               ("apart", "apart"), ("result", "result")]
    lines = [
        "# The MuJoCo check, measured",
        "",
        f"Written by `tests/mujoco/check.py --report` on {datetime.date.today().isoformat()}: "
        f"MuJoCo {mujoco.__version__}, NumPy {np.__version__}, Python {platform.python_version()}, "
        f"{platform.system()} {platform.machine()}, {os.cpu_count()} cores, "
        f"`{os.path.basename(linkage)}` of this checkout.",
        "",
        f"Each model from rest for {DURATION:g} s in MuJoCo (RK4, timestep {TIMESTEP:g} s) against "
        f"`linkage simulate`, sampled every {SAMPLE:g} s: free (effort 0) and driven (effort T = "
        f"{HOLD_FRACTION:g} of the one that holds the start pose, on the motor). `max |dq|`: the "
        f"largest difference of the input (rad, or m for a linear input; pass <= {MAX_DQ:g}); "
        f"`max loop gap`: the largest distance between the two sides of a connect (pass < "
        f"{MAX_GAP:g} m); `swing`: the range of q; `apart`: the largest |q_driven - q_free| in "
        f"`linkage simulate` (pass >= {MIN_APART:g}).",
        "",
        "| " + " | ".join(title for _, title in columns) + " |",
        "|" + "---|" * len(columns),
    ]
    for row in table:
        lines.append("| " + " | ".join(row[key] for key, _ in columns) + " |")
    text = "\n".join(lines) + "\n"
    folder = os.path.dirname(os.path.abspath(path))
    with tempfile.NamedTemporaryFile("w", dir=folder, delete=False, suffix=".tmp") as f:
        f.write(text)
    os.replace(f.name, path)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--linkage", default=os.path.join(here, "..", "..", "target", "release", "linkage"))
    parser.add_argument("--angles", type=float, nargs="+", default=[0.0, 120.0],
                        help="starting crank angles, degrees")
    parser.add_argument("--positions", type=float, nargs="+", default=[0.0, 0.3],
                        help="starting positions of a linear input, m")
    parser.add_argument("--report", help="also write the measured table to this Markdown file")
    args = parser.parse_args()
    print(f"mujoco {mujoco.__version__}; from rest, {DURATION} s, RK4 at {TIMESTEP} s, free (effort 0) "
          f"and driven (effort {HOLD_FRACTION} x the one that holds the start pose); pass: max |dq| <= "
          f"{MAX_DQ} (rad, or m for a linear input), closure gap < {MAX_GAP} m, and the driven run "
          f">= {MIN_APART:g} apart from the free one")
    print(f"{'model':<26}{'q0':>10}{'effort':>11}{'':5}{'max_dq':>11}{'':4}{'max_gap_m':>11}"
          f"{'hinges':>7}{'slides':>7}{'connects':>9}{'swing':>7}{'':4}{'apart':>10}{'':5}result")
    failed = []
    table = []
    with tempfile.TemporaryDirectory() as tmp:
        for model, unit in models(args.linkage):
            for a in args.angles if unit == "rad" else args.positions:
                path = os.path.join(tmp, f"{model}_{a:g}.xml")
                failed += check_start(args.linkage, model, unit, a, path, table)
    if args.report:
        write_report(args.report, table, args.linkage)
    if failed:
        print(f"FAILED: {failed}")
        return 1
    print("all models pass")
    return 0


if __name__ == "__main__":
    sys.exit(main())
