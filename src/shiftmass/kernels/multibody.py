"""Rotational dynamics of a host spacecraft carrying N internal moving masses (paper Eqs. 2–20).

Reference point: the host CoM, origin of the body frame B0 (paper, "Dynamic model"). All vectors are in
B0 components, SI units. Symbols follow the paper:

* host mass ``M0`` (the paper's M) and inertia ``I0`` about its CoM;
* mass n: ``m[n]``, inertia ``In[n]`` about its own CoM (zeros for a point mass), position ``r[n]``,
  velocity and acceleration relative to B0 ``v[n] = ṙ'_n``, ``a[n] = r̈'_n``, angular velocity relative
  to B0 ``wrel[n] = ω_n^{B_n}`` and its B0-frame time derivative ``wdrel[n]``;
* body rate ``omega = ω_0`` (relative to inertial), external torque ``tau`` about B0's origin and
  external force ``force`` (both in B0 components).

Eq. (2) ``τ = Ḣ + S × a`` with Eqs. (4)–(16) is linear in the unknown ω̇_0 (it enters r̈_n through
Eq. (12) and ω̇_n through Eq. (11)); collecting it gives ``A ω̇_0 = b`` where A is the inertia of the
whole system about the system CoM. The 3×3 system is solved in closed form.

Two deliberate departures from the printed equations, both following the physics (and checked by the
momentum-conservation and second-formulation tests in tests/test_dynamics.py):

1. Eqs. (10)/(17) print ``ω_n × (I_n ω_n + m_n r_n × ṙ_n)``. The inertial derivative of the orbital part
   ``m_n r_n × ṙ_n`` is exactly ``m_n r_n × r̈_n`` (``ṙ_n × ṙ_n = 0``), so only ``ω_n × I_n ω_n`` belongs
   there. Eq. (18), the point-mass form, already drops the extra term.
2. Eq. (11) ``ω̇_n = ω̇_0 + ω̇_n^{B_n}`` holds for inertial derivatives; with ``wdrel`` the derivative seen
   in B0 it reads ``ω̇_n = ω̇_0 + wdrel + ω_0 × wrel``.
"""

from __future__ import annotations

import math

from numba import njit

from shiftmass.kernels.rotations import quat_kinematics, quat_rotate_xyz


@njit(cache=True)
def angular_acceleration(I0, M0, m, In, r, v, a, wrel, wdrel, omega, tau, force, out):
    """ω̇_0 (rad/s², B0) from Eq. (17) for N masses with inertia; Eq. (18) when ``In`` is zero.

    ``m`` (N,), ``In`` (N, 3, 3), ``r``/``v``/``a``/``wrel``/``wdrel`` (N, 3), ``omega``/``tau``/``force``
    (3,), ``out`` (3,). Allocation-free.
    """
    w0, w1, w2 = omega[0], omega[1], omega[2]
    total_mass = M0
    s0 = s1 = s2 = 0.0  # first moment of mass S, Eq. (13)
    p0 = p1 = p2 = 0.0  # Σ m_n b_n, b_n = r̈_n without the ω̇_0 × r_n part
    # A: system inertia about the system CoM (symmetric; upper triangle kept)
    a00, a01, a02 = I0[0, 0], I0[0, 1], I0[0, 2]
    a11, a12, a22 = I0[1, 1], I0[1, 2], I0[2, 2]
    # right-hand side: τ − ω_0 × I_0 ω_0, Eq. (9)
    h0 = I0[0, 0] * w0 + I0[0, 1] * w1 + I0[0, 2] * w2
    h1 = I0[1, 0] * w0 + I0[1, 1] * w1 + I0[1, 2] * w2
    h2 = I0[2, 0] * w0 + I0[2, 1] * w1 + I0[2, 2] * w2
    c0 = tau[0] - (w1 * h2 - w2 * h1)
    c1 = tau[1] - (w2 * h0 - w0 * h2)
    c2 = tau[2] - (w0 * h1 - w1 * h0)
    for n in range(m.shape[0]):
        mn = m[n]
        x, y, z = r[n, 0], r[n, 1], r[n, 2]
        vx, vy, vz = v[n, 0], v[n, 1], v[n, 2]
        total_mass += mn
        s0 += mn * x
        s1 += mn * y
        s2 += mn * z
        # Eq. (12): r̈_n = ω̇_0 × r_n + [ω_0 × (ω_0 × r_n) + 2 ω_0 × ṙ'_n + r̈'_n]
        cx = w1 * z - w2 * y
        cy = w2 * x - w0 * z
        cz = w0 * y - w1 * x
        bx = (w1 * cz - w2 * cy) + 2.0 * (w1 * vz - w2 * vy) + a[n, 0]
        by = (w2 * cx - w0 * cz) + 2.0 * (w2 * vx - w0 * vz) + a[n, 1]
        bz = (w0 * cy - w1 * cx) + 2.0 * (w0 * vy - w1 * vx) + a[n, 2]
        p0 += mn * bx
        p1 += mn * by
        p2 += mn * bz
        # Σ m_n r_n × r̈_n, Eq. (10): ω̇_0 part into A, the rest into the right-hand side
        rr = x * x + y * y + z * z
        a00 += mn * (rr - x * x)
        a01 -= mn * x * y
        a02 -= mn * x * z
        a11 += mn * (rr - y * y)
        a12 -= mn * y * z
        a22 += mn * (rr - z * z)
        c0 -= mn * (y * bz - z * by)
        c1 -= mn * (z * bx - x * bz)
        c2 -= mn * (x * by - y * bx)
        # own inertia of mass n, Eqs. (10)-(11): I_n ω̇_n + ω_n × I_n ω_n
        J = In[n]
        if J[0, 0] != 0.0 or J[1, 1] != 0.0 or J[2, 2] != 0.0:
            a00 += J[0, 0]
            a01 += J[0, 1]
            a02 += J[0, 2]
            a11 += J[1, 1]
            a12 += J[1, 2]
            a22 += J[2, 2]
            u0, u1, u2 = wrel[n, 0], wrel[n, 1], wrel[n, 2]
            e0 = wdrel[n, 0] + (w1 * u2 - w2 * u1)
            e1 = wdrel[n, 1] + (w2 * u0 - w0 * u2)
            e2 = wdrel[n, 2] + (w0 * u1 - w1 * u0)
            o0, o1, o2 = w0 + u0, w1 + u1, w2 + u2
            g0 = J[0, 0] * o0 + J[0, 1] * o1 + J[0, 2] * o2
            g1 = J[1, 0] * o0 + J[1, 1] * o1 + J[1, 2] * o2
            g2 = J[2, 0] * o0 + J[2, 1] * o1 + J[2, 2] * o2
            c0 -= J[0, 0] * e0 + J[0, 1] * e1 + J[0, 2] * e2 + (o1 * g2 - o2 * g1)
            c1 -= J[1, 0] * e0 + J[1, 1] * e1 + J[1, 2] * e2 + (o2 * g0 - o0 * g2)
            c2 -= J[2, 0] * e0 + J[2, 1] * e1 + J[2, 2] * e2 + (o0 * g1 - o1 * g0)
    inv_mass = 1.0 / total_mass
    # Eqs. (14)-(16): S × a with a = F/M_tot − Σ m_n r̈_n / M_tot; the ω̇_0 part gives −[S×]ᵀ[S×]/M_tot in A
    ss = s0 * s0 + s1 * s1 + s2 * s2
    a00 -= inv_mass * (ss - s0 * s0)
    a01 += inv_mass * s0 * s1
    a02 += inv_mass * s0 * s2
    a11 -= inv_mass * (ss - s1 * s1)
    a12 += inv_mass * s1 * s2
    a22 -= inv_mass * (ss - s2 * s2)
    q0 = inv_mass * (p0 - force[0])
    q1 = inv_mass * (p1 - force[1])
    q2 = inv_mass * (p2 - force[2])
    c0 += s1 * q2 - s2 * q1
    c1 += s2 * q0 - s0 * q2
    c2 += s0 * q1 - s1 * q0
    # solve the symmetric 3×3 system A ω̇_0 = c by its adjugate
    m00 = a11 * a22 - a12 * a12
    m01 = a02 * a12 - a01 * a22
    m02 = a01 * a12 - a02 * a11
    m11 = a00 * a22 - a02 * a02
    m12 = a01 * a02 - a00 * a12
    m22 = a00 * a11 - a01 * a01
    inv_det = 1.0 / (a00 * m00 + a01 * m01 + a02 * m02)
    out[0] = inv_det * (m00 * c0 + m01 * c1 + m02 * c2)
    out[1] = inv_det * (m01 * c0 + m11 * c1 + m12 * c2)
    out[2] = inv_det * (m02 * c0 + m12 * c1 + m22 * c2)


# --- host with N masses sliding along fixed axes -------------------------------------------------------
# State y = [q_IB (4), ω_0 (3), s (N), ṡ (N)]; input s̈ (N). Mass n sits at r_n = home_n + s_n axis_n and
# does not rotate relative to B0 (wrel = wdrel = 0).

def state_size(n_masses: int) -> int:
    """Length of the slider-plant state vector for ``n_masses`` masses."""
    return 7 + 2 * n_masses


@njit(cache=True)
def slider_kinematics(y, acc, axis, home, rva):
    """Fill ``rva[0] = r``, ``rva[1] = ṙ'``, ``rva[2] = r̈'`` (N, 3) of the sliding masses from the state."""
    n_masses = axis.shape[0]
    for n in range(n_masses):
        s = y[7 + n]
        sd = y[7 + n_masses + n]
        for k in range(3):
            rva[0, n, k] = home[n, k] + s * axis[n, k]
            rva[1, n, k] = sd * axis[n, k]
            rva[2, n, k] = acc[n] * axis[n, k]


@njit(cache=True)
def slider_derivative(y, acc, tau, force, I0, M0, m, axis, home, In, rva, zeros, dy):
    """ẏ of the slider plant: quaternion kinematics, Eq. (17) for ω̇_0, and ṡ, s̈ = ``acc``.

    ``tau``/``force`` (B0, about/at the host CoM) are held over the call; ``rva`` (3, N, 3) is scratch;
    ``zeros`` (N, 3) is a zero array standing for the masses' relative angular velocity. Allocation-free.
    """
    n_masses = m.shape[0]
    slider_kinematics(y, acc, axis, home, rva)
    quat_kinematics(y[0:4], y[4:7], dy[0:4])
    angular_acceleration(I0, M0, m, In, rva[0], rva[1], rva[2], zeros, zeros, y[4:7], tau, force, dy[4:7])
    for n in range(n_masses):
        dy[7 + n] = y[7 + n_masses + n]
        dy[7 + n_masses + n] = acc[n]


@njit(cache=True)
def normalize_quaternion(y):
    """Renormalise the attitude quaternion ``y[0:4]`` in place."""
    norm = math.sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + y[3] * y[3])
    for k in range(4):
        y[k] /= norm


@njit(cache=True)
def slider_rk4_step(h, y, acc0, acc_mid, acc1, tau, force, I0, M0, m, axis, home, In, work, rva, zeros, out):
    """One classical RK4 step of the slider plant; the quaternion is renormalised afterwards.

    ``acc0``, ``acc_mid``, ``acc1`` are the masses' s̈ at t, t + h/2 and t + h (equal for a zero-order-hold
    driver); ``tau``/``force`` are held over the step. ``work`` (5, len(y)) and ``rva`` (3, N, 3) are
    scratch, ``out`` receives y(t + h) and may alias ``y``. Allocation-free.
    """
    k1, k2, k3, k4, tmp = work[0], work[1], work[2], work[3], work[4]
    size = y.shape[0]
    slider_derivative(y, acc0, tau, force, I0, M0, m, axis, home, In, rva, zeros, k1)
    for i in range(size):
        tmp[i] = y[i] + 0.5 * h * k1[i]
    slider_derivative(tmp, acc_mid, tau, force, I0, M0, m, axis, home, In, rva, zeros, k2)
    for i in range(size):
        tmp[i] = y[i] + 0.5 * h * k2[i]
    slider_derivative(tmp, acc_mid, tau, force, I0, M0, m, axis, home, In, rva, zeros, k3)
    for i in range(size):
        tmp[i] = y[i] + h * k3[i]
    slider_derivative(tmp, acc1, tau, force, I0, M0, m, axis, home, In, rva, zeros, k4)
    for i in range(size):
        out[i] = y[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    normalize_quaternion(out)


@njit(cache=True)
def slider_angular_momentum(y, I0, M0, m, axis, home, In, rva, out):
    """Total angular momentum about the system CoM, in inertial components (kg·m²/s).

    ``H_O = I0 ω + Σ (I_n ω + m_n r_n × ṙ_n)`` about the host CoM (Eqs. 4–7), transferred to the system
    CoM with ``H_cm = H_O − M_tot r_c × ṙ_c`` and rotated to inertial axes by q_IB.
    """
    n_masses = m.shape[0]
    w0, w1, w2 = y[4], y[5], y[6]
    for n in range(n_masses):
        s = y[7 + n]
        sd = y[7 + n_masses + n]
        for k in range(3):
            rva[0, n, k] = home[n, k] + s * axis[n, k]
            rva[1, n, k] = sd * axis[n, k]
    h0 = I0[0, 0] * w0 + I0[0, 1] * w1 + I0[0, 2] * w2
    h1 = I0[1, 0] * w0 + I0[1, 1] * w1 + I0[1, 2] * w2
    h2 = I0[2, 0] * w0 + I0[2, 1] * w1 + I0[2, 2] * w2
    total_mass = M0
    s0 = s1 = s2 = 0.0
    l0 = l1 = l2 = 0.0
    for n in range(n_masses):
        mn = m[n]
        x, yy, z = rva[0, n, 0], rva[0, n, 1], rva[0, n, 2]
        # Eq. (7): inertial velocity relative to the host CoM
        ux = rva[1, n, 0] + (w1 * z - w2 * yy)
        uy = rva[1, n, 1] + (w2 * x - w0 * z)
        uz = rva[1, n, 2] + (w0 * yy - w1 * x)
        J = In[n]
        h0 += J[0, 0] * w0 + J[0, 1] * w1 + J[0, 2] * w2 + mn * (yy * uz - z * uy)
        h1 += J[1, 0] * w0 + J[1, 1] * w1 + J[1, 2] * w2 + mn * (z * ux - x * uz)
        h2 += J[2, 0] * w0 + J[2, 1] * w1 + J[2, 2] * w2 + mn * (x * uy - yy * ux)
        total_mass += mn
        s0 += mn * x
        s1 += mn * yy
        s2 += mn * z
        l0 += mn * ux
        l1 += mn * uy
        l2 += mn * uz
    # M_tot r_c × ṙ_c = (S × L) / M_tot with L = Σ m_n ṙ_n
    inv_mass = 1.0 / total_mass
    out[0], out[1], out[2] = quat_rotate_xyz(
        y[0:4],
        h0 - inv_mass * (s1 * l2 - s2 * l1),
        h1 - inv_mass * (s2 * l0 - s0 * l2),
        h2 - inv_mass * (s0 * l1 - s1 * l0),
    )
