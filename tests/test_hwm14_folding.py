"""HWM14 quiet wind with the season factors folded into the coefficients (one fold per day number) against the
unfolded formulation of MODEL.md §5.3 (every basis pair evaluated at every point, one GEMM): the same sums,
regrouped, so equal to rounding."""

from __future__ import annotations

import numpy as np
import pytest

from shiftmass.models.environment import hwm14_quiet as quiet_model
from shiftmass.models.environment.hwm14_files import load_coefficients


@pytest.fixture(scope="module")
def quiet():
    return load_coefficients().quiet


def test_every_basis_pair_is_a_season_factor_times_a_season_free_pair(quiet):
    rng = np.random.default_rng(3)
    n = 40
    colat, lon, tau = rng.uniform(0.0, np.pi, n), rng.uniform(-np.pi, np.pi, n), rng.uniform(0.0, 20.0, n)
    base_u, base_m = quiet_model.base_pairs(colat, lon, tau, quiet)
    base, order, kind = quiet_model.season_layout(quiet)
    assert base.shape == (quiet.coefficients.shape[1],) and base_u.shape[0] == base.max() + 1 < base.size / 4
    for sigma in (0.0, 0.7, 3.1, 6.2):
        full_u, full_m = quiet_model.basis_pairs(colat, lon, tau, np.full(n, sigma), quiet)
        s = order * sigma
        factor = np.where(order == 0, 1.0, np.where(kind == 0, np.cos(s), np.where(kind == 1, 1.0, -1.0) * np.sin(s)))
        np.testing.assert_allclose(full_u, factor[:, None] * base_u[base], rtol=0, atol=1e-15)
        np.testing.assert_allclose(full_m, factor[:, None] * base_m[base], rtol=0, atol=1e-15)


def test_folded_quiet_wind_equals_the_unfolded_sum_across_a_day_boundary(quiet):
    rng = np.random.default_rng(4)
    n = 300
    day = np.where(np.arange(n) < n // 2, 171.0, 172.0)  # two day numbers in one block
    ut = rng.uniform(0.0, 86400.0, n)
    alt = rng.uniform(100e3, 500e3, n)  # below and above the 200 km fold (more active levels below)
    lat, lon = rng.uniform(-1.5, 1.5, n), rng.uniform(-np.pi, np.pi, n)
    meridional, zonal = quiet_model.quiet_wind(day, ut, alt, lat, lon, quiet)
    u_basis, m_basis = quiet_model.basis_pairs(0.5 * np.pi - lat, lon, quiet_model.local_time_phase(ut, lon),
                                               quiet_model.seasonal_phase(day), quiet)
    weights = quiet_model.level_weights(alt, quiet)
    expected_zonal = np.einsum("dp,dp->p", weights, quiet.coefficients @ u_basis)
    expected_meridional = np.einsum("dp,dp->p", weights, quiet.coefficients @ m_basis)
    assert np.abs(expected_zonal).max() > 20.0
    np.testing.assert_allclose(zonal, expected_zonal, rtol=0, atol=1e-10)
    np.testing.assert_allclose(meridional, expected_meridional, rtol=0, atol=1e-10)
