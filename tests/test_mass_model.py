"""Mass model (paper, "Mass and inertia model"): sphere host, rigid host, shifting masses, composite system."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dynamics_support import random_inertia, skew_square
from shiftmass.models.mass import MassSystem, RigidHost, ShiftingMass, SphereHost


def test_sphere_host_closed_forms():
    host = SphereHost(density=500.0, radius=0.1, kappa=0.1, d_mp=0.033)
    M_S = 500.0 * 4 / 3 * math.pi * 0.1**3
    assert host.sphere_mass == pytest.approx(M_S, rel=1e-15)
    assert host.sphere_inertia == pytest.approx(0.4 * M_S * 0.1**2, rel=1e-14)  # 8/15 π ρ R⁵ = 2/5 M R²
    assert host.point_mass == pytest.approx(0.1 * M_S)
    assert host.mass == pytest.approx(1.1 * M_S)
    assert host.d_c == pytest.approx(0.1 * 0.033 / 1.1)


def test_sphere_host_com_and_inertia_match_particle_sum():
    """The corrected Eq. (1) against the generic parallel-axis sum of the sphere and the point mass."""
    host = SphereHost(density=500.0, radius=0.1, kappa=0.1, d_mp=0.04)
    sphere_centre = np.array([-host.d_c, 0.0, 0.0])
    point = np.array([host.d_mp - host.d_c, 0.0, 0.0])
    # B0's origin is the host CoM
    np.testing.assert_allclose(host.sphere_mass * sphere_centre + host.point_mass * point, 0.0, atol=1e-16)
    particle_sum = (host.sphere_inertia * np.eye(3) + host.sphere_mass * skew_square(sphere_centre)
                    + host.point_mass * skew_square(point))
    np.testing.assert_allclose(host.inertia, particle_sum, rtol=1e-14, atol=1e-18)
    # the factor printed in the paper, M_S (1+κ)/κ, fails the same check
    printed = host.sphere_inertia * np.eye(3) + host.sphere_mass * (1.1 / 0.1) * np.diag([0, 1, 1]) * host.d_mp**2
    assert not np.allclose(printed, particle_sum, rtol=1e-3)


@pytest.mark.parametrize("d_mp, restoring", [(0.03, True), (-0.03, False)])
def test_sign_of_d_p_by_torque(d_mp, restoring):
    """Flow along −i, body yawed by a small ψ: drag at the sphere centre (Eq. 32) restores ψ when the CoM leads
    the centre of pressure (d_p = d_c > 0) and amplifies it when it trails."""
    host = SphereHost(density=500.0, radius=0.1, kappa=0.1, d_mp=d_mp)
    psi, drag = 0.01, 1e-4
    flow_axis_in_body = np.array([math.cos(psi), -math.sin(psi), 0.0])  # i_F seen from a body yawed by +ψ
    force = -drag * flow_axis_in_body
    torque = np.cross(host.reference_point, force)
    assert (torque[2] < 0) == restoring
    assert torque[2] == pytest.approx(-host.d_c * drag * math.sin(psi), rel=1e-12)


def test_composite_properties_against_particle_sum():
    rng = np.random.default_rng(1)
    host = RigidHost(4.0, np.diag([0.05, 0.05, 0.01]), [0.0, 0.0, 0.01])
    masses = [ShiftingMass(0.15, v / np.linalg.norm(v), rng.normal(scale=0.02, size=3), -0.035, 0.035,
                           inertia=random_inertia(rng, 1e-5), name=f"m{k}")
              for k, v in enumerate(rng.normal(size=(3, 3)))]
    system = MassSystem(host, masses)
    s = np.array([0.01, -0.02, 0.03])
    r = system.positions(s)
    np.testing.assert_allclose(r, [mass.home + sn * mass.axis for mass, sn in zip(masses, s)])
    assert system.total_mass == pytest.approx(4.45)
    com = (0.15 * r).sum(0) / 4.45
    np.testing.assert_allclose(system.center_of_mass(s), com, rtol=1e-14)
    about_origin = host.inertia + sum(0.15 * skew_square(rn) + mass.inertia for rn, mass in zip(r, masses))
    np.testing.assert_allclose(system.inertia_about_origin(s), about_origin, rtol=1e-14)
    # about the CoM: sum over bodies of own inertia + m |r - c|² terms
    about_com = (host.inertia + 4.0 * skew_square(-com)
                 + sum(0.15 * skew_square(rn - com) + mass.inertia for rn, mass in zip(r, masses)))
    np.testing.assert_allclose(system.inertia_about_com(s), about_com, rtol=1e-13)


BAD_INPUTS = [
    (lambda: SphereHost(0.0, 0.1, 0.1, 0.01), "host.density"),
    (lambda: SphereHost(-500.0, 0.1, 0.1, 0.01), "host.density"),
    (lambda: SphereHost(500.0, 0.0, 0.1, 0.01), "host.radius"),
    (lambda: SphereHost(500.0, -0.1, 0.1, 0.01), "host.radius"),
    (lambda: SphereHost(500.0, 0.1, 0.0, 0.01), "host.kappa"),
    (lambda: SphereHost(500.0, 0.1, -0.2, 0.01), "host.kappa"),
    (lambda: SphereHost(500.0, 0.1, 0.1, 0.2), "host.d_mp"),
    (lambda: SphereHost(500.0, float("nan"), 0.1, 0.01), "host.radius"),
    (lambda: RigidHost(0.0, np.eye(3)), "host.mass"),
    (lambda: RigidHost(1.0, np.diag([1.0, 1.0, 3.0])), "triangle inequality"),
    (lambda: RigidHost(1.0, np.diag([1.0, -1.0, 1.0])), "positive definite"),
    (lambda: RigidHost(1.0, [[1.0, 0.2, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), "symmetric"),
    (lambda: RigidHost(1.0, np.eye(2)), "3×3"),
    (lambda: ShiftingMass(0.0, [1, 0, 0]), "masses.mass.mass"),
    (lambda: ShiftingMass(-0.1, [1, 0, 0]), "masses.mass.mass"),
    (lambda: ShiftingMass(0.1, [1, 1, 0]), "unit vector"),
    (lambda: ShiftingMass(0.1, [0, 0, 0]), "unit vector"),
    (lambda: ShiftingMass(0.1, [1, 0]), "3 components"),
    (lambda: ShiftingMass(0.1, [1, 0, 0], s_min=0.02, s_max=0.01), "s_min"),
    (lambda: ShiftingMass(0.1, [1, 0, 0], inertia=np.diag([1.0, 1.0, 5.0])), "triangle inequality"),
]


@pytest.mark.parametrize("make, field", BAD_INPUTS)
def test_bad_input_names_field_and_value(make, field):
    with pytest.raises(ValueError) as error:
        make()
    assert field in str(error.value)


def test_bad_input_message_gives_value_and_range():
    with pytest.raises(ValueError, match=r"host\.d_mp = 0\.2: allowed range is \[-0\.1, 0\.1\] m"):
        SphereHost(500.0, 0.1, 0.1, 0.2)
    with pytest.raises(ValueError, match=r"host\.density = -1\.0: must be > 0 kg/m³"):
        SphereHost(-1.0, 0.1, 0.1, 0.0)


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_masses=st.integers(0, 5))
def test_composite_inertia_is_physical_for_random_valid_systems(seed, n_masses):
    rng = np.random.default_rng(seed)
    host = RigidHost(rng.uniform(1, 50), random_inertia(rng, rng.uniform(0.01, 1)))
    masses = []
    for k in range(n_masses):
        axis = rng.normal(size=3)
        masses.append(ShiftingMass(rng.uniform(0.01, 1), axis / np.linalg.norm(axis), rng.normal(scale=0.1, size=3),
                                   -0.05, 0.05, name=f"m{k}"))
    system = MassSystem(host, masses)
    s = rng.uniform(-0.05, 0.05, n_masses)
    inertia = system.inertia_about_com(s)
    moments = np.linalg.eigvalsh(inertia)
    assert moments[0] > 0 and moments[2] <= moments[0] + moments[1] + 1e-12 * moments[2]
    # parallel-axis theorem: about the origin exceeds about the CoM by M_tot [c×]ᵀ[c×]
    com = system.center_of_mass(s)
    np.testing.assert_allclose(system.inertia_about_origin(s) - inertia, system.total_mass * skew_square(com),
                               atol=1e-12 * np.abs(inertia).max())
