"""The controller's nominal RCM dynamics M̂(q), Ĉ(q, q̇), Ĝ(q) in closed form (docs/rcm_model.md).

M q̈ + C q̇ + G + F_dist = τ with M = H(q) + diag(N²J_m). Units: q (rad, rad, m),
q̇ (rad/s, rad/s, m/s), torques N·m, N·m, N.

Derived by hand, no computer algebra; tests/rcm_hil/model checks it against a generic DH chain
(the first implementation, kept there as the oracle) and against the plant's truth. With
Table I's DH parameters frames 1 and 2 share the origin o₁ = (0, 0, d5), the remote centre, and
frame 3 slides from it by q₇ along z₂: every link turns about the fixed point o₁. Frame 1 is
R₁ = Rz(q₅)Rx(−π/2); links 6 and 7 share R₂ = R₁Rz(q₆)Rx(π/2). In its own frame
    link 5 turns at ω = (0, −q̇₅, 0),
    links 6, 7 turn at ω = (−sin q₆ q̇₅, q̇₆, cos q₆ q̇₅),
and a body of mass m, inertia I about its centre of mass c (in its frame) turning about o₁ has
T = ½ ωᵀ J ω with J = I + m(|c|²𝟙 − c cᵀ) (parallel axes). Link 7's centre is
c₇ + (0, 0, q₇) and it adds m₇ q̇₇ (ω × c)·e_z + ½ m₇ q̇₇². Collecting the terms, with s, c the
sine and cosine of q₆, z = c₇,z + q₇, J₅ link 5's J and J the sum of links 6 and 7's:
    H₀₀ = J₅,yy + J_xx s² + J_zz c² − 2 J_xz s c     H₀₁ = J_yz c − J_xy s
    H₀₂ = −m₇ c₇,y s     H₁₁ = J_yy     H₁₂ = −m₇ c₇,x     H₂₂ = m₇
where J_xx, J_yy grow with m₇z², J_xz, J_yz with −m₇c₇,x z, −m₇c₇,y z. H depends on q₆ and
q₇ only, and ∂H₀₁/∂q₇ = ∂H₀₂/∂q₆, which leaves nine Christoffel coefficients, five distinct
(see `_coriolis_coefficients`); C built from them keeps Ṁ − 2C skew-symmetric, as the
sliding-mode Lyapunov arguments need. G = ∂U/∂q with U = −g₀·(m₅R₁c₅ + R₂(m₆c₆ + m₇c₇(q₇))).
"""

from __future__ import annotations

import math

from rcm_hil.joint_values import Vec3
from rcm_hil.model.linalg import Mat3
from rcm_hil.model.params import ModelParams


class NominalModel:
    """The controller's estimate of the RCM dynamics; immutable, built from `ModelParams`.

    Every product of masses, centres of mass and inertias is folded into a constant here, once,
    so an evaluation is a few dozen float operations (benchmarks/control.py times it).
    """

    __slots__ = (  # noqa: RUF023 (grouped as they appear in the equations)
        "_params",
        "_g",
        "_viscous",
        "_m00_0",
        "_m11_0",
        "_m22",
        "_a_xx",
        "_j_zz",
        "_j_xy",
        "_b_xz",
        "_b_yz",
        "_m7",
        "_m7cx",
        "_m7cy",
        "_c7z",
        "_m5c5x",
        "_m5c5z",
        "_mc67",
    )

    def __init__(self, params: ModelParams) -> None:
        self._params = params
        l5, l6, l7 = params.links  # mass_scale already applied
        m5, (c5x, _, c5z), (_, i5yy, _) = l5.mass, l5.com, l5.inertia
        m6, (c6x, c6y, c6z), (i6xx, i6yy, i6zz) = l6.mass, l6.com, l6.inertia
        m7, (c7x, c7y, c7z), (i7xx, i7yy, i7zz) = l7.mass, l7.com, l7.inertia
        r = params.reflected_inertia
        self._m7, self._m7cx, self._m7cy, self._c7z = m7, m7 * c7x, m7 * c7y, c7z
        # J of links 6 + 7 about o₁ without link 7's z parts, which q₇ changes (added per call)
        self._a_xx = i6xx + i7xx + m6 * (c6y * c6y + c6z * c6z) + m7 * c7y * c7y
        a_yy = i6yy + i7yy + m6 * (c6x * c6x + c6z * c6z) + m7 * c7x * c7x
        self._j_zz = i6zz + i7zz + m6 * (c6x * c6x + c6y * c6y) + m7 * (c7x * c7x + c7y * c7y)
        self._j_xy = -m6 * c6x * c6y - m7 * c7x * c7y
        self._b_xz = -m6 * c6x * c6z
        self._b_yz = -m6 * c6y * c6z
        # link 5 turns about its y axis only; the drive inertia sits on the diagonal
        self._m00_0 = r[0] + i5yy + m5 * (c5x * c5x + c5z * c5z)
        self._m11_0 = r[1] + a_yy
        self._m22 = r[2] + m7
        # link 5's centre of mass moves in the plane of R₁'s x and y only: c5y drops out of Ĝ
        self._m5c5x, self._m5c5z = m5 * c5x, m5 * c5z
        self._mc67 = (m6 * c6x + m7 * c7x, m6 * c6y + m7 * c7y, m6 * c6z + m7 * c7z)
        self._g = (params.gravity[0], params.gravity[1], params.gravity[2])
        self._viscous = (params.viscous[0], params.viscous[1], params.viscous[2])

    @property
    def params(self) -> ModelParams:
        """The parameters this model was built from."""
        return self._params

    def _inertia(self, s: float, c: float, q7: float) -> tuple[float, ...]:
        """Upper triangle (M₀₀, M₀₁, M₀₂, M₁₁, M₁₂, M₂₂) of M̂ at sin q₆ = s, cos q₆ = c, q₇."""
        z = self._c7z + q7
        m7z = self._m7 * z
        j_xx = self._a_xx + m7z * z
        j_xz = self._b_xz - self._m7cx * z
        j_yz = self._b_yz - self._m7cy * z
        return (
            self._m00_0 + j_xx * s * s + self._j_zz * c * c - 2.0 * j_xz * s * c,
            j_yz * c - self._j_xy * s,
            -self._m7cy * s,
            self._m11_0 + m7z * z,
            -self._m7cx,
            self._m22,
        )

    def _coriolis_coefficients(self, s: float, c: float, q7: float) -> tuple[float, ...]:
        """(k₁, k₂, k₃, k₄, k₅) = (½∂₆H₀₀, ½∂₇H₀₀, ∂₆H₀₁, ∂₆H₀₂ = ∂₇H₀₁, ½∂₇H₁₁).

        The Christoffel symbols of H reduce to C = [[k₁q̇₆ + k₂q̇₇, k₁q̇₅ + k₃q̇₆ + k₄q̇₇,
        k₂q̇₅ + k₄q̇₆], [−k₁q̇₅, k₅q̇₇, k₅q̇₆], [−k₂q̇₅, −k₅q̇₆, 0]].
        """
        z = self._c7z + q7
        m7z = self._m7 * z
        j_xz = self._b_xz - self._m7cx * z
        j_yz = self._b_yz - self._m7cy * z
        return (
            (self._a_xx + m7z * z - self._j_zz) * s * c - j_xz * (c * c - s * s),
            m7z * s * s + self._m7cx * s * c,
            -self._j_xy * c - j_yz * s,
            -self._m7cy * c,
            m7z,
        )

    def _gravity(self, s5: float, c5: float, s: float, c: float, q7: float) -> Vec3:
        """Ĝ at sin/cos of q₅ (s5, c5), of q₆ (s, c) and q₇ (m): N·m, N·m, N."""
        gx, gy, gz = self._g
        ax, az = self._m5c5x, self._m5c5z
        ux, uy, uz = self._mc67
        wz = uz + self._m7 * q7
        # (p, −r, u_y) is m₆c₆ + m₇c₇(q₇) in frame 1; ∂p/∂q₆ = r and ∂r/∂q₆ = −p
        p = c * ux + s * wz
        r = c * wz - s * ux
        alpha, beta = ax + p, az + uy
        g_horizontal = gx * c5 + gy * s5
        return (
            gx * (s5 * alpha + c5 * beta) + gy * (s5 * beta - c5 * alpha),
            gz * p - g_horizontal * r,
            -self._m7 * (s * g_horizontal + c * gz),
        )

    def M(self, q: Vec3) -> Mat3:
        """Inertia matrix M̂(q) = H(q) + diag(N²J_m): kg·m², kg·m, kg entries."""
        m00, m01, m02, m11, m12, m22 = self._inertia(math.sin(q[1]), math.cos(q[1]), q[2])
        return ((m00, m01, m02), (m01, m11, m12), (m02, m12, m22))

    def C(self, q: Vec3, dq: Vec3) -> Mat3:
        """Coriolis/centrifugal matrix Ĉ(q, q̇) from the Christoffel symbols of H."""
        k1, k2, k3, k4, k5 = self._coriolis_coefficients(math.sin(q[1]), math.cos(q[1]), q[2])
        d5, d6, d7 = dq
        return (
            (k1 * d6 + k2 * d7, k1 * d5 + k3 * d6 + k4 * d7, k2 * d5 + k4 * d6),
            (-k1 * d5, k5 * d7, k5 * d6),
            (-k2 * d5, -k5 * d6, 0.0),
        )

    def G(self, q: Vec3) -> Vec3:
        """Gravity vector Ĝ(q) = ∂U/∂q: N·m, N·m, N."""
        return self._gravity(math.sin(q[0]), math.cos(q[0]), math.sin(q[1]), math.cos(q[1]), q[2])

    def viscous(self) -> Vec3:
        """Viscous friction coefficients the model knows: N·m·s/rad, N·m·s/rad, N·s/m."""
        return self._viscous

    def dynamics(self, q: Vec3, dq: Vec3, q_gravity: Vec3 | None = None) -> tuple[Mat3, Mat3, Vec3]:
        """(M̂(q), Ĉ(q, q̇), Ĝ(q_gravity or q))."""
        return self.M(q), self.C(q, dq), self.G(q if q_gravity is None else q_gravity)

    def reference_torque(
        self, q: Vec3, dq: Vec3, dq_r: Vec3, ddq_r: Vec3, q_gravity: Vec3 | None = None
    ) -> Vec3:
        """M̂(q) q̈_r + (Ĉ(q, q̇) + B̂) q̇_r + Ĝ(q_gravity or q) without forming the matrices.

        The model part of the sliding-mode laws (eqs. 6, 12); B̂ = `viscous()`. q̇_r in
        rad/s, rad/s, m/s, q̈_r in rad/s², rad/s², m/s²; result N·m, N·m, N.
        """
        s, c, q7 = math.sin(q[1]), math.cos(q[1]), q[2]
        m00, m01, m02, m11, m12, m22 = self._inertia(s, c, q7)
        k1, k2, k3, k4, k5 = self._coriolis_coefficients(s, c, q7)
        if q_gravity is None:
            g = self._gravity(math.sin(q[0]), math.cos(q[0]), s, c, q7)
        else:
            g = self.G(q_gravity)
        d5, d6, d7 = dq
        v5, v6, v7 = dq_r
        a5, a6, a7 = ddq_r
        b5, b6, b7 = self._viscous
        return (
            m00 * a5
            + m01 * a6
            + m02 * a7
            + (k1 * d6 + k2 * d7 + b5) * v5
            + (k1 * d5 + k3 * d6 + k4 * d7) * v6
            + (k2 * d5 + k4 * d6) * v7
            + g[0],
            m01 * a5
            + m11 * a6
            + m12 * a7
            - k1 * d5 * v5
            + (k5 * d7 + b6) * v6
            + k5 * d6 * v7
            + g[1],
            m02 * a5 + m12 * a6 + m22 * a7 - k2 * d5 * v5 - k5 * d6 * v6 + b7 * v7 + g[2],
        )
