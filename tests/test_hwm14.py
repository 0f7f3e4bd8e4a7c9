"""HWM14 + DWM07: official check values, intermediate values of MODEL.md §10, properties and input checks.

The check CSVs and coefficient files are read through the data-directory setting
(``SHIFTMASS_DATA_DIR``, set to ``../shared/data`` by conftest.py), never from copies.
"""

from __future__ import annotations

import csv

import numpy as np
import pytest
from scipy.special import factorial, lpmv

from shiftmass.datadir import dataset_dir
from shiftmass.environment import hwm14 as public_hwm14
from shiftmass.models.environment import dwm07 as dwm
from shiftmass.models.environment import hwm14_quiet as quiet
from shiftmass.models.environment import quasi_dipole as qd
from shiftmass.models.environment.hwm14 import dwm07, dwm07b, hwm14, hwm14_quiet
from shiftmass.models.environment.hwm14_basis import latitude_functions
from shiftmass.models.environment.hwm14_files import QuasiDipoleCoefficients, load_coefficients

ATOL = 1.5e-3  # m/s, the check values are printed to 3 decimals
DEG = np.pi / 180.0


def _read_csv(name: str) -> list[dict[str, str]]:
    with open(dataset_dir("hwm14") / name, newline="") as handle:
        return list(csv.DictReader(handle))


CHECK_ROWS = _read_csv("checkhwm14_expected.csv")
DWM07B_ROWS = _read_csv("checkhwm14_dwm07b_expected.csv")


def _ids(rows: list[dict[str, str]]) -> list[str]:
    counters: dict[str, int] = {}
    ids = []
    for row in rows:
        counters[row["profile"]] = counters.get(row["profile"], 0) + 1
        ids.append(f"{row['profile']}-{counters[row['profile']]:02d}")
    return ids


def _column(rows, key) -> np.ndarray:
    return np.array([float(row[key]) for row in rows])


@pytest.fixture(scope="module")
def check_results():
    """All check rows evaluated in one vectorised call per entry point: {column: values}."""
    args = (
        _column(CHECK_ROWS, "iyd").astype(int) % 1000,  # MODEL.md §1.1: only D = iyd mod 1000
        _column(CHECK_ROWS, "ut_sec"),
        _column(CHECK_ROWS, "alt_km"),
        _column(CHECK_ROWS, "glat_deg"),
        _column(CHECK_ROWS, "glon_deg"),
    )
    ap = _column(CHECK_ROWS, "ap3h")
    q_mer, q_zon = hwm14_quiet(*args)
    d_mer, d_zon = dwm07(*args, ap)
    t_mer, t_zon = hwm14(*args, ap)
    quiet_only = hwm14(*args, np.full_like(ap, -1.0))
    return {
        "quiet_mer_ms": q_mer, "quiet_zon_ms": q_zon,
        "dwm_mer_ms": d_mer, "dwm_zon_ms": d_zon,
        "total_mer_ms": t_mer, "total_zon_ms": t_zon,
        "hwm14_ap_minus1": quiet_only,
    }


@pytest.fixture(scope="module")
def dwm07b_results():
    return dwm07b(_column(DWM07B_ROWS, "mlt_h"), _column(DWM07B_ROWS, "mlat_deg"), _column(DWM07B_ROWS, "kp"))


def test_check_files_have_all_rows():
    assert len(CHECK_ROWS) + len(DWM07B_ROWS) == 160


@pytest.mark.parametrize("index", range(len(CHECK_ROWS)), ids=_ids(CHECK_ROWS))
def test_official_check_row(index, check_results):
    row = CHECK_ROWS[index]
    for key in ("quiet_mer_ms", "quiet_zon_ms", "dwm_mer_ms", "dwm_zon_ms", "total_mer_ms", "total_zon_ms"):
        assert abs(check_results[key][index] - float(row[key])) <= ATOL, key
    mer, zon = check_results["hwm14_ap_minus1"]
    assert abs(mer[index] - float(row["quiet_mer_ms"])) <= ATOL
    assert abs(zon[index] - float(row["quiet_zon_ms"])) <= ATOL


@pytest.mark.parametrize("index", range(len(DWM07B_ROWS)), ids=_ids(DWM07B_ROWS))
def test_official_dwm07b_row(index, dwm07b_results):
    row = DWM07B_ROWS[index]
    mer, zon = dwm07b_results
    assert abs(mer[index] - float(row["mag_mer_ms"])) <= ATOL
    assert abs(zon[index] - float(row["mag_zon_ms"])) <= ATOL


# ---------------------------------------------------------------------------------------------
# MODEL.md §10: intermediate values at the reference point P and elsewhere
# ---------------------------------------------------------------------------------------------

P = dict(day=150, ut=43200.0, alt_km=400.0, glat=-45.0, glon=-85.0, ap=80.0)


@pytest.fixture(scope="module")
def coeffs():
    return load_coefficients()


def _arr(*values) -> np.ndarray:
    return np.array(values, dtype=np.float64)


@pytest.mark.parametrize(
    "n, m, p_bar, v, w",
    [
        (1, 0, -0.8660254038, -0.6123724357, 0.0),
        (2, 1, -0.9682458366, 0.0, -0.5590169944),
        (3, 0, 0.3307189139, -0.8592329428, 0.0),
        (3, 3, 0.3697549864, -0.3202172114, 0.4528555233),
        (8, 4, 0.9009694124, 0.5496390112, 0.6006462749),
    ],
)
def test_latitude_functions_at_135_degrees(n, m, p_bar, v, w):
    lat = latitude_functions(_arr(135.0 * DEG), 8, 4)
    np.testing.assert_allclose([lat.p[n, m, 0], lat.v[n, m, 0], lat.w[n, m, 0]], [p_bar, v, w], atol=1e-10)


def test_latitude_functions_at_the_pole():
    lat = latitude_functions(_arr(0.0), 8, 4)
    np.testing.assert_allclose([lat.w[1, 1, 0], lat.v[1, 1, 0]], 0.6123724357, atol=1e-10)
    np.testing.assert_allclose([lat.w[2, 1, 0], lat.v[2, 1, 0]], 0.7905694150, atol=1e-10)
    assert abs(lat.v[1, 0, 0]) < 1e-15
    assert np.all(lat.p[:, 1:, 0] == 0.0)


def test_latitude_functions_match_scipy_and_finite_differences():
    """MODEL.md §4.1 definitions: P̄ from SciPy's lpmv (phase removed), V = dP̄/dθ/√(n(n+1)), W = mP̄/(sinθ√(n(n+1)))."""
    theta = _arr(0.3, 1.1, 2.0, 2.9)
    lat = latitude_functions(theta, 10, 4)
    step = 1e-6
    plus, minus = latitude_functions(theta + step, 10, 4), latitude_functions(theta - step, 10, 4)
    for n in range(11):
        for m in range(min(n, 4) + 1):
            norm = np.sqrt((2 * n + 1) / 2.0 * factorial(n - m) / factorial(n + m))
            np.testing.assert_allclose(lat.p[n, m], norm * (-1) ** m * lpmv(m, n, np.cos(theta)), atol=1e-12)
            if n >= 1:
                root = np.sqrt(n * (n + 1.0))
                derivative = (plus.p[n, m] - minus.p[n, m]) / (2 * step)
                np.testing.assert_allclose(lat.v[n, m], derivative / root, atol=1e-8)
                np.testing.assert_allclose(lat.w[n, m], m * lat.p[n, m] / (np.sin(theta) * root), atol=1e-12)


def test_quiet_arguments_at_p():
    np.testing.assert_allclose(quiet.seasonal_phase(_arr(P["day"])), 2.5803635758, atol=1e-10)
    tau = quiet.local_time_phase(_arr(P["ut"]), _arr(P["glon"] * DEG))
    np.testing.assert_allclose(tau, 1.6580627894, atol=1e-10)


BASIS_AT_P = [
    (0, -0.7071067812, 0.0), (1, 0.0, -0.7071067812), (16, 0.5986377338, 0.0), (17, 0.3763414190, 0.0),
    (18, 0.0, 0.5986377338), (19, 0.0, 0.3763414190), (80, 0.0377395437, -0.6100421737),
    (81, 0.4313649578, 0.0533717745), (82, 0.6100421737, 0.0377395437), (83, -0.0533717745, 0.4313649578),
    (112, -0.0319503581, 0.5164626816), (116, 0.0200860093, -0.3246810007),
    (380, -0.0377395437, 0.6100421737), (799, 0.0159583442, -0.7580413275),
]


def _basis_at_p(coeffs):
    glon = _arr(P["glon"] * DEG)
    return quiet.basis_pairs(
        _arr((90.0 - P["glat"]) * DEG), glon,
        quiet.local_time_phase(_arr(P["ut"]), glon), quiet.seasonal_phase(_arr(P["day"])), coeffs.quiet,
    )


def test_basis_pairs_at_p(coeffs):
    zonal, meridional = _basis_at_p(coeffs)
    for k, u_k, m_k in BASIS_AT_P:
        np.testing.assert_allclose([zonal[k, 0], meridional[k, 0]], [u_k, m_k], atol=1e-10, err_msg=f"k={k}")


def test_level_winds_at_p(coeffs):
    zonal, meridional = _basis_at_p(coeffs)
    c = coeffs.quiet.coefficients
    np.testing.assert_allclose([c[28] @ zonal[:, 0], c[28] @ meridional[:, 0]], [-33.5445587, -32.5650888], atol=1e-6)
    np.testing.assert_allclose([c[29] @ zonal[:, 0], c[29] @ meridional[:, 0]], [-83.1781392, 7.6720139], atol=1e-6)


@pytest.mark.parametrize(
    "alt_km, expected",
    [
        (0.0, {0: 1.0}),
        (50.0, {10: 1 / 6, 11: 2 / 3, 12: 1 / 6}),
        (150.0, {25: 0.0088888889, 26: 0.4133333333, 27: 0.5407407407, 28: 0.0370370370}),
        (155.0, {26: 0.1875, 27: 0.6875, 28: 0.125}),
        (175.0, {27: 0.1929012346, 28: 0.7528908016, 29: 0.0542079639}),
        (200.0, {28: 0.6760563376, 29: 0.3239436624}),
        (250.0, {28: 0.2938128742, 29: 0.7061871258}),
        (400.0, {28: 0.0241176294, 29: 0.9758823706}),
    ],
)
def test_level_weights(alt_km, expected, coeffs):
    weights = quiet.level_weights(_arr(alt_km * 1e3), coeffs.quiet)[:, 0]
    reference = np.zeros_like(weights)
    reference[list(expected)] = list(expected.values())
    np.testing.assert_allclose(weights, reference, atol=1e-9)


def test_level_weights_continuous_at_case_boundaries(coeffs):
    """MODEL.md §9: tiny jumps across 155 km and 200 km. At 200 km e1[3] differs from the spline
    combination by 2.4e-9, which times the ~50 m/s spread of levels 28/29 gives ~1.2e-7 m/s."""
    for alt_km in (155.0, 200.0):
        alts = _arr(np.nextafter(alt_km, 0.0), alt_km, np.nextafter(alt_km, 1e9))
        assert np.ptp(quiet.level_weights(alts * 1e3, coeffs.quiet), axis=1).max() < 3e-9
        mer, zon = hwm14_quiet(150, 43200.0, alts, -45.0, -85.0)
        assert np.ptp(mer) < 2e-7 and np.ptp(zon) < 2e-7


def test_quiet_wind_at_p():
    mer, zon = hwm14_quiet(P["day"], P["ut"], P["alt_km"], P["glat"], P["glon"])
    np.testing.assert_allclose([mer, zon], [6.7015904, -81.9810949], atol=1e-6)


@pytest.mark.parametrize("ap, kp", [(80.0, 6.0), (48.0, 5.0), (30.0, 4.2), (0.0, 0.0), (400.0, 9.0), (-3.0, 0.0), (900.0, 9.0)])
def test_kp_from_ap(ap, kp):
    np.testing.assert_allclose(dwm.kp_from_ap(_arr(ap)), kp, atol=1e-12)


@pytest.mark.parametrize(
    "kp, expected",
    [
        (0.0, (1.0, 0.0, 0.0)), (0.5, (0.975, 0.025, 0.0)), (2.0, (0.6, 0.4, 0.0)),
        (4.2, (0.0426666667, 0.6884444444, 0.2688888889)), (6.0, (0.0, 0.2222222222, 0.7777777778)),
        (8.0, (0.0, 0.0, 1.0)), (9.0, (0.0, 0.0, 1.0)),
    ],
)
def test_kp_basis(kp, expected):
    np.testing.assert_allclose(dwm.kp_basis(_arr(kp))[0], expected, atol=1e-9)


@pytest.mark.parametrize(
    "glat, glon, mlat, qlon, f1e, f1n, f2e, f2n, mlt_h",
    [
        (-45, -85, -31.4117453, -8.2676423, 0.9288835159, -0.1596488337, 0.1805586060, 0.8728442057, 6.3704544),
        (90, 10, 82.5006561, 170.682434, -0.0219842561, 0.878994409, -1.08925939, 0.0450171027, 18.3004595),
        (0, 0, -12.3044065, 71.9212772, 1.01552386, 0.0409284527, -0.168029689, 1.03222973, 11.7163823),
        (60, -100, 69.4982262, -38.3118504, 0.950805884, -0.258417288, 0.132695819, 1.08358968, 4.36750716),
    ],
)
def test_quasi_dipole_and_mlt(glat, glon, mlat, qlon, f1e, f1n, f2e, f2n, mlt_h, coeffs):
    """MODEL.md §10 QD table (D = 150, UT = 12 h); the reference agrees to float32 precision."""
    coords = qd.geodetic_to_qd(_arr(glat * DEG), _arr(glon * DEG), coeffs.quasi_dipole)
    np.testing.assert_allclose([coords.mlat[0] / DEG, coords.qlon[0] / DEG], [mlat, qlon], atol=2e-5)
    np.testing.assert_allclose(
        [coords.f1e[0], coords.f1n[0], coords.f2e[0], coords.f2n[0]], [f1e, f1n, f2e, f2n], atol=1e-7
    )
    angle = qd.magnetic_local_time_angle(_arr(150), _arr(43200.0), coords.qlon, coeffs.quasi_dipole)
    np.testing.assert_allclose(angle / (15 * DEG), mlt_h, atol=1e-6)


def test_antisolar_point_at_p(coeffs):
    lat, lon = qd.antisolar_point(_arr(150), _arr(43200.0))
    np.testing.assert_allclose([lat[0] / DEG, lon[0] / DEG], [-22.0243372, -180.0], atol=1e-7)
    np.testing.assert_allclose(qd.qd_longitude(lat, lon, coeffs.quasi_dipole) / DEG, -103.8244578, atol=1e-6)


def test_mlt_from_antisolar_nodes_equals_the_pointwise_angle_along_a_track(coeffs):
    """The track's MLT (antisolar QD longitude splined from 600 s nodes) equals the point-by-point angle
    modulo 2π to 1e-6 rad along 8 h of a polar orbit crossing midnight and a day boundary; the winds to 1e-4 m/s."""
    t = np.arange(0.0, 8 * 3600.0, 30.0)
    tau = 150 * 86400.0 + 20 * 3600.0 + t  # day 150, 20:00 UT, into day 151
    day, ut = np.floor(tau / 86400.0), tau % 86400.0
    phase = 2 * np.pi * t / 5400.0
    glat = np.arcsin(np.sin(phase) * np.sin(np.radians(97.0)))
    glon = np.arctan2(np.sin(phase) * np.cos(np.radians(97.0)), np.cos(phase)) - 2 * np.pi * t / 86400.0
    coords = qd.geodetic_to_qd(glat, glon, coeffs.quasi_dipole)
    exact = qd.magnetic_local_time_angle(day, ut, coords.qlon, coeffs.quasi_dipole)
    splined = qd.magnetic_local_time_angle(day, ut, coords.qlon, coeffs.quasi_dipole, node_step_s=600.0)
    difference = np.angle(np.exp(1j * (splined - exact)))
    assert np.max(np.abs(difference)) < 1e-6
    assert np.max(np.abs(difference)) > 0.0  # the nodes were used, not the pointwise path
    args = (day, ut, np.full(t.size, 300.0), np.degrees(glat), np.degrees(glon), 30.0)
    np.testing.assert_allclose(hwm14(*args, mlt_node_step_s=600.0), hwm14(*args), rtol=0, atol=1e-4)
    # out of time order (e.g. a year boundary), every point is evaluated: the same bits as the exact path
    reverse = slice(None, None, -1)
    backwards = qd.magnetic_local_time_angle(day[reverse], ut[reverse], coords.qlon[reverse], coeffs.quasi_dipole,
                                             node_step_s=600.0)
    np.testing.assert_array_equal(backwards, exact[reverse])


def test_latitude_functions_kept_for_the_same_colatitudes_are_read_only():
    theta = np.linspace(0.1, 3.0, 7)
    first = latitude_functions(theta, 8, 4)
    again = latitude_functions(theta.copy(), 8, 4)
    assert again is first and not first.p.flags.writeable
    other = latitude_functions(theta + 1e-3, 8, 4)
    assert other is not first and not np.array_equal(other.p, first.p)


def test_aligned_dipole_gives_identity_base_vectors():
    """MODEL.md §6.2 sanity check: x = sinθ cosφ, y = sinθ sinφ, z = cosθ gives f1 = east, f2 = north."""
    x, y, z = np.zeros(61), np.zeros(61), np.zeros(61)
    z[1] = np.sqrt(2.0 / 3.0)  # (1, 0): P̄_1^0 = √(3/2) cosθ
    x[9] = y[10] = 2.0 / np.sqrt(3.0)  # (1, 1, c) and (1, 1, s): P̄_1^1 = (√3/2) sinθ
    aligned = QuasiDipoleCoefficients(nmax=8, mmax=4, x=x, y=y, z=z)
    glat, glon = _arr(-60.0, 0.0, 33.0, 80.0) * DEG, _arr(-170.0, 0.0, 45.0, 120.0) * DEG
    coords = qd.geodetic_to_qd(glat, glon, aligned)
    np.testing.assert_allclose(coords.mlat, glat, atol=1e-12)
    np.testing.assert_allclose(coords.qlon, glon, atol=1e-12)
    np.testing.assert_allclose([coords.f1e, coords.f2n], 1.0, atol=1e-12)
    np.testing.assert_allclose([coords.f1n, coords.f2e], 0.0, atol=1e-12)


@pytest.mark.parametrize(
    "mlt_h, mlat, kp, t_lat, mask, winds",
    [
        (6.3704544, -31.4117453, 6.0, 56.9321323, 0.0016920909, (45.6900858, -29.2985032)),
        (3.0, 45.0, 6.0, 48.9421899, 0.2717924305, (-6.2464280, -33.0770920)),
    ],
)
def test_dwm07b_intermediates(mlt_h, mlat, kp, t_lat, mask, winds, coeffs):
    angle, lat, kp_arr = _arr(15 * mlt_h * DEG), _arr(mlat * DEG), _arr(kp)
    np.testing.assert_allclose(dwm.mask_latitude(angle, kp_arr) / DEG, t_lat, atol=1e-6)
    np.testing.assert_allclose(dwm.high_latitude_mask(angle, lat, kp_arr, coeffs.disturbance), mask, atol=1e-9)
    np.testing.assert_allclose(np.ravel(dwm.magnetic_wind(angle, lat, kp_arr, coeffs.disturbance)), winds, atol=2e-6)


def test_disturbance_and_total_at_p():
    args = (P["day"], P["ut"], P["alt_km"], P["glat"], P["glon"], P["ap"])
    np.testing.assert_allclose(dwm07(*args), [44.5577985, -18.9651584], atol=2e-6)
    np.testing.assert_allclose(hwm14(*args), [51.2593889, -100.9462533], atol=2e-6)


# ---------------------------------------------------------------------------------------------
# Properties
# ---------------------------------------------------------------------------------------------

def _random_inputs(n: int, seed: int = 7):
    rng = np.random.default_rng(seed)
    return (
        rng.integers(0, 367, n), rng.uniform(-20000.0, 110000.0, n), rng.uniform(0.0, 600.0, n),
        rng.uniform(-90.0, 90.0, n), rng.uniform(-400.0, 400.0, n), rng.uniform(-5.0, 450.0, n),
    )


def test_total_equals_quiet_plus_disturbance():
    day, ut, alt, glat, glon, ap = _random_inputs(500)
    total = np.array(hwm14(day, ut, alt, glat, glon, ap))
    expected = np.array(hwm14_quiet(day, ut, alt, glat, glon))
    disturbance = np.array(dwm07(day, ut, alt, glat, glon, ap))
    expected[:, ap >= 0] += disturbance[:, ap >= 0]
    np.testing.assert_allclose(total, expected, rtol=0, atol=1e-10)


def test_ap_zero_switches_disturbance_on_and_negative_ap_is_quiet():
    quiet_wind = np.array(hwm14(280, 75600.0, 350.0, 38.0, 125.0, -1.0))
    with_kp0 = np.array(hwm14(280, 75600.0, 350.0, 38.0, 125.0, 0.0))
    assert np.all(np.abs(with_kp0 - quiet_wind) > 1.0)
    np.testing.assert_allclose(quiet_wind, hwm14_quiet(280, 75600.0, 350.0, 38.0, 125.0), atol=0)
    np.testing.assert_allclose(dwm07(280, 75600.0, 350.0, 38.0, 125.0, -1.0), dwm07(280, 75600.0, 350.0, 38.0, 125.0, 0.0))


def test_longitude_periodicity():
    day, ut, alt, glat, glon, ap = _random_inputs(200, seed=3)
    base = np.array(hwm14(day, ut, alt, glat, glon, ap))
    for shift in (360.0, -360.0, 720.0):
        np.testing.assert_allclose(hwm14(day, ut, alt, glat, glon + shift, ap), base, atol=1e-9)


def test_quiet_model_is_24h_periodic_in_ut():
    day, ut, alt, glat, glon, _ = _random_inputs(200, seed=5)
    np.testing.assert_allclose(hwm14_quiet(day, ut + 86400.0, alt, glat, glon), hwm14_quiet(day, ut, alt, glat, glon), atol=1e-9)


def test_scalar_and_array_inputs_agree():
    day, ut, alt, glat, glon, ap = _random_inputs(12, seed=11)
    mer, zon = hwm14(day, ut, alt, glat, glon, ap)
    for i in range(day.size):
        point = hwm14(int(day[i]), float(ut[i]), float(alt[i]), float(glat[i]), float(glon[i]), float(ap[i]))
        assert point[0].shape == () and point[1].shape == ()
        np.testing.assert_allclose(point, [mer[i], zon[i]], atol=1e-12)


def test_broadcasting_shapes():
    alt = np.linspace(0.0, 500.0, 6)[:, None]
    glat = np.linspace(-90.0, 90.0, 7)
    mer, zon = hwm14(172, 3600.0, alt, glat, 30.0, 15.0)
    assert mer.shape == zon.shape == (6, 7)
    column = hwm14(172, 3600.0, alt[:, 0], glat[5], 30.0, 15.0)
    np.testing.assert_allclose(mer[:, 5], column[0], atol=1e-12)
    np.testing.assert_allclose(zon[:, 5], column[1], atol=1e-12)
    mag = dwm07b(np.arange(4.0)[:, None], np.array([-50.0, 0.0, 70.0]), 3.0)
    assert mag[0].shape == (4, 3)


def test_poles_are_finite_and_depend_on_longitude_frame():
    mer, zon = hwm14(305, 64800.0, 250.0, np.array([90.0, 90.0, -90.0]), np.array([30.0, 120.0, 30.0]), 48.0)
    assert np.all(np.isfinite(mer)) and np.all(np.isfinite(zon))
    assert abs(mer[0] - mer[1]) > 1.0


def test_public_facade_exports_hwm14():
    assert public_hwm14 is hwm14


def test_coefficients_are_parsed_once_per_directory():
    assert load_coefficients() is load_coefficients()


# ---------------------------------------------------------------------------------------------
# Input validation: ValueError naming the argument and the offending value, nothing computed
# ---------------------------------------------------------------------------------------------

GOOD = dict(day_of_year=150, ut_seconds=43200.0, alt_km=300.0, glat_deg=10.0, glon_deg=20.0, ap3h=15.0)


@pytest.mark.parametrize(
    "name, value, text",
    [
        ("alt_km", -1.0, "-1.0"),
        ("alt_km", np.array([100.0, -0.5]), "-0.5"),
        ("glat_deg", 91.0, "91.0"),
        ("glat_deg", -90.5, "-90.5"),
        ("ut_seconds", np.nan, "nan"),
        ("glon_deg", np.inf, "inf"),
        ("alt_km", np.inf, "inf"),
        ("ap3h", np.nan, "nan"),
        ("day_of_year", 150.5, "150.5"),
        ("day_of_year", -1, "-1"),
        ("day_of_year", 1000, "1000"),
    ],
)
def test_bad_inputs_raise_value_error(name, value, text):
    with pytest.raises(ValueError, match=name) as excinfo:
        hwm14(**{**GOOD, name: value})
    assert text in str(excinfo.value)


def test_altitude_error_states_the_allowed_range():
    with pytest.raises(ValueError, match=r"alt_km must lie in \[0, inf\] km"):
        hwm14_quiet(150, 0.0, -10.0, 0.0, 0.0)


def test_latitude_error_states_the_allowed_range():
    with pytest.raises(ValueError, match=r"glat_deg must lie in \[-90, 90\] degrees; got 95"):
        dwm07(150, 0.0, 300.0, 95.0, 0.0, 10.0)


@pytest.mark.parametrize("name, args", [("mlat_deg", (3.0, 90.1, 2.0)), ("mlt_h", (np.nan, 0.0, 2.0)), ("kp", (3.0, 0.0, np.inf))])
def test_dwm07b_bad_inputs(name, args):
    with pytest.raises(ValueError, match=name):
        dwm07b(*args)
