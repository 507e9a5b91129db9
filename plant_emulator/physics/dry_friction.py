"""Exact time-stepping of dry friction: the velocity update as a box-constrained problem.

One implicit sub-step of M·q̈ = … − f_dry reads A·v⁺ = b − h·f with f_i ∈ [−F_i, F_i] and
f_i = F_i·sgn(v⁺_i) whenever v⁺_i ≠ 0 (A symmetric positive definite, b the momentum without dry
friction, F_i the dry level, h the step). A joint whose free motion the available friction can
stop within the step ends it exactly at rest, holding with |f_i| ≤ F_i: stiction without
chatter and without a regularising velocity band. Solved by projected Gauss–Seidel, which
converges for symmetric positive definite A; the RCM's A is strongly diagonal (the reflected
rotor inertia dominates), so a few sweeps reach round-off.

The solver takes and returns scalars, unrolled for three joints: it runs every sub-step, where
building matrices and looping over indices cost several times the arithmetic.
"""

_MAX_SWEEPS = 60
_TOLERANCE = 1e-14


def solve_velocity(
    a00: float,
    a01: float,
    a02: float,
    a11: float,
    a12: float,
    a22: float,
    b0: float,
    b1: float,
    b2: float,
    dry0: float,
    dry1: float,
    dry2: float,
    h: float,
    v0: float,
    v1: float,
    v2: float,
) -> tuple[float, ...]:
    """Velocity after the step and the dry friction force that acted, (v⁺0, v⁺1, v⁺2, f0, f1, f2).

    a..: the upper triangle of the symmetric A; b.: the momentum; dry.: the dry levels F_i;
    h: the step; v.: the starting guess (the velocity before the step). Units follow the
    caller: A in kg·m² (kg), b in momentum units, F and f in N·m (N), h in s.
    """
    bound0, bound1, bound2 = h * dry0, h * dry1, h * dry2
    f0 = f1 = f2 = 0.0
    for _ in range(_MAX_SWEEPS):
        # Row i: the momentum left for joint i once the others move at their current iterate;
        # if friction can absorb it within the step the joint sticks, else it slides.
        rest = b0 - (a01 * v1 + a02 * v2)
        if abs(rest) <= bound0:
            new, f0 = 0.0, rest / h
        elif rest > 0.0:
            new, f0 = (rest - bound0) / a00, dry0
        else:
            new, f0 = (rest + bound0) / a00, -dry0
        change = 0.0
        if abs(new - v0) > change:
            change = abs(new - v0)
        v0 = new

        rest = b1 - (a01 * v0 + a12 * v2)
        if abs(rest) <= bound1:
            new, f1 = 0.0, rest / h
        elif rest > 0.0:
            new, f1 = (rest - bound1) / a11, dry1
        else:
            new, f1 = (rest + bound1) / a11, -dry1
        if abs(new - v1) > change:
            change = abs(new - v1)
        v1 = new

        rest = b2 - (a02 * v0 + a12 * v1)
        if abs(rest) <= bound2:
            new, f2 = 0.0, rest / h
        elif rest > 0.0:
            new, f2 = (rest - bound2) / a22, dry2
        else:
            new, f2 = (rest + bound2) / a22, -dry2
        if abs(new - v2) > change:
            change = abs(new - v2)
        v2 = new

        if change <= _TOLERANCE * (1.0 + max(abs(v0), abs(v1), abs(v2))):
            break
    return v0, v1, v2, f0, f1, f2
