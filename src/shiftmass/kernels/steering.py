"""Torque-optimal steering of shifting masses (paper Eqs. 45–46 generalised) and the hand-over of the rest
to a complementary actuator.

The masses' torque about the host CoM is ``τ_m(s) = F̂ × (S₀ + G s) / M_tot`` (Eq. 45): F̂ the estimated
aerodynamic force (body), S₀ a fixed first moment of mass (the masses at home, or zero when the request is
relative to home), ``G = [m_n u_n]`` (3 × N, kg) and s the travels (m) within ``[s_min, s_max]``. It is
always perpendicular to F̂. Eq. (46) is the unconstrained answer for three orthogonal masses; with fewer
masses, masses off the body axes or travel limits, the paper's pseudo-inverse of G minimises |ΔS − S*|
rather than the torque error and, with F̂ at β from the axis of a missing mass, loses torque (two masses
deliver cos²β of the achievable torque). Here the travels solve the bounded least-squares problem

    min_s |P⊥ (t − τ_m(s))|²   subject to   s_min ≤ s ≤ s_max,

P⊥ the projection perpendicular to F̂ and t the target torque. Since τ_m ⟂ F̂, the problem is two-
dimensional: with an orthonormal basis (e₁, e₂) of the plane ⟂ F̂ it reads min |b − B s|², B (2 × N).
``bounded_least_squares`` solves it exactly: the minimum-norm unconstrained solution when it is within
the limits (the usual case on station: the smallest travels that deliver the torque), else the best of
the minimum-norm solutions on every face of the box of limits (3^N faces; N ≤ 6). This is exact: a vertex
of the (polytope) set of optima lies in the relative interior of a face on which it is the unique
restricted minimiser, so the face enumeration finds it; no iteration tolerance is involved.

Complement. The masses cannot produce torque along F̂. A complementary actuator that can produce torques
in a subspace C (the ideal roll actuator: the roll axis; magnetorquers: the plane ⟂ B) takes

* first, a share ``c* ∈ C`` of the request along F̂ (which the masses cannot produce):
  ``c* = (F̂ · τ_req) g / max(|g|², φ |F̂|²)`` with g = P_C F̂ (for the roll actuator g = F̂_x i) and the
  floor φ = ``share_floor`` in (0, 1]. With |g|² ≥ φ |F̂|² this is the smallest c* ∈ C that makes the rest
  achievable by the masses, F̂ · (τ_req − c*) = 0, and the request is delivered exactly; its size is
  |F̂ · τ_req|/|g|, up to 1/√φ times the request along F̂, and the masses must then cancel its part ⟂ F̂.
  φ = 1 gives ``c* = P_C (τ_req)_∥F̂``, never larger than the request along F̂, exact when F̂ lies in C
  (F̂ along roll; F̂ ⟂ B). The controllers use φ = 1: with φ = 1/4 or 1/2 the Shift-Mass Sat's LQR holds
  the orbit frame only to ~5° (the masses, whose torque scales with the uncertain density, then cancel
  magnetorquer torque near F̂ ∥ B), with φ = 1 to < 1°;
* the masses then steer to the target ``t = τ_req − c*`` (bounded least squares above);
* the complement is asked for everything the masses do not deliver, ``τ_c = τ_req − τ_m(s)``, which
  includes the roll torque the masses themselves create, (F̂ × S)_x / M_tot = (F̂_y S_z − F̂_z S_y) / M_tot.

When nothing saturates and |g|² ≥ φ |F̂|², τ_c = c* ∈ C, so the complement can deliver it and
``τ_m + τ_c = τ_req``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

COMPLEMENT_NONE = 0
"""No complementary actuator (the torque along F̂ is lost)."""
COMPLEMENT_AXIS = 1
"""A torquer about one body axis (the ideal roll actuator: C = span{axis})."""
COMPLEMENT_PLANE = 2
"""Magnetorquers: torques perpendicular to a direction (the magnetic field, C = plane ⟂ axis)."""

from shiftmass.kernels.limits import MAX_MASSES  # noqa: E402  (the size the scenario checks read without numba)

SHARE_FLOOR = 1.0
"""φ of the controllers: the complement's share is P_C of the request along F̂ (see the module docstring)."""


EIGEN_COLUMNS = 6
"""Columns of one row of :func:`_gram_eigen`: v0, v1 (unit eigenvector of λ1), λ1, λ2 and the use flags."""


def workspace(n_masses: int) -> np.ndarray:
    """Scratch of :func:`steer` for ``n_masses`` masses (rows 0–1: B; rows 2…: the work of
    :func:`bounded_least_squares`, one row per free set and one for the trial travels). The controllers hold
    one in their parameters, so the steering (and with it the whole closed loop) never allocates: the loop
    is compiled without numba's reference counting (``kernels/closed_loop.py``)."""
    return np.zeros((2 + (1 << n_masses) + 1, max(EIGEN_COLUMNS, n_masses)))


@njit(cache=True, error_model="numpy", inline="always")
def _gram_eigen(b, mask, work):
    """Closed-form eigen-decomposition of the 2×2 Gram matrix M = B_f B_fᵀ of the columns in the bit ``mask``
    (B_f: the free columns) into ``row`` (EIGEN_COLUMNS,): the unit eigenvector (v0, v1) of the larger
    eigenvalue λ1 (the other is (−v1, v0)), λ1, λ2, and whether each eigenvalue is kept (above 1e-13 λ1 and
    positive; the pseudo-inverse drops the others). It depends on the free set only, so the face enumeration
    of :func:`bounded_least_squares` computes it once per set. Written to ``work[mask]``."""
    n = b.shape[1]
    m00 = m01 = m11 = 0.0
    for k in range(n):
        if (mask >> k) & 1:
            m00 += b[0, k] * b[0, k]
            m01 += b[0, k] * b[1, k]
            m11 += b[1, k] * b[1, k]
    half_trace = 0.5 * (m00 + m11)
    gap = math.sqrt(0.25 * (m00 - m11) ** 2 + m01 * m01)
    lam1, lam2 = half_trace + gap, half_trace - gap
    # eigenvector of lam1: the longer of the two equivalent forms (a multiple of 1₂ has any)
    a0, a1 = lam1 - m11, m01
    c0, c1 = m01, lam1 - m00
    norm_a, norm_c = math.sqrt(a0 * a0 + a1 * a1), math.sqrt(c0 * c0 + c1 * c1)
    if norm_a >= norm_c and norm_a > 0.0:
        v0, v1 = a0 / norm_a, a1 / norm_a
    elif norm_c > 0.0:
        v0, v1 = c0 / norm_c, c1 / norm_c
    else:
        v0, v1 = 1.0, 0.0
    cut = 1e-13 * lam1
    work[mask, 0], work[mask, 1], work[mask, 2], work[mask, 3] = v0, v1, lam1, lam2
    work[mask, 4] = 1.0 if lam1 > cut and lam1 > 0.0 else 0.0
    work[mask, 5] = 1.0 if lam2 > cut and lam2 > 0.0 else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _pinv_apply(b, mask, work, r0, r1, out):
    """out[free] = B_f⁺ r (minimum-norm least squares) for the free columns in the bit ``mask``, through the
    Gram matrix M = B_f B_fᵀ: B_f⁺ = B_fᵀ M⁺, M⁺ from its eigen-decomposition ``work[mask]`` (:func:`_gram_eigen`)."""
    n = b.shape[1]
    v0, v1, lam1, lam2 = work[mask, 0], work[mask, 1], work[mask, 2], work[mask, 3]
    w0, w1 = -v1, v0
    y0 = y1 = 0.0
    if work[mask, 4] != 0.0:
        c = (v0 * r0 + v1 * r1) / lam1
        y0 += c * v0
        y1 += c * v1
    if work[mask, 5] != 0.0:
        c = (w0 * r0 + w1 * r1) / lam2
        y0 += c * w0
        y1 += c * w1
    for k in range(n):
        if (mask >> k) & 1:
            out[k] = b[0, k] * y0 + b[1, k] * y1


@njit(cache=True, error_model="numpy")
def bounded_least_squares(b, rhs0, rhs1, s_min, s_max, travel, work):
    """Exact solution of min |rhs − B s|² subject to s_min ≤ s ≤ s_max for B (2 × N), written to
    ``travel`` (N); returns the minimum residual norm. Among equal minima the smallest |s| is taken.
    ``work`` (≥ 2^N + 1 rows, ≥ max(EIGEN_COLUMNS, N) columns) is scratch: row 2^N the trial travels, rows
    0…2^N − 1 the Gram eigen-decomposition of every free set, computed on first use (a face with no free mass
    needs none)."""
    n = b.shape[1]
    locked = True
    for k in range(n):
        if s_max[k] > s_min[k]:
            locked = False
    if locked:  # every mass held (s_min = s_max, e.g. locked at home): the one feasible point, the same
        e0, e1 = rhs0, rhs1  # bits as the enumeration below, which would find it first (face 0) and keep it
        for k in range(n):
            travel[k] = s_min[k]
            e0 -= b[0, k] * travel[k]
            e1 -= b[1, k] * travel[k]
        return math.sqrt(e0 * e0 + e1 * e1)
    full = (1 << n) - 1
    trial = work[full + 1]
    for k in range(n):
        trial[k] = 0.0
    _gram_eigen(b, full, work)
    _pinv_apply(b, full, work, rhs0, rhs1, trial)
    inside = True
    for k in range(n):
        span = s_max[k] - s_min[k]
        if trial[k] < s_min[k] - 1e-12 * span or trial[k] > s_max[k] + 1e-12 * span:
            inside = False
    scale = math.sqrt(rhs0 * rhs0 + rhs1 * rhs1)
    if inside:
        e0, e1 = rhs0, rhs1
        for k in range(n):
            travel[k] = min(max(trial[k], s_min[k]), s_max[k])
            e0 -= b[0, k] * travel[k]
            e1 -= b[1, k] * travel[k]
        return math.sqrt(e0 * e0 + e1 * e1)
    for mask in range(full):
        work[mask, 4] = -1.0  # not decomposed yet
    best = math.inf
    best_norm = math.inf
    faces = 3**n
    for face in range(faces - 1):  # the last code (all digits 2) is the all-free problem done above
        code = face
        r0, r1 = rhs0, rhs1
        mask = 0
        for k in range(n):
            digit = code % 3
            code //= 3
            if digit == 0:
                trial[k] = s_min[k]
            elif digit == 1:
                trial[k] = s_max[k]
            if digit != 2:
                r0 -= b[0, k] * trial[k]
                r1 -= b[1, k] * trial[k]
            else:
                mask |= 1 << k
        feasible = True
        if mask != 0:  # (a vertex has no free mass: nothing to solve)
            if work[mask, 4] < 0.0:
                _gram_eigen(b, mask, work)
            _pinv_apply(b, mask, work, r0, r1, trial)
            for k in range(n):
                if (mask >> k) & 1:
                    span = s_max[k] - s_min[k]
                    if trial[k] < s_min[k] - 1e-12 * span or trial[k] > s_max[k] + 1e-12 * span:
                        feasible = False
                        break
        if not feasible:
            continue
        e0, e1 = rhs0, rhs1
        norm = 0.0
        for k in range(n):
            value = min(max(trial[k], s_min[k]), s_max[k])
            trial[k] = value
            e0 -= b[0, k] * value
            e1 -= b[1, k] * value
            norm += value * value
        error = math.sqrt(e0 * e0 + e1 * e1)
        tie = 1e-13 * scale
        if error < best - tie or (error <= best + tie and norm < best_norm):
            best = error if error < best - tie else min(error, best)
            best_norm = norm
            for k in range(n):
                travel[k] = trial[k]
    return best


@njit(cache=True, error_model="numpy")
def steer(tau, force, total_mass, influence, base_moment, s_min, s_max, complement, axis, share_floor, travel,
          rest, work):
    """Travels ``travel`` (N, m) and the complement's torque request ``rest`` (3, N·m) for the requested
    torque ``tau`` (3, N·m, body) and the estimated aerodynamic force ``force`` (3, N, body).

    ``influence`` G = [m_n u_n] (3 × N, kg); ``base_moment`` S₀ (3, kg·m) the first moment at s = 0 that
    the request includes (zeros when ``tau`` is relative to home); ``complement`` one of COMPLEMENT_NONE,
    COMPLEMENT_AXIS (roll actuator about ``axis``) or COMPLEMENT_PLANE (magnetorquers ⟂ ``axis`` = B);
    ``share_floor`` φ of the complement's share along F̂; ``work`` the scratch of :func:`workspace`.
    ``rest`` = τ_req − τ_m(s): everything the masses do not deliver (see the module docstring). Returns
    the residual of the masses' bounded least-squares problem (N·m).
    """
    n = influence.shape[1]
    fx, fy, fz = force[0], force[1], force[2]
    f2 = fx * fx + fy * fy + fz * fz
    inv_mass = 1.0 / total_mass
    tx, ty, tz = tau[0], tau[1], tau[2]
    # the complement's share c* of the request along F̂
    if complement != COMPLEMENT_NONE and f2 > 0.0:
        ax, ay, az = axis[0], axis[1], axis[2]
        a2 = ax * ax + ay * ay + az * az
        if a2 > 0.0:
            fa = (fx * ax + fy * ay + fz * az) / a2
            if complement == COMPLEMENT_AXIS:
                gx, gy, gz = fa * ax, fa * ay, fa * az
            else:
                gx, gy, gz = fx - fa * ax, fy - fa * ay, fz - fa * az
            g2 = gx * gx + gy * gy + gz * gz
            share = (fx * tx + fy * ty + fz * tz) / max(g2, share_floor * f2)
            tx -= share * gx
            ty -= share * gy
            tz -= share * gz
    if f2 == 0.0:
        for k in range(n):
            travel[k] = min(max(0.0, s_min[k]), s_max[k])
        residual = math.sqrt(tx * tx + ty * ty + tz * tz)
    else:
        # orthonormal basis (e1, e2) of the plane ⟂ F̂
        fn = math.sqrt(f2)
        ux, uy, uz = fx / fn, fy / fn, fz / fn
        if abs(ux) <= abs(uy) and abs(ux) <= abs(uz):
            px, py, pz = 0.0, -uz, uy
        elif abs(uy) <= abs(uz):
            px, py, pz = uz, 0.0, -ux
        else:
            px, py, pz = -uy, ux, 0.0
        pn = math.sqrt(px * px + py * py + pz * pz)
        e1x, e1y, e1z = px / pn, py / pn, pz / pn
        e2x, e2y, e2z = uy * e1z - uz * e1y, uz * e1x - ux * e1z, ux * e1y - uy * e1x
        # B = [e_k · (F̂ × G_n) / M]; the target minus the torque of S₀
        b = work[0:2, 0:n]
        for k in range(n):
            gx, gy, gz = influence[0, k], influence[1, k], influence[2, k]
            cx = inv_mass * (fy * gz - fz * gy)
            cy = inv_mass * (fz * gx - fx * gz)
            cz = inv_mass * (fx * gy - fy * gx)
            b[0, k] = e1x * cx + e1y * cy + e1z * cz
            b[1, k] = e2x * cx + e2y * cy + e2z * cz
        sx, sy, sz = base_moment[0], base_moment[1], base_moment[2]
        hx = tx - inv_mass * (fy * sz - fz * sy)
        hy = ty - inv_mass * (fz * sx - fx * sz)
        hz = tz - inv_mass * (fx * sy - fy * sx)
        residual = bounded_least_squares(b, e1x * hx + e1y * hy + e1z * hz, e2x * hx + e2y * hy + e2z * hz,
                                         s_min, s_max, travel, work[2:])
    # what the masses do not deliver: τ_req − F̂ × (S₀ + G s) / M
    sx, sy, sz = base_moment[0], base_moment[1], base_moment[2]
    for k in range(n):
        sx += influence[0, k] * travel[k]
        sy += influence[1, k] * travel[k]
        sz += influence[2, k] * travel[k]
    rest[0] = tau[0] - inv_mass * (fy * sz - fz * sy)
    rest[1] = tau[1] - inv_mass * (fz * sx - fx * sz)
    rest[2] = tau[2] - inv_mass * (fx * sy - fy * sx)
    return residual


@njit(cache=True, error_model="numpy", inline="always")
def magnetorquer_dipole(rx, ry, rz, bx, by, bz, max_dipole):
    """Dipole (A·m², body) of magnetorquers asked for the torque ``(rx, ry, rz)`` in the field B (T, body):
    m = B × τ / |B|² (⟂ B, the smallest that delivers the part of τ ⟂ B), scaled as a whole into the per-rod
    limit ``max_dipole`` (A·m²)."""
    b2 = bx * bx + by * by + bz * bz
    mx, my, mz = (by * rz - bz * ry) / b2, (bz * rx - bx * rz) / b2, (bx * ry - by * rx) / b2
    largest = max(abs(mx), abs(my), abs(mz))
    shrink = max_dipole / largest if largest > max_dipole else 1.0
    return shrink * mx, shrink * my, shrink * mz


@njit(cache=True, error_model="numpy", inline="always")
def magnetorquer_torque(rx, ry, rz, bx, by, bz, max_dipole):
    """Torque m × B (N·m, body) of the dipole :func:`magnetorquer_dipole` for the torque ``(rx, ry, rz)``."""
    mx, my, mz = magnetorquer_dipole(rx, ry, rz, bx, by, bz, max_dipole)
    return my * bz - mz * by, mz * bx - mx * bz, mx * by - my * bx


@njit(cache=True, error_model="numpy")
def steer_with_roll_torquer(tau, force, total_mass, influence, base_moment, s_min, s_max, share_floor, roll_limit,
                            axis, travel, rest, work):
    """:func:`steer` with the ideal roll torquer about body x as complement (none when ``roll_limit`` is 0);
    returns the roll torque command (N·m), ``rest`` clipped to ±``roll_limit``. ``axis`` and ``work``
    (:func:`workspace`) are scratch."""
    axis[0], axis[1], axis[2] = 1.0, 0.0, 0.0
    complement = COMPLEMENT_AXIS if roll_limit > 0.0 else COMPLEMENT_NONE
    steer(tau, force, total_mass, influence, base_moment, s_min, s_max, complement, axis, share_floor, travel, rest,
          work)
    return min(max(rest[0], -roll_limit), roll_limit)


@njit(cache=True, error_model="numpy", inline="always")
def steer_with_complement(tau, force, total_mass, influence, base_moment, s_min, s_max, share_floor, roll_limit,
                          max_dipole, bx, by, bz, take_dipole, axis, travel, rest, command, first, work):
    """:func:`steer` with the complementary actuator of quaternion feedback and the adaptive law, its command
    written to ``command[first:first + 3]``: magnetorquers when ``max_dipole`` > 0 (the torque ⟂ the body field
    (``bx``, ``by``, ``bz``), T; their dipole when ``take_dipole`` — a plant whose magnetorquers take it — else
    their torque m × B), otherwise the ideal roll torquer (:func:`steer_with_roll_torquer`; the field is then
    not read). ``axis`` and ``work`` (:func:`workspace`) are scratch."""
    if max_dipole > 0.0:
        axis[0], axis[1], axis[2] = bx, by, bz
        steer(tau, force, total_mass, influence, base_moment, s_min, s_max, COMPLEMENT_PLANE, axis, share_floor,
              travel, rest, work)
        if take_dipole:
            command[first], command[first + 1], command[first + 2] = magnetorquer_dipole(
                rest[0], rest[1], rest[2], bx, by, bz, max_dipole)
        else:
            command[first], command[first + 1], command[first + 2] = magnetorquer_torque(
                rest[0], rest[1], rest[2], bx, by, bz, max_dipole)
    else:
        command[first] = steer_with_roll_torquer(tau, force, total_mass, influence, base_moment, s_min, s_max,
                                                 share_floor, roll_limit, axis, travel, rest, work)
        command[first + 1] = 0.0
        command[first + 2] = 0.0
