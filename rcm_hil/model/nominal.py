"""The controller's nominal dynamics M̂(q), Ĉ(q, q̇), Ĝ(q) of the RCM (docs/rcm_model.md).

M q̈ + C q̇ + G + F_dist = τ with M = H(q) + diag(N²J_m). H comes from the link Jacobians,
C from the Christoffel symbols of H (so Ṁ − 2C is skew-symmetric, which the sliding-mode
Lyapunov arguments use), G = ∂U/∂q. Units: q (rad, rad, m), q̇ (rad/s, rad/s, m/s), torques
N·m, N·m, N.
"""

from __future__ import annotations

from dataclasses import dataclass

from rcm_hil.model.kinematics import (
    REVOLUTE,
    Frames,
    direction_derivative,
    frames,
    point_derivative,
)
from rcm_hil.model.linalg import ZERO3, Mat3, Vec3, add, cross, dot, matvec, sub, transpose
from rcm_hil.model.params import ModelParams


@dataclass(frozen=True, slots=True)
class _LinkTerms:
    """Link i's Jacobian columns j ≤ i and their derivatives ∂/∂q_n for n ≤ i.

    Columns j > i and derivatives n > i vanish (joints after a link do not move it), so they
    are left out: the hot path then does a quarter of the dense work.
    """

    mass: float
    inertia: Vec3
    jv: tuple[Vec3, ...]  # translational Jacobian of the centre of mass, base frame
    wb: tuple[Vec3, ...]  # angular Jacobian in the link frame (diagonal inertia there)
    djv: tuple[tuple[Vec3, ...], ...]  # djv[n][j] = ∂jv[j]/∂q_n
    dwb: tuple[tuple[Vec3, ...], ...]


def _link_terms(
    f: Frames, i: int, mass: float, com: Vec3, inertia: Vec3, derivatives: bool = True
) -> _LinkTerms:
    """Jacobians of link i (attached to frame i+1) and, if asked, their derivatives."""
    rot = f.rotation[i + 1]
    rot_t = transpose(rot)
    p = add(f.origin[i + 1], matvec(rot, com))
    jv: list[Vec3] = []
    wb: list[Vec3] = []
    for j in range(i + 1):
        if REVOLUTE[j]:
            jv.append(cross(f.axis(j), sub(p, f.origin[j])))
            wb.append(matvec(rot_t, f.axis(j)))
        else:
            jv.append(f.axis(j))
            wb.append(ZERO3)
    djv: list[tuple[Vec3, ...]] = []
    dwb: list[tuple[Vec3, ...]] = []
    for n in range(i + 1 if derivatives else 0):
        # joint n moves frame m iff n < m: the link (frame i+1) always here, axis j iff n < j
        dp = point_derivative(f, n, p)
        djv_n: list[Vec3] = []
        dwb_n: list[Vec3] = []
        for j in range(i + 1):
            z = f.axis(j)
            dz = direction_derivative(f, n, z) if n < j else ZERO3
            if REVOLUTE[j]:
                do = point_derivative(f, n, f.origin[j]) if n < j else ZERO3
                djv_n.append(add(cross(dz, sub(p, f.origin[j])), cross(z, sub(dp, do))))
                # z_j seen from the link frame changes only when a joint between them turns:
                # ∂(Rᵀz_j)/∂q_n = −Rᵀ(z_n × z_j) for j ≤ n ≤ i
                if REVOLUTE[n] and j <= n:
                    w = matvec(rot_t, cross(f.axis(n), z))
                    dwb_n.append((-w[0], -w[1], -w[2]))
                else:
                    dwb_n.append(ZERO3)
            else:
                djv_n.append(dz)
                dwb_n.append(ZERO3)
        djv.append(tuple(djv_n))
        dwb.append(tuple(dwb_n))
    return _LinkTerms(mass, inertia, tuple(jv), tuple(wb), tuple(djv), tuple(dwb))


def _weighted(inertia: Vec3, a: Vec3, b: Vec3) -> float:
    """aᵀ diag(inertia) b."""
    return inertia[0] * a[0] * b[0] + inertia[1] * a[1] * b[1] + inertia[2] * a[2] * b[2]


class NominalModel:
    """The controller's estimate of the RCM dynamics; immutable, built from `ModelParams`."""

    __slots__ = ("_links", "_params")

    def __init__(self, params: ModelParams) -> None:
        self._params = params
        self._links = tuple(
            (link.mass, tuple(link.com), tuple(link.inertia)) for link in params.links
        )

    @property
    def params(self) -> ModelParams:
        """The parameters this model was built from."""
        return self._params

    def _terms(self, q: Vec3, derivatives: bool = True) -> tuple[_LinkTerms, ...]:
        f = frames(q, self._params.d5)
        return tuple(
            _link_terms(f, i, m, com, inertia, derivatives)  # type: ignore[arg-type]
            for i, (m, com, inertia) in enumerate(self._links)
        )

    def M(self, q: Vec3) -> Mat3:
        """Inertia matrix M̂(q) = H(q) + diag(N²J_m): kg·m², kg·m, kg entries."""
        return _inertia(self._terms(q), self._params.reflected_inertia)

    def C(self, q: Vec3, dq: Vec3) -> Mat3:
        """Coriolis/centrifugal matrix Ĉ(q, q̇) from the Christoffel symbols of H."""
        return _coriolis(self._terms(q), dq)

    def G(self, q: Vec3) -> Vec3:
        """Gravity vector Ĝ(q) = ∂U/∂q: N·m, N·m, N."""
        return _gravity(self._terms(q, derivatives=False), self._params.gravity)

    def viscous(self) -> Vec3:
        """Viscous friction coefficients the model knows: N·m·s/rad, N·m·s/rad, N·s/m."""
        v = self._params.viscous
        return (v[0], v[1], v[2])

    def dynamics(self, q: Vec3, dq: Vec3, q_gravity: Vec3 | None = None) -> tuple[Mat3, Mat3, Vec3]:
        """(M̂(q), Ĉ(q, q̇), Ĝ(q_gravity or q)) sharing one kinematics pass (hot path)."""
        terms = self._terms(q)
        gravity_terms = terms if q_gravity is None else self._terms(q_gravity, False)
        return (
            _inertia(terms, self._params.reflected_inertia),
            _coriolis(terms, dq),
            _gravity(gravity_terms, self._params.gravity),
        )


def _inertia(terms: tuple[_LinkTerms, ...], reflected: tuple[float, ...]) -> Mat3:
    h = [[0.0, 0.0, 0.0] for _ in range(3)]
    for t in terms:
        for k in range(len(t.jv)):
            for col in range(k, len(t.jv)):
                h[k][col] += t.mass * dot(t.jv[k], t.jv[col]) + _weighted(
                    t.inertia, t.wb[k], t.wb[col]
                )
    for k in range(3):
        h[k][k] += reflected[k]
        for col in range(k):
            h[k][col] = h[col][k]
    return tuple(tuple(row) for row in h)  # type: ignore[return-value]


def _inertia_derivative(terms: tuple[_LinkTerms, ...]) -> list[list[list[float]]]:
    """dh[n][k][l] = ∂H_kl/∂q_n (the drive inertia is constant)."""
    dh = [[[0.0] * 3 for _ in range(3)] for _ in range(3)]
    for t in terms:
        for n in range(len(t.djv)):
            djv, dwb = t.djv[n], t.dwb[n]
            for k in range(len(t.jv)):
                for col in range(k, len(t.jv)):
                    dh[n][k][col] += t.mass * (
                        dot(djv[k], t.jv[col]) + dot(t.jv[k], djv[col])
                    ) + _weighted(t.inertia, dwb[k], t.wb[col]) + _weighted(
                        t.inertia, t.wb[k], dwb[col]
                    )
    for n in range(3):
        for k in range(3):
            for col in range(k):
                dh[n][k][col] = dh[n][col][k]
    return dh


def _coriolis(terms: tuple[_LinkTerms, ...], dq: Vec3) -> Mat3:
    dh = _inertia_derivative(terms)
    # C_kj = Σ_n ½ (∂H_kj/∂q_n + ∂H_kn/∂q_j − ∂H_jn/∂q_k) q̇_n
    return tuple(  # type: ignore[return-value]
        tuple(
            0.5 * sum((dh[n][k][j] + dh[j][k][n] - dh[k][j][n]) * dq[n] for n in range(3))
            for j in range(3)
        )
        for k in range(3)
    )


def _gravity(terms: tuple[_LinkTerms, ...], g0: tuple[float, ...]) -> Vec3:
    # U = −Σ m_i g0·p_ci  ⇒  G_k = ∂U/∂q_k = −Σ m_i g0·J_v,i[:, k]
    g = (g0[0], g0[1], g0[2])
    return tuple(  # type: ignore[return-value]
        -sum(t.mass * dot(g, t.jv[k]) for t in terms if k < len(t.jv)) for k in range(3)
    )
