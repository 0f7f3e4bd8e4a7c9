"""Rotational dynamics of a host spacecraft carrying N internal moving masses (paper Eqs. 2–20).

Reference point: the host CoM, origin of the body frame B0 (paper, "Dynamic model"). All vectors are in
B0 components, SI units. Symbols follow the paper:

* host mass ``M0`` (the paper's M) and inertia ``I0`` about its CoM;
* mass n: ``m[n]``, inertia ``In[n]`` about its own CoM (zeros for a point mass), position
  ``r_n = rva[0, n]``, velocity and acceleration relative to B0 ``ṙ'_n = rva[1, n]``, ``r̈'_n = rva[2, n]``,
  angular velocity relative to B0 ``ω_n^{B_n} = spin[0, n]`` and its B0-frame time derivative
  ``spin[1, n]``;
* body rate ω_0 (relative to inertial), external torque ``tau`` about B0's origin and
  external force ``force`` (both in B0 components).

Eq. (2) ``τ = Ḣ + S × a`` with Eqs. (4)–(16) is linear in the unknown ω̇_0 (it enters r̈_n through
Eq. (12) and ω̇_n through Eq. (11)); collecting it gives ``A ω̇_0 = b`` where A is the inertia of the
whole system about the system CoM. The 3×3 system is solved in closed form (adjugate).

Two deliberate departures from the printed equations, both following the physics (and checked by the
momentum-conservation and second-formulation tests in tests/test_dynamics.py):

1. Eqs. (10)/(17) print ``ω_n × (I_n ω_n + m_n r_n × ṙ_n)``. The inertial derivative of the orbital part
   ``m_n r_n × ṙ_n`` is exactly ``m_n r_n × r̈_n`` (``ṙ_n × ṙ_n = 0``), so only ``ω_n × I_n ω_n`` belongs
   there. Eq. (18), the point-mass form, already drops the extra term.
2. Eq. (11) ``ω̇_n = ω̇_0 + ω̇_n^{B_n}`` holds for inertial derivatives; with ``spin[1]`` the derivative
   seen in B0 it reads ``ω̇_n = ω̇_0 + spin[1] + ω_0 × spin[0]``.

Performance notes (measured, benchmarks/bench_dynamics.py): the per-derivative kernels are inlined at
numba-IR level (``inline="always"``) and take no array slices (each view costs a reference count);
the RK4 step itself is *not* IR-inlined (nested IR inlining made the step 1.4× slower) and uses separate
1-D scratch arrays.
"""

from __future__ import annotations

import math

from numba import njit

from shiftmass.kernels.rotations import quat_rates, quat_rotate_xyz


@njit(cache=True, error_model="numpy", inline="always")
def angular_acceleration(I0, M0, m, In, rva, spin, w0, w1, w2, tau, force):
    """ω̇_0 (rad/s², B0) from Eq. (17) for N masses with inertia; Eq. (18) when ``In`` is zero.

    ``m`` (N,), ``In`` (N, 3, 3); ``rva`` (3, N, 3) packs r, ṙ', r̈'; ``spin`` (2, N, 3) packs wrel, wdrel;
    (w0, w1, w2) = ω_0; ``tau``/``force`` (3,). Returns the 3 components as a tuple. Allocation-free and
    view-free (no array slices are made, so nothing is reference-counted in the hot loop).
    """
    total_mass = M0
    s0 = s1 = s2 = 0.0  # first moment of mass S = Σ m_n r_n, Eq. (13)
    sv0 = sv1 = sv2 = 0.0  # Σ m_n ṙ'_n
    sa0 = sa1 = sa2 = 0.0  # Σ m_n r̈'_n
    ra0 = ra1 = ra2 = 0.0  # Σ m_n r_n × r̈'_n
    rv = 0.0  # Σ m_n (r_n · ṙ'_n)
    q0 = q1 = q2 = 0.0  # Σ m_n ṙ'_n (r_n · ω_0)
    # A: inertia of the whole system about the system CoM (symmetric; upper triangle kept);
    # it starts as I0 and collects J = Σ m_n [r_n×]ᵀ[r_n×] and the masses' own inertia
    a00, a01, a02 = I0[0, 0], I0[0, 1], I0[0, 2]
    a11, a12, a22 = I0[1, 1], I0[1, 2], I0[2, 2]
    # right-hand side c, starting with τ − ω_0 × I_0 ω_0 (Eq. 9)
    h0 = I0[0, 0] * w0 + I0[0, 1] * w1 + I0[0, 2] * w2
    h1 = I0[1, 0] * w0 + I0[1, 1] * w1 + I0[1, 2] * w2
    h2 = I0[2, 0] * w0 + I0[2, 1] * w1 + I0[2, 2] * w2
    c0 = tau[0] - (w1 * h2 - w2 * h1)
    c1 = tau[1] - (w2 * h0 - w0 * h2)
    c2 = tau[2] - (w0 * h1 - w1 * h0)
    j00 = j01 = j02 = j11 = j12 = j22 = 0.0
    for n in range(m.shape[0]):
        mn = m[n]
        x, y, z = rva[0, n, 0], rva[0, n, 1], rva[0, n, 2]
        vx, vy, vz = mn * rva[1, n, 0], mn * rva[1, n, 1], mn * rva[1, n, 2]
        ax, ay, az = mn * rva[2, n, 0], mn * rva[2, n, 1], mn * rva[2, n, 2]
        total_mass += mn
        s0 += mn * x
        s1 += mn * y
        s2 += mn * z
        sv0 += vx
        sv1 += vy
        sv2 += vz
        sa0 += ax
        sa1 += ay
        sa2 += az
        ra0 += y * az - z * ay
        ra1 += z * ax - x * az
        ra2 += x * ay - y * ax
        rv += x * vx + y * vy + z * vz
        rw = x * w0 + y * w1 + z * w2
        q0 += vx * rw
        q1 += vy * rw
        q2 += vz * rw
        mx, my, mz = mn * x, mn * y, mn * z
        j00 += my * y + mz * z
        j11 += mx * x + mz * z
        j22 += mx * x + my * y
        j01 -= mx * y
        j02 -= mx * z
        j12 -= my * z
        # own inertia of mass n, Eqs. (10)-(11): I_n ω̇_n + ω_n × I_n ω_n
        if In[n, 0, 0] != 0.0 or In[n, 1, 1] != 0.0 or In[n, 2, 2] != 0.0:
            i00, i01, i02 = In[n, 0, 0], In[n, 0, 1], In[n, 0, 2]
            i11, i12, i22 = In[n, 1, 1], In[n, 1, 2], In[n, 2, 2]
            a00 += i00
            a01 += i01
            a02 += i02
            a11 += i11
            a12 += i12
            a22 += i22
            u0, u1, u2 = spin[0, n, 0], spin[0, n, 1], spin[0, n, 2]
            e0 = spin[1, n, 0] + (w1 * u2 - w2 * u1)
            e1 = spin[1, n, 1] + (w2 * u0 - w0 * u2)
            e2 = spin[1, n, 2] + (w0 * u1 - w1 * u0)
            o0, o1, o2 = w0 + u0, w1 + u1, w2 + u2
            g0 = i00 * o0 + i01 * o1 + i02 * o2
            g1 = i01 * o0 + i11 * o1 + i12 * o2
            g2 = i02 * o0 + i12 * o1 + i22 * o2
            c0 -= i00 * e0 + i01 * e1 + i02 * e2 + (o1 * g2 - o2 * g1)
            c1 -= i01 * e0 + i11 * e1 + i12 * e2 + (o2 * g0 - o0 * g2)
            c2 -= i02 * e0 + i12 * e1 + i22 * e2 + (o0 * g1 - o1 * g0)
    a00 += j00
    a01 += j01
    a02 += j02
    a11 += j11
    a12 += j12
    a22 += j22
    # Σ m_n r_n × r̈_n (Eqs. 10, 12) without the ω̇_0 part (that part is J ω̇_0, already in A):
    # Σ m r × [ω × (ω × r)] = ω × J ω ;  Σ m r × (2 ω × ṙ') = 2 (ω Σ m r·ṙ' − Σ m ṙ' (r·ω)) ; Σ m r × r̈'
    g0 = j00 * w0 + j01 * w1 + j02 * w2
    g1 = j01 * w0 + j11 * w1 + j12 * w2
    g2 = j02 * w0 + j12 * w1 + j22 * w2
    c0 -= (w1 * g2 - w2 * g1) + 2.0 * (w0 * rv - q0) + ra0
    c1 -= (w2 * g0 - w0 * g2) + 2.0 * (w1 * rv - q1) + ra1
    c2 -= (w0 * g1 - w1 * g0) + 2.0 * (w2 * rv - q2) + ra2
    # Eqs. (14)-(16): the S × a term, a = F/M_tot − Σ m_n r̈_n / M_tot, with
    # Σ m_n r̈_n = ω̇_0 × S + ω × (ω × S) + 2 ω × Σ m ṙ' + Σ m r̈'; its ω̇_0 part is −[S×]ᵀ[S×]/M_tot in A
    inv_mass = 1.0 / total_mass
    ss = s0 * s0 + s1 * s1 + s2 * s2
    a00 -= inv_mass * (ss - s0 * s0)
    a01 += inv_mass * s0 * s1
    a02 += inv_mass * s0 * s2
    a11 -= inv_mass * (ss - s1 * s1)
    a12 += inv_mass * s1 * s2
    a22 -= inv_mass * (ss - s2 * s2)
    x0 = w1 * s2 - w2 * s1  # ω × S
    x1 = w2 * s0 - w0 * s2
    x2 = w0 * s1 - w1 * s0
    p0 = (w1 * x2 - w2 * x1) + 2.0 * (w1 * sv2 - w2 * sv1) + sa0 - force[0]
    p1 = (w2 * x0 - w0 * x2) + 2.0 * (w2 * sv0 - w0 * sv2) + sa1 - force[1]
    p2 = (w0 * x1 - w1 * x0) + 2.0 * (w0 * sv1 - w1 * sv0) + sa2 - force[2]
    c0 += inv_mass * (s1 * p2 - s2 * p1)
    c1 += inv_mass * (s2 * p0 - s0 * p2)
    c2 += inv_mass * (s0 * p1 - s1 * p0)
    # solve the symmetric 3×3 system A ω̇_0 = c by its adjugate
    m00 = a11 * a22 - a12 * a12
    m01 = a02 * a12 - a01 * a22
    m02 = a01 * a12 - a02 * a11
    m11 = a00 * a22 - a02 * a02
    m12 = a01 * a02 - a00 * a12
    m22 = a00 * a11 - a01 * a01
    inv_det = 1.0 / (a00 * m00 + a01 * m01 + a02 * m02)
    return (
        inv_det * (m00 * c0 + m01 * c1 + m02 * c2),
        inv_det * (m01 * c0 + m11 * c1 + m12 * c2),
        inv_det * (m02 * c0 + m12 * c1 + m22 * c2),
    )


# --- host with N masses sliding along fixed axes -------------------------------------------------------
# State y = [q_IB (4), ω_0 (3), s (N), ṡ (N)]; input s̈ (N). Mass n sits at r_n = home_n + s_n axis_n and
# does not rotate relative to B0 (wrel = wdrel = 0).

def state_size(n_masses: int) -> int:
    """Length of the slider-plant state vector for ``n_masses`` masses."""
    return 7 + 2 * n_masses


@njit(cache=True, error_model="numpy", inline="always")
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


@njit(cache=True, error_model="numpy", inline="always")
def slider_derivative(y, acc, tau, force, I0, M0, m, axis, home, In, rva, spin, dy):
    """ẏ of the slider plant: quaternion kinematics, Eq. (17) for ω̇_0, and ṡ, s̈ = ``acc``.

    ``tau``/``force`` (B0, about/at the host CoM) are held over the call; ``rva`` (3, N, 3) is scratch;
    ``spin`` (2, N, 3) is a zero array (sliding masses do not rotate relative to B0). Allocation-free.
    """
    n_masses = m.shape[0]
    slider_kinematics(y, acc, axis, home, rva)
    w0, w1, w2 = y[4], y[5], y[6]
    dy[0], dy[1], dy[2], dy[3] = quat_rates(y[0], y[1], y[2], y[3], w0, w1, w2)
    dy[4], dy[5], dy[6] = angular_acceleration(I0, M0, m, In, rva, spin, w0, w1, w2, tau, force)
    for n in range(n_masses):
        dy[7 + n] = y[7 + n_masses + n]
        dy[7 + n_masses + n] = acc[n]


@njit(cache=True, error_model="numpy", inline="always")
def normalize_quaternion(y):
    """Renormalise the attitude quaternion ``y[0:4]`` in place."""
    norm = math.sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + y[3] * y[3])
    for k in range(4):
        y[k] /= norm


@njit(cache=True, error_model="numpy")
def slider_rk4_step(h, y, acc0, acc_mid, acc1, tau, force, I0, M0, m, axis, home, In, k, tmp, total, rva, spin):
    """One classical RK4 step of the slider plant, advancing ``y`` in place; the quaternion is renormalised.

    ``acc0``, ``acc_mid``, ``acc1`` are the masses' s̈ at t, t + h/2 and t + h (equal for a zero-order-hold
    driver); ``tau``/``force`` are held over the step. ``k``, ``tmp``, ``total`` (separate 1-D arrays of
    len(y)) and ``rva`` (3, N, 3) are scratch, ``spin`` (2, N, 3) zeros. Allocation-free. (Measured: rows of one
    2-D scratch array, or a separate output array, make the step ~1.6× slower.)
    """
    size = y.shape[0]
    slider_derivative(y, acc0, tau, force, I0, M0, m, axis, home, In, rva, spin, k)
    for i in range(size):
        total[i] = k[i]
        tmp[i] = y[i] + 0.5 * h * k[i]
    slider_derivative(tmp, acc_mid, tau, force, I0, M0, m, axis, home, In, rva, spin, k)
    for i in range(size):
        total[i] += 2.0 * k[i]
        tmp[i] = y[i] + 0.5 * h * k[i]
    slider_derivative(tmp, acc_mid, tau, force, I0, M0, m, axis, home, In, rva, spin, k)
    for i in range(size):
        total[i] += 2.0 * k[i]
        tmp[i] = y[i] + h * k[i]
    slider_derivative(tmp, acc1, tau, force, I0, M0, m, axis, home, In, rva, spin, k)
    for i in range(size):
        y[i] += (h / 6.0) * (total[i] + k[i])
    normalize_quaternion(y)


@njit(cache=True, error_model="numpy")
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
        h0 += In[n, 0, 0] * w0 + In[n, 0, 1] * w1 + In[n, 0, 2] * w2 + mn * (yy * uz - z * uy)
        h1 += In[n, 1, 0] * w0 + In[n, 1, 1] * w1 + In[n, 1, 2] * w2 + mn * (z * ux - x * uz)
        h2 += In[n, 2, 0] * w0 + In[n, 2, 1] * w1 + In[n, 2, 2] * w2 + mn * (x * uy - yy * ux)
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
        y,
        h0 - inv_mass * (s1 * l2 - s2 * l1),
        h1 - inv_mass * (s2 * l0 - s0 * l2),
        h2 - inv_mass * (s0 * l1 - s1 * l0),
    )
