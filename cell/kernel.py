"""The one run loop: K rigs in one plant, their carriers, the air forces, the logs, the run.

``run_rigs`` wires what every lift needs (each carrier's desired state and feed-forward, the
strips' zero desired bending state, one ``PneumaticGripper`` evaluating the air forces of all K
grippers with one set of array operations per step, the state log at the sample rate and, with
``sensor_rig``, the Nano17 on that rig), builds the diagram, puts each carrier at its start,
arms the divergence monitor and runs to the end of the schedule, checking for drops every
``CHECK_PERIOD_S`` if asked. K = 1 is a single lift (``cell.lift_sim``, ``cell.cell_sim``);
K > 1 is the batch (``cell.lift_batch``): SAP then solves the K copies as one problem, so each
copy agrees with its separate run to the solver's tolerance, not bit for bit.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from typing import cast

import numpy as np
from numpy.typing import NDArray
from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import MultibodyConstraintId, RevoluteJoint
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Context, DiagramBuilder, EventStatus
from pydrake.systems.primitives import (
    ConstantVectorSource,
    TrajectorySource,
    VectorLogSink,
    ZeroOrderHold,
)
from pydrake.trajectories import PiecewisePolynomial

from dexlift.cell.breakaway import FRICTION_CHECK_PERIOD_S, LyingFriction
from dexlift.cell.carriers import CarrierMotion
from dexlift.cell.ft_sensor import Nano17Sensor
from dexlift.cell.grip_log import GripLogger
from dexlift.cell.grip_stiction import GripStiction
from dexlift.cell.judge import held_now
from dexlift.cell.parking import LostStripParking
from dexlift.cell.pneumatic import PneumaticConstants, PneumaticGripper
from dexlift.cell.rig import COVERING_STIFFNESS_N_PER_M, Rig
from dexlift.cell.samples import SimulationDivergedError
from dexlift.cell.scenario_settings import SimulationSettings
from dexlift.cell.schedule import TcpSchedule
from dexlift.cell.strip import Strip
from dexlift.planning.methods import Method

FloatArray = NDArray[np.float64]

CHECK_PERIOD_S = 0.25
"""How often a run that stops when dropped checks whether its strips are still held (s)."""
DIVERGENCE_SPEED_M_PER_S = 50.0
"""A blow-up: a translational generalized velocity beyond this (m/s), a robot or carrier joint
rate beyond this (rad/s), or a strip joint rate beyond it divided by the strip's shortest link
(rad/s: the speed that rate gives that link's far end). A 10 mm link snapping onto the grid
turns at up to about 100 rad/s (1 m/s at its tip), which is physical, not a blow-up."""
RELEASE_DELAY_S = 0.5
"""With a pressure release, the time the strip settles at the end pose at the set pressure
before the pressure starts to fall (s)."""


@dataclass(frozen=True)
class AirSupply:
    """What the air forces need beyond the rigs.

    Attributes:
        pressure_kpa: gauge supply pressure (kPa).
        seeds: each rig's vibration seed.
        constants: the air-force constants (``cell.pneumatic``).
        release_tau_s: if given, the supply pressure decays with this time constant (s) from
            ``release_delay_s`` into the hold on (the pressure study's static-hold search).
        release_delay_s: how long into the hold the release begins (s).
        force_output: ``"generalized"`` (the strips' J^T F and one spatial force per gripper:
            the fast path) or ``"spatial"`` (one ExternallyAppliedSpatialForce per link: the
            reference form). Same physics.
    """

    pressure_kpa: float
    seeds: Sequence[int]
    constants: PneumaticConstants
    release_tau_s: float | None = None
    release_delay_s: float = RELEASE_DELAY_S
    force_output: str = "generalized"


@dataclass
class KernelRun:
    """A finished run: its context, logs and air system; ``t_parked_s`` per rig, when a lost
    strip was parked (None: never; ``RunRequest.park_lost``)."""

    root: Context
    plant: MultibodyPlant
    air: PneumaticGripper
    state_log: VectorLogSink
    wrench_log: VectorLogSink | None
    period_s: float
    t_stopped_s: float | None
    X_GTc: RigidTransform
    grip_log: GripLogger | None = None
    lying: LyingFriction | None = None
    """The lying parts' static/kinetic friction and its switches (None: one coefficient)."""
    t_parked_s: tuple[float | None, ...] = ()
    grip: GripStiction | None = None
    """The strips' grip ties and their events (None: no grip stiction)."""


def classic_tcp_in_gripper(plant: MultibodyPlant, rig: Rig) -> RigidTransform:
    """X_GTc: the classic TCP (face centre; z out of the face, x towards A) in the gripper body
    frame (after Finalize)."""
    ctx = plant.CreateDefaultContext()
    return plant.CalcRelativeTransform(ctx, rig.gripper_body.body_frame(),
                                       rig.tcp_frame(plant, "classic"))


def divergence_limits(plant: MultibodyPlant, strip: Strip) -> FloatArray:
    """Per generalized velocity, the magnitude that counts as a blow-up (``DIVERGENCE_SPEED``)."""
    limits = np.full(plant.num_velocities(), DIVERGENCE_SPEED_M_PER_S)
    rate = DIVERGENCE_SPEED_M_PER_S / float(np.min(strip.lengths_m))
    limits[strip.planar_joint.velocity_start() + 2] = rate
    for index in plant.GetJointIndices(strip.model_instance):
        joint = plant.get_joint(index)
        if isinstance(joint, RevoluteJoint):
            limits[joint.velocity_start()] = rate
    return limits


def divergence_monitor(plant: MultibodyPlant, v_limits: FloatArray) -> Callable:
    """A simulator monitor that raises SimulationDivergedError on a non-finite state or a
    velocity beyond ``v_limits`` (checked every 10th call)."""
    counter = [0]
    nq = plant.num_positions()

    def monitor(root_context: Context) -> EventStatus:
        counter[0] += 1
        if counter[0] % 10:
            return EventStatus.DidNothing()
        x = plant.GetMyContextFromRoot(root_context).get_discrete_state(0).value()
        if not np.all(np.isfinite(x)) or np.any(np.abs(x[nq:]) > v_limits):
            raise SimulationDivergedError(
                f"diverged at t = {root_context.get_time():.4f} s (non-finite state, or a "
                f"velocity beyond its limit: {DIVERGENCE_SPEED_M_PER_S:g} m/s, or that over the "
                f"strip's shortest link for its joint rates)")
        return EventStatus.DidNothing()

    return monitor


def run_checking_drops(simulator: Simulator, schedule: TcpSchedule,
                       held: Callable[[], list[bool]] | None,
                       progress: Callable[[float, float], None] | None = None,
                       lying: LyingFriction | None = None,
                       after_check: Callable[[], bool] | None = None,
                       grip: GripStiction | None = None) -> float | None:
    """Advances an initialised simulator to the schedule's end. With ``held`` (whether each
    strip is held now), it checks every ``CHECK_PERIOD_S`` and stops once every strip is
    lost: not held after having been held, or not held once the lift has begun. Returns that
    check's time, or None if the run went to the end. ``progress(t_s, t_end_s)`` is called
    after every ``CHECK_PERIOD_S`` of simulated time (the run is the same in one advance or
    in many: the plant's steps and the samples do not depend on where it pauses). With
    ``lying`` (started), its ``update`` runs every ``FRICTION_CHECK_PERIOD_S``, at the same
    times whether or not the run checks for drops. ``after_check()``, if given, replaces
    ``held`` as the stop rule: called every ``CHECK_PERIOD_S``, the run stops when it returns
    True (``run_rigs`` parks a batch's lost strips there and stops once all are parked).
    With ``grip`` (started), its ``update`` runs every ``FRICTION_CHECK_PERIOD_S`` too.

    Raises:
        SimulationDivergedError: the monitor saw a blow-up, or the contact solver failed.
    """
    root = simulator.get_context()
    try:
        if (held is None and progress is None and lying is None and after_check is None
                and grip is None):
            simulator.AdvanceTo(schedule.t_end_s)
            return None
        return _advance_in_checks(simulator, schedule, held, progress, lying, after_check, grip)
    except RuntimeError as err:
        if isinstance(err, SimulationDivergedError):
            raise
        raise SimulationDivergedError(f"simulation failed at t = {root.get_time():.4f} s: {err}") \
            from err


def _advance_in_checks(simulator: Simulator, schedule: TcpSchedule,
                       held: Callable[[], list[bool]] | None,
                       progress: Callable[[float, float], None] | None,
                       lying: LyingFriction | None,
                       after_check: Callable[[], bool] | None = None,
                       grip: GripStiction | None = None) -> float | None:
    held_once: NDArray[np.bool_] | None = None
    lost: NDArray[np.bool_] | None = None
    root = simulator.get_context()
    fine = lying is not None or grip is not None
    dt = FRICTION_CHECK_PERIOD_S if fine else CHECK_PERIOD_S
    per_check = round(CHECK_PERIOD_S / dt)
    t, n = 0.0, 0
    while t < schedule.t_end_s - 1e-9:
        n += 1
        t = min(n * dt, schedule.t_end_s)  # n dt, not a running sum: the checks stay on 0.25 k
        simulator.AdvanceTo(t)
        if lying is not None:
            lying.update(root)
        if grip is not None:
            grip.update(root)
        if fine and n % per_check and t < schedule.t_end_s - 1e-9:
            continue
        if progress is not None:
            progress(t, schedule.t_end_s)
        if after_check is not None:
            if after_check():
                return t
            continue
        if held is None:
            continue
        now = np.asarray(held(), dtype=bool)
        if held_once is None or lost is None:
            held_once, lost = np.zeros_like(now), np.zeros_like(now)
        lost |= ~now & (held_once | (t > schedule.t_lift_start_s))
        held_once |= now & ~lost
        if lost.all():
            return t
    return None


def _connect_carriers(builder: DiagramBuilder, plant: MultibodyPlant, rigs: Sequence[Rig],
                      motions: Sequence[CarrierMotion]) -> None:
    for rig, motion in zip(rigs, motions, strict=True):
        src = builder.AddSystem(TrajectorySource(motion.q_desired, output_derivative_order=1))
        builder.Connect(src.get_output_port(),
                        plant.get_desired_state_input_port(rig.carrier.model_instance))
        ff = builder.AddSystem(ConstantVectorSource(motion.feedforward))
        builder.Connect(ff.get_output_port(),
                        plant.get_actuation_input_port(rig.carrier.model_instance))
        zeros = builder.AddSystem(ConstantVectorSource(np.zeros(2 * rig.strip.num_actuators)))
        builder.Connect(zeros.get_output_port(),
                        plant.get_desired_state_input_port(rig.strip.model_instance))


def _add_air(builder: DiagramBuilder, plant: MultibodyPlant, scene_graph: SceneGraph,
             rigs: Sequence[Rig], *, material_porous: bool, method: Method, supply: AirSupply,
             schedule: TcpSchedule, X_GTc: RigidTransform) -> PneumaticGripper:
    release = None if supply.release_tau_s is None else (
        schedule.t_lift_end_s + supply.release_delay_s, float(supply.release_tau_s))
    air = PneumaticGripper(
        strip=[rig.strip for rig in rigs], gripper_body=[rig.gripper_body for rig in rigs],
        X_GTc=X_GTc, pressure_kpa=supply.pressure_kpa, porous=material_porous,
        redirect=method.redirects_outflow, t_air_on_s=schedule.t_air_on_s,
        duration_s=schedule.t_end_s, seed=list(supply.seeds), constants=supply.constants,
        plant=plant, release=release)
    builder.AddSystem(air)
    builder.Connect(plant.get_state_output_port(), air.plant_state)
    builder.Connect(scene_graph.get_query_output_port(), air.geometry_query)
    if supply.force_output == "spatial":
        builder.Connect(air.forces, plant.get_applied_spatial_force_input_port())
    else:
        builder.Connect(air.generalized_forces, plant.get_applied_generalized_force_input_port())
        builder.Connect(air.gripper_force, plant.get_applied_spatial_force_input_port())
    return air


def _add_logs(builder: DiagramBuilder, plant: MultibodyPlant, period_s: float,
              sensor: Nano17Sensor | None) -> tuple[VectorLogSink, VectorLogSink | None]:
    log_f = None
    if sensor is not None:
        builder.AddSystem(sensor)
        builder.Connect(plant.get_reaction_forces_output_port(), sensor.reaction_forces)
        log_f = VectorLogSink(8, period_s)
        builder.AddSystem(log_f)
        builder.Connect(sensor.wrench, log_f.get_input_port())
    nx = plant.num_multibody_states()
    zoh = builder.AddSystem(ZeroOrderHold(period_s, nx))
    builder.Connect(plant.get_state_output_port(), zoh.get_input_port())
    log_x = VectorLogSink(nx, period_s)
    builder.AddSystem(log_x)
    builder.Connect(zoh.get_output_port(), log_x.get_input_port())
    return log_x, log_f


def _set_carrier_start(plant: MultibodyPlant, context: Context, rig: Rig,
                       q_des: PiecewisePolynomial) -> None:
    """Puts the carrier at its desired start (actuator order) with the positions it maps to."""
    q0 = np.asarray(q_des.value(0.0)).ravel()
    q = plant.GetPositions(context).copy()
    for k, index in enumerate(plant.GetJointActuatorIndices(rig.carrier.model_instance)):
        q[plant.get_joint_actuator(index).joint().position_start()] = q0[k]
    plant.SetPositions(context, q)


@dataclass(frozen=True)
class RunRequest:
    """What ``run_rigs`` runs: the rigs' shared material and method, the air, the sampling."""

    material_porous: bool
    method: Method
    supply: AirSupply
    sample_rate_hz: float
    stop_when_dropped: bool = False
    sensor_rig: int | None = None
    """Index of the rig whose Nano17 is simulated (None: no sensor)."""
    progress: Callable[[float, float], None] | None = None
    """Called with (t_s, t_end_s) as the run advances (``run_checking_drops``)."""
    log_grip: bool = False
    """Also log the sensor rig's grip forces (``cell.grip_log``)."""
    static_friction_ratio: float = 1.0
    """mu_s / mu_k of the strips on their coverings (1: one coefficient; ``cell.breakaway``)."""
    breakaway_speed_m_per_s: float = SimulationSettings.breakaway_speed_m_per_s
    """The lying part's breakaway speed (``cell.breakaway``; the scenario's default)."""
    park_lost: bool = False
    """With ``stop_when_dropped`` and more than one rig: park each strip once it is lost after
    the lift began (``park_strip``), so the rest of the batch runs without it."""


def run_rigs(builder: DiagramBuilder, plant: MultibodyPlant, scene_graph: SceneGraph,
             rigs: Sequence[Rig], motions: Sequence[CarrierMotion],
             request: RunRequest) -> KernelRun:
    """Wires, builds and runs K rigs (module docstring). The motions must share their stage
    boundaries (copies of one timed path do).

    Raises:
        ValueError: motions of different timing.
        SimulationDivergedError: non-finite or exploding state, or the contact solver failed.
    """
    schedule = motions[0].schedule
    if not all(m.schedule.same_timing(schedule) for m in motions[1:]):
        raise ValueError("the paths of a batch must have the same timing")
    X_GTc = classic_tcp_in_gripper(plant, rigs[0])
    _connect_carriers(builder, plant, rigs, motions)
    air = _add_air(builder, plant, scene_graph, rigs, material_porous=request.material_porous,
                   method=request.method, supply=request.supply, schedule=schedule, X_GTc=X_GTc)
    period = 1.0 / request.sample_rate_hz
    # The sensor reports the tared wrench unquantised: ``cell.samples.sensor_table``
    # compensates the payload and then quantises all samples at once.
    sensor = None if request.sensor_rig is None else Nano17Sensor(
        plant=plant, t_tare_s=max(schedule.t_air_on_s - period, 0.0),
        rate_hz=request.sample_rate_hz, quantised=False)
    log_x, log_f = _add_logs(builder, plant, period, sensor)
    grip = None
    if request.log_grip and request.sensor_rig is not None:
        rig = rigs[request.sensor_rig]
        grip = GripLogger(plant=plant, gripper_body=rig.gripper_body,
                          strip_bodies=rig.strip.bodies, X_GTc=X_GTc, period_s=period)
        builder.AddSystem(grip)
        builder.Connect(plant.get_contact_results_output_port(), grip.contact_results)
        builder.Connect(plant.get_body_poses_output_port(), grip.body_poses)
    simulator = Simulator(builder.Build())
    root = simulator.get_mutable_context()
    pc = plant.GetMyMutableContextFromRoot(root)
    for rig, motion in zip(rigs, motions, strict=True):
        _set_carrier_start(plant, pc, rig, motion.q_desired)
    # each strip's joints get the strip's rate limit; every other velocity the common one
    limits = np.max([divergence_limits(plant, rig.strip) for rig in rigs], axis=0)
    simulator.set_monitor(divergence_monitor(plant, limits))
    lying = None
    if request.static_friction_ratio != 1.0:
        lying = LyingFriction.for_rigs(
            plant, scene_graph, strips=[rig.strip for rig in rigs],
            table_bodies=[rig.table_body for rig in rigs],
            static_ratio=request.static_friction_ratio,
            breakaway_speed_m_per_s=request.breakaway_speed_m_per_s,
            stiffness_N_per_m=COVERING_STIFFNESS_N_PER_M)
        lying.start(root)
    ties = None
    if all(rig.grip_tie is not None for rig in rigs):
        ties = GripStiction.for_rigs(plant, strips=[rig.strip for rig in rigs],
                                     gripper_bodies=[rig.gripper_body for rig in rigs],
                                     tie_ids=[cast(MultibodyConstraintId, rig.grip_tie)
                                              for rig in rigs], X_GTc=X_GTc)
        ties.start(root)
        if grip is not None and request.sensor_rig is not None:
            grip.tie_force = partial(ties.tied_force_along_face_N, pc, request.sensor_rig)
    elif any(rig.grip_tie is not None for rig in rigs):
        raise ValueError("either every rig of a run has a grip tie or none has")
    simulator.Initialize()
    radius = request.supply.constants.face_radius_m
    parking = None
    if request.park_lost and request.stop_when_dropped and len(rigs) > 1:
        parking = LostStripParking(plant=plant, root=root, rigs=rigs, log=log_x,
                                   schedule=schedule, X_GTc=X_GTc, period_s=period,
                                   radius_m=radius, lying=lying, grip=ties)
    t_stopped = run_checking_drops(simulator, schedule, (lambda: [
        held_now(plant, pc, strip=rig.strip, gripper_body=rig.gripper_body, X_GTc=X_GTc,
                 radius_m=radius) for rig in rigs]) if request.stop_when_dropped and parking is None
        else None, request.progress, lying, None if parking is None else parking.check, ties)
    return KernelRun(root=root, plant=plant, air=air, state_log=log_x, wrench_log=log_f,
                     period_s=period, t_stopped_s=t_stopped, X_GTc=X_GTc, grip_log=grip,
                     lying=lying,
                     t_parked_s=() if parking is None else tuple(parking.t_parked_s), grip=ties)
