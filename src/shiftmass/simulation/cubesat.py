"""Box-host plant builder (panel aerodynamics, gravity gradient, magnetorquers; kernel
``kernels/plugins/box_plant.py``) and the paper's "Shift-Mass Sat" 3U CubeSat ("Practical implementation on
a 3U CubeSat", Figs. 8–9).

Shift-Mass Sat (SI, B0 at the host CoM, roll i along the long axis, flying along the velocity):

* box 0.34 × 0.1 × 0.1 m; host (everything but the three moving masses) 2.435 kg from a COTS 3U budget:
  structure 0.30, EPS + battery 0.35, body-mounted solar panels 0.50, OBC 0.10, UHF/VHF radio and antennas
  0.20, attitude sensors 0.15, magnetorquer boards 0.20, shifting-mass mechanism (rails, motors, drivers)
  0.35, payload/harness/fasteners 0.285 kg; inertia of a homogeneous box of that mass.
* three orthogonal 150 g point masses with 70 mm useful travel (±35 mm about home) on rails in the middle U,
  homes (0, a, a), (b, 0, −a), (−b, −a, 0) with a = 25 mm, b = 20 mm: the rails clear each other and
  Σ m_n home_n = 0, so the masses at home do not move the CoM. M_tot = 2.885 kg.
* control authority: one mass from the centre of its travel to an end moves the system CoM by
  m (travel/2) / M_tot = 0.15 · 0.035 / 2.885 = 1.82 mm, the paper's figure; the host mass was chosen for it.
  (Reading the 1.82 mm as m · 70 mm / M_tot instead would need M_tot = 5.8 kg, above the 4 kg 3U limit of
  the CubeSat Design Specification rev. 13 in force when the paper was written.)
* host CoM 5 mm ahead of the box centre along roll (aerodynamically stable: the CoM leads the centre of
  pressure, which for a box is its centre) and slightly off the roll axis, (+0.5, −0.3) mm in (j, k): the
  steady mass bias of the paper's Fig. 9.
* magnetorquers of the COTS ~0.2 A·m² per-axis class.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shiftmass.kernels import sentman
from shiftmass.kernels.plugins import box_plant
from shiftmass.models import validation as check
from shiftmass.models.aero.gas import FlowTerms, SurfaceInteraction, flow_terms
from shiftmass.models.aero.panels import PanelBody, box
from shiftmass.models.control.mass_driver import MassDriver
from shiftmass.models.environment.constants import MU_EARTH
from shiftmass.models.environment.track import EnvironmentSamples
from shiftmass.models.mass import MassSystem, RigidHost, ShiftingMass
from shiftmass.simulation.plants import NO_DISTURBANCES, Disturbances, SpherePlant
from shiftmass.simulation.tracks import SplineTrack, relative_flow_eci, spline_track

CUBESAT_3U_SIZE = (0.34, 0.1, 0.1)
"""Edge lengths (m) along roll, pitch, yaw."""
HOST_MASS = 2.435
"""Host mass (kg), the budget of the module docstring."""
SHIFTING_MASS = 0.15
"""Each shifting mass (kg)."""
TRAVEL = 0.035
"""Half of the 70 mm useful travel (m): s ∈ [−TRAVEL, TRAVEL]."""
COM_OFFSET = (0.005, 0.0005, -0.0003)
"""Host CoM relative to the box centre (m, B0)."""
MAX_DIPOLE = 0.2
"""Magnetorquer dipole limit per axis (A·m²)."""
DEFAULT_INTERACTION = SurfaceInteraction(accommodation=0.9, wall_temperature=300.0)
"""Truth gas-surface interaction when none is given (σ_a = 0.9, T_w = 300 K, Koppenwallner, mass-weighted)."""


@dataclass(frozen=True)
class BoxPlant:
    """Box host (edge ``size`` m along i, j, k, centred at ``system.host.reference_point`` in B0) with sliding
    masses, Sentman panel aerodynamics, gravity gradient (``mu`` m³/s², 0 turns it off), magnetorquers
    (input dipole, A·m²) and the residual dipole and solar pressure of ``disturbances`` (whose gravity
    gradient switch the engine passes as ``mu``). ``omega_max`` (rad/s) bounds the valid envelope."""

    system: MassSystem
    size: tuple[float, float, float]
    omega_max: float = 1.0
    mu: float = MU_EARTH
    disturbances: Disturbances = NO_DISTURBANCES

    environment_channels = frozenset({"magnetic_field"})
    """Optional environment channels needed: the IGRF field for the magnetorquers."""
    derivative = staticmethod(box_plant.derivative)
    post_step = staticmethod(box_plant.post_step)
    record = staticmethod(box_plant.record)
    first_travel_index = 7
    output_variables = SpherePlant.output_variables
    n_masses = SpherePlant.n_masses

    def __post_init__(self):
        size = check.vector3("host.size", self.size)
        if not np.all(size > 0.0):
            raise ValueError(f"host.size = {size.tolist()}: edge lengths must be > 0 m")
        object.__setattr__(self, "size", tuple(float(edge) for edge in size))
        check.positive("omega_max", self.omega_max, "rad/s")
        if not self.mu >= 0.0:
            raise ValueError(f"mu = {self.mu!r}: must be ≥ 0 m³/s²")

    @property
    def centre(self) -> np.ndarray:
        """Geometric centre of the box in B0 (m)."""
        return np.asarray(self.system.host.reference_point, dtype=float)

    @property
    def body(self) -> PanelBody:
        """The faces in B0 (centroids measured from the host CoM)."""
        return box(self.size, self.centre)

    @property
    def face_areas(self) -> np.ndarray:
        """Areas (m²) of the faces normal to i, j, k."""
        lx, ly, lz = self.size
        return np.array([ly * lz, lx * lz, lx * ly])

    @property
    def reference_area(self) -> float:
        """A_ref (m²): the face normal to roll, which faces the flow at the target attitude."""
        return float(self.face_areas[0])

    def parameters(self) -> tuple:
        I0, M0, m, axis, home, In = self.system.kernel_arrays()
        n = self.n_masses
        masses = self.system.masses
        body = self.body
        return (I0, M0, m, axis, home, In, float(self.mu),
                np.array([mass.s_min for mass in masses], dtype=float),
                np.array([mass.s_max for mass in masses], dtype=float), float(self.omega_max),
                np.zeros((3, n, 3)), np.zeros((2, n, 3)), np.zeros(3), np.zeros(3), np.zeros((3, 3)),
                np.zeros((3, 3)), np.ascontiguousarray(body.normals), np.ascontiguousarray(body.areas),
                np.ascontiguousarray(body.centroids), np.array(self.disturbances.residual_dipole), self.centre.copy())

    def initial_state(self, q_ib: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """State with the masses at rest at their home positions."""
        return np.concatenate([np.asarray(q_ib, float), np.asarray(omega, float), np.zeros(2 * self.n_masses)])

    def input_size(self) -> int:
        """Length of u = [s̈ (N), m (3)] and of the controller command [s_ref (N), m (3)]."""
        return self.n_masses + 3

    def truth_values(self, samples: EnvironmentSamples, interaction: SurfaceInteraction = DEFAULT_INTERACTION,
                     drag_coefficient=None) -> np.ndarray:
        """Truth channels (n, 14 + 3K) on the grid, layout of ``kernels/plugins/box_plant.py``.

        Sentman inputs from the true atmosphere and the ``interaction`` (Eqs. 23–28); mixture terms whose
        mass fraction is zero all along the grid are left out. With ``drag_coefficient`` (scalar or one
        value per sample) the dynamic pressure is scaled so that the end-on drag, flow along +i referenced
        to :attr:`reference_area`, equals it (the attitude dependence of the panel model is kept).
        """
        v_rel = relative_flow_eci(samples)
        speed = np.linalg.norm(v_rel, axis=1)
        terms = flow_terms(speed, samples.temperature, samples.number_density, interaction)
        weights = np.broadcast_to(terms.weights, terms.speed_ratios.shape)
        keep = np.any(weights > 0.0, axis=0)
        ratios, vr, weights = terms.speed_ratios[:, keep], terms.vr_ratios[:, keep], weights[:, keep]
        pressure = 0.5 * samples.density * speed**2
        if drag_coefficient is not None:
            target = np.broadcast_to(np.asarray(drag_coefficient, dtype=float), speed.shape)
            pressure = pressure * target / self.end_on_drag_coefficient(FlowTerms(ratios, vr, weights))
        solar = self.disturbances.channels_eci(samples)[:, 6:]  # p☉ (zero when solar pressure is off), margin
        return np.hstack([v_rel, pressure[:, None], samples.r_eci, samples.b_eci, solar, ratios, vr, weights])

    def truth_track(self, samples: EnvironmentSamples, interaction: SurfaceInteraction = DEFAULT_INTERACTION,
                    drag_coefficient=None) -> SplineTrack:
        """The truth channels splined on the environment grid (see :meth:`truth_values`)."""
        return spline_track(samples.t_s, self.truth_values(samples, interaction, drag_coefficient))

    def end_on_drag_coefficient(self, terms: FlowTerms) -> np.ndarray:
        """Sentman C_D (A_ref = :attr:`reference_area`) with the flow along +i, per sample of ``terms`` (n, K)."""
        body = self.body
        force, torque = np.zeros(3), np.zeros(3)
        flow = np.array([1.0, 0.0, 0.0])
        cd = np.empty(terms.speed_ratios.shape[0])
        for k in range(cd.shape[0]):
            sentman.panel_force_torque(flow, body.normals, body.areas, body.centroids, np.zeros(3), 1.0,
                                       terms.speed_ratios[k], terms.vr_ratios[k], terms.weights[k], force, torque)
            cd[k] = -force[0] / self.reference_area
        return cd


def shift_mass_sat_system(com_offset=COM_OFFSET, host_mass: float = HOST_MASS, mass: float = SHIFTING_MASS,
                          travel: float = TRAVEL) -> MassSystem:
    """Mass model of the Shift-Mass Sat (module docstring): host CoM at ``com_offset`` (m) from the box centre,
    ``host_mass`` (kg), three orthogonal masses of ``mass`` (kg) with travel ±``travel`` (m)."""
    host_mass = check.positive("host_mass", host_mass, "kg")
    lx, ly, lz = CUBESAT_3U_SIZE
    inertia = host_mass / 12.0 * np.diag([ly**2 + lz**2, lx**2 + lz**2, lx**2 + ly**2])
    host = RigidHost(host_mass, inertia, -check.vector3("com_offset", com_offset))
    a, b = 0.025, 0.020
    rails = (("roll", (1.0, 0.0, 0.0), (0.0, a, a)), ("pitch", (0.0, 1.0, 0.0), (b, 0.0, -a)),
             ("yaw", (0.0, 0.0, 1.0), (-b, -a, 0.0)))
    return MassSystem(host, [ShiftingMass(mass, np.array(axis), np.array(home), -travel, travel, name=name)
                             for name, axis, home in rails])


def shift_mass_sat(com_offset=COM_OFFSET, host_mass: float = HOST_MASS, mass: float = SHIFTING_MASS,
                   travel: float = TRAVEL, omega_max: float = 1.0, mu: float = MU_EARTH) -> BoxPlant:
    """The paper's 3U "Shift-Mass Sat" as a :class:`BoxPlant` (arguments as :func:`shift_mass_sat_system`)."""
    return BoxPlant(shift_mass_sat_system(com_offset, host_mass, mass, travel), CUBESAT_3U_SIZE, omega_max, mu)


def control_authority(system: MassSystem) -> np.ndarray:
    """CoM displacement (m) of each mass moved from the centre of its travel to an end:
    m (s_max − s_min) / 2 / M_tot."""
    return np.array([m.mass * 0.5 * (m.s_max - m.s_min) for m in system.masses]) / system.total_mass


def shift_mass_sat_driver(system: MassSystem) -> MassDriver:
    """Mass driver for the CubeSat: 0.05 Hz critically damped servo, 2 mm/s and 0.2 mm/s² limits (a 70 mm
    stroke in ~40 s, far faster than the ~1000 s attitude loop, while the reaction torque of an accelerating
    mass, ~m a × 25 mm ≈ 1e-6 N·m, stays below the magnetorquers' authority)."""
    return MassDriver(system, natural_frequency=2.0 * np.pi * 0.05, damping=1.0, max_accel=2e-4, max_speed=2e-3)
