#!/usr/bin/env python3
"""The GaitTrainer's dynamics terms written with CasADi, as a peer of our generated `terms`.

Builds, with CasADi SX symbolics, one function `gait_trainer_terms(q, qd)` whose one output is
the 12-vector

    [d11, dd11, c11, g, potential, kinetic, x, y, jx, jy, djx, djy]

(the fields of `linkage_runtime::Terms`, in that order; SI units: kg m^2, N m, J, m, m/rad,
m/rad^2), and writes its C with CasADi's code generator to `gait_trainer_terms.c` beside this
script. The geometry is written here from docs/gait-trainer.md#the-numbers, independently
of our code generator: the wrist O2 is the circle-circle intersection of circle(O1, L2) and
circle(O4, L4) on the models file's branch (right of O1 -> O4), the footplate O3 is the
coupler direction O1 -> O2 turned by -54 deg, 176 mm from O2, the centres of mass are the
crank axis and the segments' midpoints, and the kinetic energy is that of the links' velocities
(centres of mass and angular velocities); d11 is the sum of m |d com / dq|^2 +
I (d angle / dq)^2 of docs/gait-trainer.md#dynamics, and every derivative is CasADi's (`jacobian`).

Written for CasADi's speed, as a user after it would: with common-subexpression elimination
(`cse`), the C has 120 add, 173 mul, 21 div, 1 sqrt, 1 sin and 1 cos (without `cse`: 366, 534,
93, 1, 16 and 16); the rate of a segment's angle is cross(d, d') / L^2 of its fixed length L
(atan2 of the segment, differentiated by CasADi, gives 31 div and costs 6 % more time); d11
comes from the Jacobians (as the Hessian of the kinetic energy in qd: 127 add, 185 mul, 21 div).

The generated C is committed; CI does not run Python. `tests/build.rs` compiles it (gcc -O3
-march=native), the test `tests/tests/casadi.rs` checks it against our `GaitTrainer.terms`, and
the bench `tests/benches/dynamics.rs` times both. To regenerate (from the repository root;
requirements.txt pins CasADi):

    python3 -m venv target/casadi-venv
    target/casadi-venv/bin/pip install -r tests/benches/casadi/requirements.txt
    target/casadi-venv/bin/python tests/benches/casadi/generate.py
"""

import os

import casadi as ca

# The gait trainer's numbers (docs/gait-trainer.md#the-numbers), in SI.
O4 = ca.DM([0.5475, 0.330])
L1, L2, L3, L4 = 0.185, 0.438, 0.176, 0.454
ARM_ANGLE = -54.0 * ca.pi / 180.0
GRAVITY = 9.81
# (mass kg, Izz about the centre of mass kg m^2) of each body segment.
CRANK = (7.7, 0.1318)
COUPLER = (1.7, 0.0275)
ARM = (0.8, 0.00223)
ROCKER = (2.4, 0.04172)


def wrist(o1):
    """O2: circle(O1, L2) & circle(O4, L4), right of the directed line O1 -> O4.

    With d = O4 - O1 and D = |d|, O2 = O1 + (a/D) d + (h/D) (dy, -dx), where a is the distance
    from O1 to the chord along d and h the half chord: a/D = (L2^2 - L4^2 + D^2) / (2 D^2),
    (h/D)^2 = L2^2 / D^2 - (a/D)^2 (one square root). (dy, -dx) is d turned clockwise, so
    cross(O4 - O1, O2 - O1) = -h D < 0: the right side.
    """
    d = O4 - o1
    dd = ca.dot(d, d)
    along = (L2**2 - L4**2 + dd) / (2.0 * dd)
    across = ca.sqrt(L2**2 / dd - along**2)
    return o1 + along * d + across * ca.vertcat(d[1], -d[0])


def rotate(v, angle):
    c, s = ca.cos(angle), ca.sin(angle)
    return ca.vertcat(c * v[0] - s * v[1], s * v[0] + c * v[1])


def terms():
    """The function gait_trainer_terms(q, qd) -> 12-vector."""
    q = ca.SX.sym("q")
    qd = ca.SX.sym("qd")
    o1 = L1 * ca.vertcat(ca.cos(q), ca.sin(q))
    o2 = wrist(o1)
    # Footplate: rigid on the coupler, L3 from O2 along the coupler direction turned by -54 deg.
    o3 = o2 + L3 * rotate((o2 - o1) / L2, ARM_ANGLE)

    def angle_rate(a, b, length):
        """d phi / dq of the segment a -> b of fixed length: cross(b - a, d(b - a)/dq) / length^2."""
        d = b - a
        dd = ca.jacobian(d, q)
        return (d[0] * dd[1] - d[1] * dd[0]) / length**2

    coupler_rate = angle_rate(o1, o2, L2)
    # (mass, inertia, centre of mass, d angle / dq) of each segment; the crank's centre of mass
    # is on its axis O0, and its angle is q.
    segments = [
        (*CRANK, ca.DM.zeros(2), 1.0),
        (*COUPLER, (o1 + o2) / 2, coupler_rate),
        (*ARM, (o2 + o3) / 2, coupler_rate),
        (*ROCKER, (O4 + o2) / 2, angle_rate(O4, o2, L4)),
    ]

    kinetic = 0
    potential = 0
    d11 = 0
    for mass, inertia, com, dangle in segments:
        # The velocities are d com / dq and d angle / dq times qd.
        dcom = ca.jacobian(com, q)
        v, w = dcom * qd, dangle * qd
        kinetic += 0.5 * (mass * ca.dot(v, v) + inertia * w * w)
        d11 += mass * ca.dot(dcom, dcom) + inertia * dangle * dangle
        potential += mass * GRAVITY * com[1]

    dd11 = ca.jacobian(d11, q)
    c11 = 0.5 * dd11 * qd
    g = ca.jacobian(potential, q)
    jac = ca.jacobian(o3, q)
    jac_dq = ca.jacobian(jac, q)
    out = ca.vertcat(d11, dd11, c11, g, potential, kinetic, o3, jac, jac_dq)
    return ca.Function("gait_trainer_terms", [q, qd], [out], ["q", "qd"], ["terms"], {"cse": True})


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    f = terms()
    gen = ca.CodeGenerator("gait_trainer_terms.c", {"with_header": True})
    gen.add(f)
    cwd = os.getcwd()
    os.chdir(here)
    try:
        gen.generate()
    finally:
        os.chdir(cwd)
    print(f"CasADi {ca.__version__}: wrote {here}/gait_trainer_terms.c and .h")


if __name__ == "__main__":
    main()
