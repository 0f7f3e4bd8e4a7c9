"""HWM14 quiet-time horizontal wind (Drob et al. 2015), MODEL.md §5, vectorised over points.

Internal SI interface: angles in rad, altitude in m, time in s; winds in m/s in the local geographic
north/east frame. Points are 1-D arrays; the public wrapper in ``hwm14.py`` handles broadcasting.
"""

from __future__ import annotations

import numpy as np

from shiftmass.models.environment.hwm14_basis import HOUR_ANGLE_RATE, bspline_basis, latitude_functions
from shiftmass.models.environment.hwm14_files import QuietCoefficients

SCALE_HEIGHT_M = 60.0e3  # MODEL.md §3: e-folding scale H above 200 km
DAYS_PER_YEAR = 365.25  # MODEL.md §3: seasonal argument
CHUNK_POINTS = 1024  # points per block of basis evaluation (bounds memory to ~15 MB)


def seasonal_phase(day_of_year: np.ndarray) -> np.ndarray:
    """σ = 2π D / 365.25 (rad) from the integer day number D; UT is not added (MODEL.md §5.1)."""
    return 2.0 * np.pi * np.asarray(day_of_year, dtype=np.float64) / DAYS_PER_YEAR


def local_time_phase(ut_s: np.ndarray, glon_rad: np.ndarray) -> np.ndarray:
    """τ = 2π t / 24 with t = UT + longitude/15° (rad); no wrapping is needed (MODEL.md §5.1)."""
    return HOUR_ANGLE_RATE * ut_s + glon_rad


def level_weights(alt_m: np.ndarray, quiet: QuietCoefficients) -> np.ndarray:
    """Altitude weights w_d of the coefficient levels, shape (levels, npoints) (MODEL.md §5.4).

    Case 1 below t_29 (155 km): plain B-splines. Case 2 up to t_31 (200 km): levels 26, 27 keep their
    splines, B_28..B_30 are folded onto levels 28, 29 with e1[0..2], e2[0..2]. Case 3 above 200 km:
    exponential relaxation to level 29 with e1[3..4], e2[3..4].
    """
    knots, degree = quiet.knots_m, quiet.spline_degree
    nlevels = quiet.coefficients.shape[0]
    last = nlevels - 1  # level 29
    z_fold, z_top = knots[last], knots[last + 2]  # 155 km, 200 km
    above = alt_m > z_top  # case 3: no B-spline needed (an orbit's points all lie here)
    weights = np.zeros((nlevels, alt_m.size))
    below = ~above
    if below.any():
        splines = bspline_basis(alt_m[below], knots, degree)  # (33, points at or below z_top)
        weights[:, below] = splines[:nlevels]  # case 1
        fold = (alt_m[below] >= z_fold)  # case 2
        folded = splines[last - 1 : last + 2, fold]
        index = np.flatnonzero(below)[fold]
        weights[last - 1, index] = quiet.e1[:3] @ folded
        weights[last, index] = quiet.e2[:3] @ folded
    decay = np.exp(-(alt_m[above] - z_top) / SCALE_HEIGHT_M)
    weights[last - 1, above] = quiet.e1[3] * decay + quiet.e1[4]
    weights[last, above] = quiet.e2[3] * decay + quiet.e2[4]
    return weights


def _fill_zonal_mean(zonal, meridional, k, colat_rad, n_seasons, nmax, season) -> int:
    """Block A: zonal mean on sin(nθ), each coefficient feeding one component (MODEL.md §5.3).

    Writes rows k.. of the (nbf, npoints) basis arrays; returns the next free row.
    """
    sin_n = np.sin(np.arange(1, nmax + 1)[:, None] * colat_rad)  # (N_a, npoints)
    pairs_u = zonal[k : k + 2 * nmax].reshape(nmax, 2, -1)  # A0: (a, b) per n
    pairs_m = meridional[k : k + 2 * nmax].reshape(nmax, 2, -1)
    np.negative(sin_n, out=pairs_u[:, 0])
    np.negative(sin_n, out=pairs_m[:, 1])
    k += 2 * nmax
    for cs, ss in season[:n_seasons]:  # A1: (a, b, c, e) per n
        quad_u = zonal[k : k + 4 * nmax].reshape(nmax, 4, -1)
        quad_m = meridional[k : k + 4 * nmax].reshape(nmax, 4, -1)
        np.multiply(sin_n, -cs, out=quad_u[:, 0])
        np.multiply(sin_n, ss, out=quad_u[:, 1])
        quad_m[:, 2] = quad_u[:, 0]
        quad_m[:, 3] = quad_u[:, 1]
        k += 4 * nmax
    return k


def _fill_waves(zonal, meridional, k, lat, phase, max_order, n_seasons, nmax, season) -> int:
    """Blocks B (stationary waves, phase λ) and C (migrating tides, phase τ), MODEL.md §5.3.

    For each order m: the s = 0 4-groups for n = m..N, then for s = 1..S the 8-groups
    [cos(sσ)·4-group, sin(sσ)·4-group]. 4-group (α, β, γ, δ): α (U, M) = (-V cos ψ, +W sin ψ),
    β = (+V sin ψ, +W cos ψ), γ = (-W sin ψ, -V cos ψ), δ = (-W cos ψ, +V sin ψ).
    Writes rows k.. of the (nbf, npoints) basis arrays; returns the next free row.
    """
    for m in range(1, max_order + 1):
        nn = nmax - m + 1
        v, w = lat.v[m : nmax + 1, m], lat.w[m : nmax + 1, m]
        cos_psi, sin_psi = np.cos(m * phase), np.sin(m * phase)
        vc, vs, wc, ws = v * cos_psi, v * sin_psi, w * cos_psi, w * sin_psi
        group_u = zonal[k : k + 4 * nn].reshape(nn, 4, -1)
        group_m = meridional[k : k + 4 * nn].reshape(nn, 4, -1)
        np.negative(vc, out=group_u[:, 0])
        group_u[:, 1] = vs
        np.negative(ws, out=group_u[:, 2])
        np.negative(wc, out=group_u[:, 3])
        group_m[:, 0] = ws
        group_m[:, 1] = wc
        np.negative(vc, out=group_m[:, 2])
        group_m[:, 3] = vs
        k += 4 * nn
        for cs, ss in season[:n_seasons]:
            for out, group in ((zonal, group_u), (meridional, group_m)):
                group8 = out[k : k + 8 * nn].reshape(nn, 2, 4, -1)
                np.multiply(group, cs, out=group8[:, 0])
                np.multiply(group, ss, out=group8[:, 1])
            k += 8 * nn
    return k


def basis_pairs(colat_rad, glon_rad, tau_rad, sigma_rad, quiet: QuietCoefficients):
    """The (U_k, M_k) basis pairs of one level, each of shape (nbf, npoints), MODEL.md §5.2–5.3.

    Arguments: colatitude θ, longitude λ, local-time phase τ, seasonal phase σ (all rad, 1-D).
    """
    s_a, n_a, m_p, s_p, n_p, l_t, s_t, n_t = quiet.orders
    nbf = quiet.coefficients.shape[1]
    zonal = np.zeros((nbf, colat_rad.size))
    meridional = np.zeros((nbf, colat_rad.size))
    season = [(np.cos(s * sigma_rad), np.sin(s * sigma_rad)) for s in range(1, max(s_a, s_p, s_t) + 1)]
    lat = latitude_functions(colat_rad, quiet.nmax, quiet.mmax)
    k = _fill_zonal_mean(zonal, meridional, 0, colat_rad, s_a, n_a, season)
    k = _fill_waves(zonal, meridional, k, lat, glon_rad, m_p, s_p, n_p, season)
    k = _fill_waves(zonal, meridional, k, lat, tau_rad, l_t, s_t, n_t, season)
    if k != nbf:
        raise ValueError(f"order vector {quiet.orders} implies {k} coefficients per level, the file has {nbf}")
    return zonal, meridional


def season_layout(quiet: QuietCoefficients) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """How each of the nbf basis pairs of :func:`basis_pairs` depends on the season (MODEL.md §5.3):
    (base, order, kind), each (nbf,). Pair k is ``factor_k(σ)`` times the season-free pair ``base[k]`` of
    :func:`base_pairs` (the s = 0 rows, in their order): factor 1 for ``order`` 0, else cos(sσ) (``kind``
    0), sin(sσ) (1) or −sin(sσ) (2) with s = ``order``. Walks the blocks exactly as the fill functions do."""
    s_a, n_a, m_p, s_p, n_p, l_t, s_t, n_t = quiet.orders
    base, order, kind = [], [], []
    j = 0
    zonal_base = j  # block A0: pairs (a, b) per n
    for row in range(2 * n_a):
        base.append(j + row), order.append(0), kind.append(0)
    j += 2 * n_a
    for season in range(1, s_a + 1):  # A1: (a, b, c, e) per n = (cos, −sin) on a, (cos, −sin) on b
        for n in range(n_a):
            for pair, sign in ((0, 0), (0, 2), (1, 0), (1, 2)):
                base.append(zonal_base + 2 * n + pair), order.append(season), kind.append(sign)
    for max_order, n_seasons, nmax in ((m_p, s_p, n_p), (l_t, s_t, n_t)):  # blocks B and C
        for m in range(1, max_order + 1):
            nn = nmax - m + 1
            group_base = j
            for row in range(4 * nn):
                base.append(j + row), order.append(0), kind.append(0)
            j += 4 * nn
            for season in range(1, n_seasons + 1):  # 8-groups [cos · 4-group, sin · 4-group]
                for i in range(nn):
                    for half in (0, 1):
                        for q in range(4):
                            base.append(group_base + 4 * i + q), order.append(season), kind.append(half)
    return np.array(base), np.array(order), np.array(kind)


def base_pairs(colat_rad, glon_rad, tau_rad, quiet: QuietCoefficients):
    """The season-free basis pairs (the s = 0 rows of :func:`basis_pairs`), each (nbase, npoints)."""
    s_a, n_a, m_p, s_p, n_p, l_t, s_t, n_t = quiet.orders
    waves = sum(n_p - m + 1 for m in range(1, m_p + 1)) + sum(n_t - m + 1 for m in range(1, l_t + 1))
    nbase = 2 * n_a + 4 * waves
    zonal = np.zeros((nbase, colat_rad.size))
    meridional = np.zeros((nbase, colat_rad.size))
    lat = latitude_functions(colat_rad, quiet.nmax, quiet.mmax)
    k = _fill_zonal_mean(zonal, meridional, 0, colat_rad, 0, n_a, [])
    k = _fill_waves(zonal, meridional, k, lat, glon_rad, m_p, 0, n_p, [])
    _fill_waves(zonal, meridional, k, lat, tau_rad, l_t, 0, n_t, [])
    return zonal, meridional


_LAYOUTS: dict[int, tuple] = {}  # per process: id(quiet) → (quiet, season_layout(quiet))


def folded_coefficients(quiet: QuietCoefficients, levels: np.ndarray, sigma_rad: float) -> np.ndarray:
    """Coefficients (len(levels), nbase) of the season-free pairs at seasonal phase σ: c'_{d,j} = Σ_k c_{d,k}
    factor_k(σ) over the pairs k with base j (:func:`season_layout`), so Σ_k c_{d,k} U_k = Σ_j c'_{d,j} B_j."""
    held = _LAYOUTS.get(id(quiet))
    if held is None or held[0] is not quiet:
        held = _LAYOUTS[id(quiet)] = (quiet, season_layout(quiet))
    base, order, kind = held[1]
    angle = order * sigma_rad
    sine = np.where(kind == 1, 1.0, -1.0) * np.sin(angle)
    factor = np.where(order == 0, 1.0, np.where(kind == 0, np.cos(angle), sine))
    folded = np.zeros((len(levels), int(base.max()) + 1))
    np.add.at(folded.T, base, (quiet.coefficients[levels] * factor).T)
    return folded


def quiet_wind(day, ut_s, alt_m, glat_rad, glon_rad, quiet: QuietCoefficients):
    """Quiet-time (meridional, zonal) wind in m/s at 1-D points (MODEL.md §5, §7 step 2).

    ``day`` is the integer day number D; ut in s; alt in m; geodetic latitude/longitude in rad, used
    as spherical coordinates. Evaluated in blocks of CHUNK_POINTS to bound memory.

    The seasonal phase σ depends on the day number only, so within a day the season factors fold into the
    coefficients (:func:`folded_coefficients`) and only the season-free pairs are evaluated at the points
    (≈ 5× fewer than :func:`basis_pairs`): the same sums regrouped.
    """
    meridional = np.empty(alt_m.size)
    zonal = np.empty(alt_m.size)
    for start in range(0, alt_m.size, CHUNK_POINTS):
        part = slice(start, start + CHUNK_POINTS)
        colat = 0.5 * np.pi - glat_rad[part]
        u_basis, m_basis = base_pairs(colat, glon_rad[part], local_time_phase(ut_s[part], glon_rad[part]), quiet)
        # MODEL.md §7: level winds u_d = Σ_k c_{d,k} U_k, then u = Σ_d w_d u_d, over the levels with a nonzero
        # weight at some point of the block only (two above 200 km, at most four below)
        weights = level_weights(alt_m[part], quiet)
        levels = np.flatnonzero(np.any(weights != 0.0, axis=1))
        weights = weights[levels]
        days = day[part]
        out_u, out_m = np.empty(days.size), np.empty(days.size)
        for value in np.unique(days):
            same = days == value
            if same.all():  # one day in the block (the common case): no copies of the basis
                same = slice(None)
            coefficients = folded_coefficients(quiet, levels, float(seasonal_phase(value)))
            out_u[same] = np.einsum("dp,dp->p", weights[:, same], coefficients @ u_basis[:, same])
            out_m[same] = np.einsum("dp,dp->p", weights[:, same], coefficients @ m_basis[:, same])
        zonal[part], meridional[part] = out_u, out_m
    return meridional, zonal
