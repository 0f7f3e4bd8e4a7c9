"""Sentman free-molecular gas-surface interaction (paper Eqs. 23-32, Sutton notation).

Pure numba kernels on floats and preallocated arrays; SI units; no validation (the typed wrappers in
``shiftmass.models.aero`` validate). Notation:

- ``gamma = cos(phi)``: cosine of the incidence angle phi between the *upstream* flow direction and the
  outward surface normal, ``gamma = i_F . n`` with ``i_F = v_rel/|v_rel|`` (conventions: the gas streams
  along ``-i_F``). ``gamma = 1``: element faces the flow; ``gamma < 0``: lee side (thermal molecules
  still hit it, so the coefficients are defined for all ``gamma`` in [-1, 1]).
- ``s = v_inf / v_th``: speed ratio, ``v_th = sqrt(2 k T / m)`` the most probable thermal speed.
- ``vr = v_r / v_inf``: most probable speed of the diffusely re-emitted molecules over the bulk speed.

Coefficients are per unit element area (``dA = A_ref``) and normalised by the dynamic pressure
``q = rho v_inf^2 / 2``.

Paper erratum: Eq. (26) prints ``G = 1/s^2``; the momentum balance (and Sutton 2009, Doornbos 2012) gives
``G = 1/(2 s^2)``, which is what makes ``Q = 1 + G`` and the sphere closed form consistent. We use
``G = 1/(2 s^2)``.
"""

from __future__ import annotations

import math

from numba import njit, vectorize

_UFUNCS: dict[str, object] = {}  # ufuncs built on first use (see __getattr__)

SQRT_PI = math.sqrt(math.pi)

KOPPENWALLNER = 0
"""Re-emission law code: Koppenwallner, Eq. (28), ``vr^2 = [1 + sigma (4 R_g T_w / v^2 - 1)] / 2``."""
REFLECTED_TEMPERATURE = 1
"""Re-emission law code: reflected kinetic temperature (Moe et al. 2004),
``T_r = T_k + sigma (T_w - T_k)`` with ``T_k = v^2 / (3 R_g)``, so ``vr^2 = 2 R_g T_r / v^2``."""


@njit(cache=True)
def drag_and_lift_per_sine(gamma, s, vr):
    """Local drag coefficient and lift coefficient divided by ``l = sin(phi)`` of a surface element.

    Returns ``(C_d, C_l / l)`` for ``gamma = cos(phi)`` in [-1, 1], speed ratio ``s > 0`` and
    ``vr = v_r/v_inf``. ``C_l / l`` stays finite at ``l = 0`` (normal incidence), which the panel force
    needs. Drag acts along ``-i_F``; lift along ``-(n - gamma i_F)/l``.
    """
    g = 0.5 / (s * s)  # Eq. (26), G = 1/(2 s^2) (see module docstring)
    p = math.exp(-gamma * gamma * s * s) / s  # Eq. (26)
    z = 1.0 + math.erf(gamma * s)  # Eq. (27)
    return _drag_and_lift_from(gamma, g, p, z, vr)


@njit(cache=True, inline="always")
def _drag_and_lift_from(gamma, g, p, z, vr):
    """``(C_d, C_l / l)`` of :func:`drag_and_lift_per_sine` from its G, P and Z (Eqs. 23-27)."""
    q = 1.0 + g  # Eq. (27)
    reemitted = 0.5 * vr * (gamma * SQRT_PI * z + p)
    c_d = p / SQRT_PI + gamma * q * z + gamma * reemitted  # Eq. (23)
    c_l_per_sine = g * z + reemitted  # Eq. (24) divided by l
    return c_d, c_l_per_sine


@njit(cache=True, inline="always")
def drag_and_lift_pair(gamma, s, vr):
    """:func:`drag_and_lift_per_sine` at ``gamma`` and at ``-gamma`` (an element and the opposite face of a
    box): ``(C_d, C_l / l)`` of both, from one exponential and one error function — P is even in gamma and
    erf odd, so Z(-gamma) = 1 - erf(gamma s); the same bits as two calls."""
    g = 0.5 / (s * s)  # Eq. (26)
    p = math.exp(-gamma * gamma * s * s) / s  # Eq. (26)
    e = math.erf(gamma * s)
    c_d, c_l_per_sine = _drag_and_lift_from(gamma, g, p, 1.0 + e, vr)
    c_d_back, c_l_per_sine_back = _drag_and_lift_from(-gamma, g, p, 1.0 - e, vr)
    return c_d, c_l_per_sine, c_d_back, c_l_per_sine_back


@njit(cache=True)
def local_drag_lift(phi, s, vr):
    """Local ``(C_d, C_l)`` (Eqs. 23-27) of an element at incidence ``phi`` (rad, 0 = facing the flow)."""
    c_d, c_l_per_sine = drag_and_lift_per_sine(math.cos(phi), s, vr)  # Eq. (25): gamma = cos(phi)
    return c_d, c_l_per_sine * math.sin(phi)  # Eq. (25): l = sin(phi)


@njit(cache=True)
def reemission_speed_ratio(speed, gas_constant, wall_temperature, accommodation, law):
    """``v_r / v_inf`` of diffusely re-emitted molecules.

    ``speed``: bulk relative speed v_inf (m/s); ``gas_constant``: specific gas constant R_g = k/m
    (J/(kg K)); ``wall_temperature``: T_w (K); ``accommodation``: energy accommodation sigma_a in
    [0, 1]; ``law``: ``KOPPENWALLNER`` (Eq. 28) or ``REFLECTED_TEMPERATURE``.

    Both laws neglect the thermal energy of the incident gas against its bulk kinetic energy
    ``E_i = m v^2 / 2`` and apply ``E_r = E_i + sigma (E_w - E_i)``. Koppenwallner takes the energy
    carried per diffusely re-emitted molecule, ``2 k T`` (flux weighted), giving Eq. (28); the reflected-
    temperature form takes ``3 k T / 2`` (Moe et al.), i.e. ``T_k = v^2/(3 R_g)``. At sigma = 1 both give
    ``v_r = sqrt(2 R_g T_w)``; at sigma = 0 they give ``sqrt(1/2)`` and ``sqrt(2/3)``.
    """
    wall_term = 2.0 * gas_constant * wall_temperature / (speed * speed)
    if law == KOPPENWALLNER:
        return math.sqrt(0.5 * (1.0 + accommodation * (2.0 * wall_term - 1.0)))  # Eq. (28)
    return math.sqrt((2.0 / 3.0) * (1.0 - accommodation) + accommodation * wall_term)


def _reemission_speed_ratio_scalar(speed, gas_constant, wall_temperature, accommodation, law):
    """NumPy ufunc (broadcasting) of :func:`reemission_speed_ratio` (``reemission_speed_ratio_ufunc``)."""
    return reemission_speed_ratio(speed, gas_constant, wall_temperature, accommodation, law)


@njit(cache=True)
def sphere_drag_coefficient(s, vr):
    """Closed-form Sentman sphere drag coefficient, ``A_ref = pi R^2``.

    ``C_D = e^{-s^2} (1 + 2 s^2) / (sqrt(pi) s^3) + (4 s^4 + 4 s^2 - 1) erf(s) / (2 s^4)
    + (2 sqrt(pi) / 3) v_r/v_inf``, the integral of Eq. (23) over the sphere
    (``C_D = 2 * int_{-1}^{1} C_d(gamma) dgamma``). The first two terms cancel to O(1/s) from O(1/s^3),
    so the relative round-off is about 1e-16 / s^2 (negligible for orbital s > 0.1).
    """
    s2 = s * s
    s4 = s2 * s2
    incident = (math.exp(-s2) * (1.0 + 2.0 * s2) / (SQRT_PI * s2 * s)
                + (4.0 * s4 + 4.0 * s2 - 1.0) * math.erf(s) / (2.0 * s4))
    return incident + (2.0 * SQRT_PI / 3.0) * vr


def _sphere_drag_coefficient_scalar(s, vr):
    """NumPy ufunc (broadcasting) of :func:`sphere_drag_coefficient` (``sphere_drag_coefficient_ufunc``)."""
    return sphere_drag_coefficient(s, vr)


_UFUNC_SOURCES = {
    "reemission_speed_ratio_ufunc": (_reemission_speed_ratio_scalar, "float64(float64, float64, float64, float64, int64)"),
    "sphere_drag_coefficient_ufunc": (_sphere_drag_coefficient_scalar, "float64(float64, float64)"),
}


def __getattr__(name):
    """The ufuncs are built (from numba's cache) on first access: an eager ``@vectorize`` with a signature
    loads its machine code when the module is imported, which every import of the engine would pay."""
    if name not in _UFUNC_SOURCES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    ufunc = _UFUNCS.get(name)
    if ufunc is None:
        function, signature = _UFUNC_SOURCES[name]
        ufunc = _UFUNCS[name] = vectorize([signature], cache=True)(function)
    return ufunc


@njit(cache=True, error_model="numpy", inline="always")
def panel_loads(ix, iy, iz, normals, areas, centroids, ax, ay, az, dynamic_pressure,
                speed_ratios, s_first, vr_ratios, vr_first, weights, w_first, n_terms):
    """Force and torque (fx, fy, fz, tx, ty, tz) on a convex flat-faced body, as a tuple (no allocation).

    ``(ix, iy, iz)``: unit ``i_F`` in body axes; ``normals`` (n, 3) unit outward normals, ``areas`` (n,) m^2,
    ``centroids`` (n, 3) m, body axes; ``(ax, ay, az)`` the point the torque is taken about (m);
    ``dynamic_pressure`` = rho v^2/2 (Pa) of the whole mixture. Term k of the mixture (k < ``n_terms``) has
    speed ratio ``speed_ratios[s_first + k]``, re-emission ratio ``vr_ratios[vr_first + k]`` and mass
    fraction ``weights[w_first + k]`` (the offsets let a caller read them from a packed channel array).
    Each face gets a uniform load (gamma is constant on a flat face) acting at its centroid:

        dF = q A [-C_d i_F - (C_l/l) (n - gamma i_F)]

    No shadowing: on a convex body no face hides another from the free stream.

    A face followed by its exact opposite (normal −n, as the faces of a box) takes the opposite face's
    coefficients from the same exponential and error function (:func:`drag_and_lift_pair`); the sums run in
    the same order, so the loads are the same bits either way.
    """
    fx = fy = fz = tx = ty = tz = 0.0
    n_faces = areas.shape[0]
    i = 0
    while i < n_faces:
        nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
        gamma = ix * nx + iy * ny + iz * nz  # Eq. (25): gamma = cos(phi)
        paired = (i + 1 < n_faces and normals[i + 1, 0] == -nx and normals[i + 1, 1] == -ny
                  and normals[i + 1, 2] == -nz)
        c_d = c_l_per_sine = c_d_back = c_l_per_sine_back = 0.0
        for k in range(n_terms):
            w = weights[w_first + k]
            if paired:
                d, l, d_back, l_back = drag_and_lift_pair(gamma, speed_ratios[s_first + k], vr_ratios[vr_first + k])
                c_d_back += w * d_back
                c_l_per_sine_back += w * l_back
            else:
                d, l = drag_and_lift_per_sine(gamma, speed_ratios[s_first + k], vr_ratios[vr_first + k])
            c_d += w * d
            c_l_per_sine += w * l
        for face in range(2 if paired else 1):
            j = i + face
            if face == 1:
                nx, ny, nz = normals[j, 0], normals[j, 1], normals[j, 2]
                gamma, c_d, c_l_per_sine = -gamma, c_d_back, c_l_per_sine_back
            qa = dynamic_pressure * areas[j]
            # along -i_F: drag (Eqs. 21, 23); along -(n - gamma i_F): lift (Eqs. 22, 24)
            along_flow = qa * (c_l_per_sine * gamma - c_d)
            along_normal = -qa * c_l_per_sine
            dfx = along_flow * ix + along_normal * nx
            dfy = along_flow * iy + along_normal * ny
            dfz = along_flow * iz + along_normal * nz
            rx, ry, rz = centroids[j, 0] - ax, centroids[j, 1] - ay, centroids[j, 2] - az
            fx += dfx
            fy += dfy
            fz += dfz
            tx += ry * dfz - rz * dfy
            ty += rz * dfx - rx * dfz
            tz += rx * dfy - ry * dfx
        i += 2 if paired else 1
    return fx, fy, fz, tx, ty, tz


@njit(cache=True)
def panel_force_torque(flow_dir, normals, areas, centroids, about, dynamic_pressure,
                       speed_ratios, vr_ratios, weights, force_out, torque_out):
    """:func:`panel_loads` with array arguments: ``flow_dir`` (3,) unit i_F, ``about`` (3,), per-species
    ``speed_ratios``, ``vr_ratios``, ``weights`` (mass fractions summing to 1); writes ``force_out`` (N)
    and ``torque_out`` (N m), body axes."""
    loads = panel_loads(flow_dir[0], flow_dir[1], flow_dir[2], normals, areas, centroids, about[0], about[1],
                        about[2], dynamic_pressure, speed_ratios, 0, vr_ratios, 0, weights, 0, weights.shape[0])
    force_out[0], force_out[1], force_out[2] = loads[0], loads[1], loads[2]
    torque_out[0], torque_out[1], torque_out[2] = loads[3], loads[4], loads[5]


@njit(cache=True)
def sphere_force_torque(flow_dir, drag, centre, force_out, torque_out):
    """Sphere force (Eq. 29) and torque about the body origin (Eqs. 31-32), into the outputs.

    ``flow_dir``: unit ``i_F`` in body axes; ``drag``: D = q pi R^2 C_D (N); ``centre``: sphere centre
    in body axes (m), ``[-d_c, 0, 0]`` for the paper's host. The resultant acts along the flow axis
    through the centre (axial symmetry), so ``tau = p_CoP x F = centre x F`` for any CoP on that axis.
    """
    fx = -drag * flow_dir[0]  # Eq. (29): F = R_BF [-D, 0, 0]
    fy = -drag * flow_dir[1]
    fz = -drag * flow_dir[2]
    force_out[0] = fx
    force_out[1] = fy
    force_out[2] = fz
    torque_out[0] = centre[1] * fz - centre[2] * fy  # Eq. (32)
    torque_out[1] = centre[2] * fx - centre[0] * fz
    torque_out[2] = centre[0] * fy - centre[1] * fx

