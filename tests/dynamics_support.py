"""Shared test support for the dynamics tests: random valid systems and a second,
independent formulation of the rotational dynamics written here (not in the package).

Second formulation: Euler's equation about the *system* CoM in the rotating body frame,
``d/dt|_B0 H_cm + ω × H_cm = τ_cm`` with ``H_cm = A(t) ω + h_rel(t)``, where A is the composite inertia about
the system CoM and h_rel the angular momentum of the relative motion; its B0-frame derivative
``Ȧ ω + A ω̇ + ḣ_rel`` is formed analytically. The package instead uses the reference-point form
τ = Ḣ + S × a about the host CoM (paper Eq. 2), so agreement checks the physics, not the code.
"""

from __future__ import annotations

import numpy as np


def skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def skew_square(v):
    return float(v @ v) * np.eye(3) - np.outer(v, v)


def random_rotation(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    q0, q1, q2, q3 = q
    return np.array(
        [
            [q0**2 + q1**2 - q2**2 - q3**2, 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)],
            [2 * (q1 * q2 + q0 * q3), q0**2 - q1**2 + q2**2 - q3**2, 2 * (q2 * q3 - q0 * q1)],
            [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), q0**2 - q1**2 - q2**2 + q3**2],
        ]
    )


def random_inertia(rng, scale):
    """A valid (triangle-inequality) inertia tensor with random principal axes."""
    a, b = rng.uniform(0.3, 1.0, size=2)
    c = rng.uniform(abs(a - b), a + b)  # principal moments obey the triangle inequality
    rot = random_rotation(rng)
    return scale * rot @ np.diag([a, b, c]) @ rot.T


def second_formulation(I0, M0, m, In, r, v, a, wrel, wdrel, omega, tau, force):
    """ω̇_0 from Euler's equation about the system CoM (see module docstring)."""
    total = M0 + m.sum()
    S = (m[:, None] * r).sum(0)
    S_dot = (m[:, None] * v).sum(0)
    S_ddot = (m[:, None] * a).sum(0)
    A = I0 + In.sum(0) + sum((mn * skew_square(rn) for mn, rn in zip(m, r)), np.zeros((3, 3))) - skew_square(S) / total

    def d_skew_square(p, p_dot):
        return 2.0 * float(p @ p_dot) * np.eye(3) - np.outer(p_dot, p) - np.outer(p, p_dot)

    spin_rate = [skew(w) @ J - J @ skew(w) for J, w in zip(In, wrel)]  # d/dt|B0 of I_n for a spinning mass
    A_dot = (
        sum(spin_rate, np.zeros((3, 3)))
        + sum((mn * d_skew_square(rn, vn) for mn, rn, vn in zip(m, r, v)), np.zeros((3, 3)))
        - d_skew_square(S, S_dot) / total
    )
    h_rel = sum((mn * np.cross(rn, vn) for mn, rn, vn in zip(m, r, v)), np.zeros(3)) - np.cross(S, S_dot) / total
    h_rel = h_rel + sum((J @ w for J, w in zip(In, wrel)), np.zeros(3))
    h_rel_dot = sum((mn * np.cross(rn, an) for mn, rn, an in zip(m, r, a)), np.zeros(3)) - np.cross(S, S_ddot) / total
    h_rel_dot = h_rel_dot + sum((Jd @ w + J @ wd for Jd, J, w, wd in zip(spin_rate, In, wrel, wdrel)), np.zeros(3))
    H_cm = A @ omega + h_rel
    tau_cm = tau - np.cross(S / total, force)
    return np.linalg.solve(A, tau_cm - np.cross(omega, H_cm) - A_dot @ omega - h_rel_dot)
