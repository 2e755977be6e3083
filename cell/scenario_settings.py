"""The scenario's settings groups and their accepted ranges (``cell.scenario`` composes them).

``Placement`` (the strip on the covering), ``PlanningSettings`` and ``SimulationSettings``, the
default plant configuration, and the ranges every scenario and command-line value is checked
against (``cell.scenario.validate``, ``cell.cli.common.RANGES``).
"""

import dataclasses as dc
import os

from pydrake.multibody.plant import MultibodyPlantConfig

from dexlift.cell.strip import DEFAULT_FINE_LENGTH_M, DEFAULT_FINE_LINK_M
from dexlift.planning.errors import InputError
from dexlift.planning.geometry import RATED_SUPPLY_PRESSURE_KPA


@dc.dataclass
class Placement:
    """The strip's placement on the covering: its free end and its direction (see S).

    Attributes:
        x_m, y_m: the free end's position in the world (m).
        yaw_deg: rotation of the strip frame S about world z (deg); -90 lays it along -y.
    """

    x_m: float = 0.50
    y_m: float = -0.30
    yaw_deg: float = -90.0


@dc.dataclass
class PlanningSettings:
    """Joint-space planning (KinematicTrajectoryOptimization) settings.

    Attributes:
        step_m: waypoint spacing of the lift path (m).
        max_tcp_speed_m_per_s: the TCP's speed limit (m/s); slow for the quasi-static model.
        duration_s: the motion's duration (s); 0 = the shortest one under the limits.
        num_control_points: B-spline control points of the joint trajectory.
        min_distance_m: least distance of the robot and tool to the table and to itself (m).
        position_tolerance_m: TCP position error allowed at every waypoint (m).
        orientation_tolerance_deg: TCP orientation error allowed at every waypoint (deg).
    """

    step_m: float = 0.001
    max_tcp_speed_m_per_s: float = 0.05
    duration_s: float = 0.0
    num_control_points: int = 24
    min_distance_m: float = 0.003
    position_tolerance_m: float = 0.001
    orientation_tolerance_deg: float = 0.5


@dc.dataclass
class SimulationSettings:
    """Lift simulation settings.

    Attributes:
        num_links: links of the discretised strip.
        pressure_kpa: the gripper's supply pressure (kPa, gauge).
        sensor_rate_hz: the Nano17's sampling rate (Hz).
        grasp_s: duration of the grasp stage (s).
        hold_s: duration of the hold stage (s).
        compensate_payload: subtract from the Nano17's reading the change, since the tare, of
            the static reaction of the payload below the sensing weld (tool half + gripper) as
            the gripper turns (``ft_sensor.payload_wrench``).
        placement_noise_m: the standard deviation (m) of the seeded placement noise of the
            pressure study's trials, in x and y (``cell.study_trials.placement_noise``): an
            ESTIMATE, 2 mm (the paper: the strip "lies in a predetermined position"; no
            tolerance is given).
        placement_noise_yaw_deg: the same in yaw (deg; the cell's trials only), 0.5 deg.
        static_friction_ratio: r = mu_s / mu_k of the strip on the covering, mu_k being
            Table 1's k (``cell.breakaway``): 1 (the default) is one coefficient, as the paper
            gives; no static coefficient of these fabrics on the neoprene is published.
        breakaway_speed_m_per_s: the free end's speed along the covering above which the
            lying part counts as sliding (m/s; ``cell.breakaway``): an ESTIMATE, 2 mm/s.
        grip_stiction: the strip sticks on the gripper's grid below Coulomb's limit
            (``cell.grip_stiction``: a tangential tie that lets go at f N_c), instead of
            creeping along the face at the contact solver's regularised-friction speed (about
            0.2-1 mm/s at 2 ms); False is the model before it.
        fine_link_m: the length (m) of the strip's fine links over its gripped end (the last
            0.10 m, ``cell.strip.link_lengths``), 10 mm by default: its nodes, where contact
            is resolved, lie that far apart across the gripper's face and rim. A
            discretisation setting, not physics: with law 3 integrated over each link the
            thresholds do not depend on it to the 5 kPa step (docs/node_spacing; they did with
            law 3 sampled at the link centres); halving it needs 10 more links for the same
            coarse part (``num_links``).
    """

    num_links: int = 50
    pressure_kpa: float = 150.0
    sensor_rate_hz: float = 500.0
    grasp_s: float = 1.0
    hold_s: float = 2.0
    compensate_payload: bool = True
    placement_noise_m: float = 0.002
    placement_noise_yaw_deg: float = 0.5
    static_friction_ratio: float = 1.0
    breakaway_speed_m_per_s: float = 0.002
    grip_stiction: bool = True
    fine_link_m: float = DEFAULT_FINE_LINK_M


DISCRETE_CONTACT_APPROXIMATIONS = ("lagged", "similar", "sap", "tamsi")

PRESSURE_RANGE_KPA = (0.0, RATED_SUPPLY_PRESSURE_KPA)
"""Accepted supply pressures (kPa gauge): the gripper's rated range (models/gripper/README.md)."""
LINKS_RANGE = (2, 200)
"""Accepted strip link counts."""
HOLD_RANGE_S = (0.0, 60.0)
"""Accepted hold stages (s)."""
SEED_RANGE = (0, 2**32 - 1)
"""Accepted seeds (numpy's SeedSequence takes any non-negative integer; this keeps them in 32
bits)."""
MAX_TIME_STEP_S = 0.01
"""The coarsest plant step accepted (s): 5 x the 2 ms default, beyond which the strip's 10 mm
links snapping onto the grid are not resolved (docs/simulation.md, the time step)."""
MAX_PLAN_DURATION_S = 600.0
"""The longest lift motion a plan may be asked for (s)."""
LENGTH_RANGE_M = (0.1, 5.0)
STEP_RANGE_M = (1e-4, 0.05)
"""Accepted waypoint spacings of a lift path (m)."""

FINE_LINK_RANGE_M = (0.002, 0.02)
"""Accepted fine-link lengths over the gripped end (m): 2-20 mm (below 2 mm a 0.10 m fine part
is 50 links and more; above 20 mm the 50 mm face holds two nodes)."""

STATIC_FRICTION_RATIO_RANGE = (1.0, 1.9)
"""Accepted mu_s / mu_k. Under Drake's harmonic combination a covering coefficient pairs with the
strip's mu_strip = max(k, f) to r k only if r k < 2 mu_strip (``cell.strip.partner_mu``),
which every r < 2 satisfies (for Table 1's materials k > f, so r >= 2 has none); the range
stops at 1.9 (an upper bound, not a value from a measurement)."""
BREAKAWAY_SPEED_RANGE_M_PER_S = (1e-3, 0.02)
"""Accepted breakaway speeds (m/s): from 1 mm/s, so that even the re-stick speed (half of it)
lies above SAP's creep of a sticking strip (below 0.5 mm/s, ``tests/test_breakaway.py``), to
20 mm/s."""

FIELD_RANGES: dict[str, tuple[float, float, str]] = {
    "simulation.pressure_kpa": (*PRESSURE_RANGE_KPA, " kPa gauge (the gripper's rated supply)"),
    "simulation.num_links": (*LINKS_RANGE, ""),
    "simulation.hold_s": (*HOLD_RANGE_S, " s"),
    "simulation.grasp_s": (0.0, 60.0, " s"),
    "simulation.sensor_rate_hz": (10.0, 5000.0, " Hz"),
    "simulation.placement_noise_m": (0.0, 0.01, " m"),
    "simulation.placement_noise_yaw_deg": (0.0, 5.0, " deg"),
    "simulation.static_friction_ratio": (*STATIC_FRICTION_RATIO_RANGE,
                                         " (mu_s / mu_k of the strip on the covering)"),
    "simulation.breakaway_speed_m_per_s": (*BREAKAWAY_SPEED_RANGE_M_PER_S, " m/s"),
    "simulation.fine_link_m": (*FINE_LINK_RANGE_M, " m (the strip's links over its gripped end)"),
    "planning.step_m": (*STEP_RANGE_M, " m"),
    "planning.max_tcp_speed_m_per_s": (1e-3, 1.0, " m/s"),
    "planning.duration_s": (0.0, MAX_PLAN_DURATION_S, " s (0: the shortest under the limits)"),
    "planning.num_control_points": (6, 200, ""),
    "planning.min_distance_m": (0.0, 0.1, " m"),
    "planning.position_tolerance_m": (1e-6, 0.01, " m"),
    "planning.orientation_tolerance_deg": (1e-3, 10.0, " deg"),
}
"""Every numeric setting of the planning and simulation groups and its accepted range
(lo, hi, unit): ``cell.scenario.validate`` checks them all."""
"""Accepted strip lengths (m) when one is set (``strip_length_m`` > 0)."""


def default_plant_config() -> MultibodyPlantConfig:
    """The simulated plant's default configuration: a 2 ms discrete step, point contact, SAP
    with the ``lagged`` approximation (drake-notes), sampled output ports."""
    return MultibodyPlantConfig(time_step=0.002, contact_model="point",
                                discrete_contact_approximation="lagged",
                                use_sampled_output_ports=True)


AIR_KERNELS = ("compiled", "numpy")
"""How ``cell.pneumatic.PneumaticGripper`` computes a step's air forces: ``compiled``
(``cell.air_kernel``, numba; the default) or ``numpy`` (``AirField.step_reference``, the laws'
reference form). The same forces bit for bit (``tests/test_air_kernel.py``); ``numpy`` is for
checking and for measuring the kernel (``scripts/bench_air_kernel.py``)."""


def air_kernel_choice(kernel: str | None = None) -> str:
    """``kernel``, or if None the environment's ``DEXLIFT_AIR_KERNEL``, else ``compiled``
    (the command line checks the variable before it runs anything).

    Raises:
        InputError: not one of ``AIR_KERNELS`` (naming the argument or the variable).
    """
    choice = kernel if kernel is not None else os.environ.get("DEXLIFT_AIR_KERNEL", "compiled")
    if choice not in AIR_KERNELS:
        raise InputError("kernel" if kernel is not None else "DEXLIFT_AIR_KERNEL",
                         f"one of {', '.join(AIR_KERNELS)}", choice,
                         detail=None if kernel is not None else "an environment variable")
    return choice


MIN_COARSE_LINKS = 5
"""The fewest links over the strip outside its fine part that ``simulation.fine_link_m``
may leave (the study's 20-link strip has 10 at the default)."""


def validate_fine_links(num_links: int, fine_link_m: float) -> None:
    """A fine part finer than the default (``cell.strip.link_lengths``: the last
    DEFAULT_FINE_LENGTH_M in links of ``fine_link_m``) must leave at least
    ``MIN_COARSE_LINKS`` coarse links; otherwise link_lengths would cap it and put the rest of
    the strip into one long link, which is not the finer strip asked for. (At the default,
    strips of a few links, the fast tests' 10-12, keep link_lengths' capping, as before.)"""
    n_fine = round(DEFAULT_FINE_LENGTH_M / fine_link_m)
    if fine_link_m < DEFAULT_FINE_LINK_M and n_fine + MIN_COARSE_LINKS > num_links:
        # with MIN_COARSE_LINKS links or fewer no fine part below the default fits
        least = (min(DEFAULT_FINE_LINK_M, DEFAULT_FINE_LENGTH_M / (num_links - MIN_COARSE_LINKS))
                 if num_links > MIN_COARSE_LINKS else DEFAULT_FINE_LINK_M)
        raise InputError("scenario simulation.fine_link_m",
                         f"at least {least:.4g} m with num_links "
                         f"{num_links} (the {DEFAULT_FINE_LENGTH_M:g} m fine part and "
                         f"{MIN_COARSE_LINKS} coarse links), or more links", fine_link_m)
