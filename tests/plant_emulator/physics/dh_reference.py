"""Independent reference for the closed-form rigid body: generic DH chain with numpy Jacobians.

Written straight from docs/rcm_model.md (A_i = Rz(θ)·Tz(d)·Tx(a)·Rx(α), H = Σ m Jvᵀ Jv + Jωᵀ R I Rᵀ
Jω, U = −Σ m g₀·p_c), sharing no code with plant_emulator.physics.rigid_body.
"""

import math

import numpy as np


def _dh(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def frames(q, d5):
    """Homogeneous transforms of frames 0 … 3 in the base frame."""
    a1 = _dh(q[0], d5, 0.0, -math.pi / 2)
    a2 = _dh(q[1], 0.0, 0.0, math.pi / 2)
    a3 = _dh(0.0, q[2], 0.0, 0.0)
    t1 = a1
    t2 = t1 @ a2
    t3 = t2 @ a3
    return [np.eye(4), t1, t2, t3]


def com_positions(q, p):
    ts = frames(q, p.d5)
    return [ts[i + 1][:3, :3] @ np.array(p.links[i].com) + ts[i + 1][:3, 3] for i in range(3)]


def inertia_matrix(q, p):
    ts = frames(q, p.d5)
    revolute = (True, True, False)
    h = np.zeros((3, 3))
    for i in range(3):
        link = p.links[i]
        rot = ts[i + 1][:3, :3]
        pc = rot @ np.array(link.com) + ts[i + 1][:3, 3]
        jv = np.zeros((3, 3))
        jw = np.zeros((3, 3))
        for j in range(i + 1):
            z = ts[j][:3, 2]
            o = ts[j][:3, 3]
            if revolute[j]:
                jv[:, j] = np.cross(z, pc - o)
                jw[:, j] = z
            else:
                jv[:, j] = z
        inertia = rot @ np.diag(link.inertia) @ rot.T
        h += link.mass * jv.T @ jv + jw.T @ inertia @ jw
    return h


def potential_energy(q, p):
    g = np.array(p.gravity)
    return -sum(link.mass * g @ pc for link, pc in zip(p.links, com_positions(q, p), strict=True))
