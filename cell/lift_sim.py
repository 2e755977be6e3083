"""The planar lift: the scenario's strip on a table, the gripper on a kinematic planar carrier.

``simulate_lift`` builds one rig (``cell.rig.build_table_rigs``: table, strip, planar carrier,
Nano17, gripper) in a plant configured by the scenario's ``plant_config``, runs it with the
kernel (``cell.kernel.run_rigs``) and returns its ``LiftResult`` (``cell.lift_result``). The
method (``planning.methods``) picks the path (T1/T2, default: the method's ``lift_path`` for
the material at the scenario's placement), the TCP and the gripper; the scenario's
``simulation`` settings give the links, the sample rate and the grasp and hold stages, its
``planning.max_tcp_speed_m_per_s`` the carrier's speed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from pydrake.systems.framework import DiagramBuilder

from dexlift.cell.breakaway import first_breakaway_s
from dexlift.cell.carriers import PlanarCarrier
from dexlift.cell.flutter import run_flutter_margin
from dexlift.cell.ft_sensor import Nano17Spec
from dexlift.cell.grip_stiction import first_grip_breakaway_s
from dexlift.cell.kernel import RELEASE_DELAY_S, AirSupply, RunRequest, run_rigs
from dexlift.cell.lift_paths import cell_lift_path
from dexlift.cell.lift_result import LiftResult, lift_result
from dexlift.cell.pneumatic import PneumaticConstants
from dexlift.cell.rig import build_table_rigs, placement_X_WS
from dexlift.cell.scenario import Scenario
from dexlift.cell.schedule import StageTimes
from dexlift.planning.materials import Material
from dexlift.planning.methods import Method
from dexlift.planning.methods import method as method_of
from dexlift.planning.paths import LiftPath


@dataclass(frozen=True)
class LiftOptions:
    """How a single lift is run and read (defaults: to the end, as the sensor reads it).

    Attributes:
        stop_when_dropped: end the run at the first check (every 0.25 s) after a drop (for
            pressure searches); ``summary["t_stopped_s"]`` is then that check's time.
        sensor_spec: the sensor's resolution and ranges (default SI-25-0.25).
        release_tau_s: if given, the supply pressure decays with this time constant (s) from
            ``release_delay_s`` into the hold on: ``supply_kpa`` shows at which pressure the
            hold is lost.
        release_delay_s: with ``release_tau_s``, how long into the hold the release begins (s).
        visuals: False builds the plant without visual geometry (faster; for runs nobody sees).
        force_output: the air forces' path into the plant (``cell.kernel.AirSupply``).
        progress: called with (t_s, t_end_s) as the simulation advances (a progress bar).
        log_grip: also log the grip's contact forces (samples' grip_normal_N and
            grip_tangential_N, ``cell.grip_log``).
    """

    stop_when_dropped: bool = False
    sensor_spec: Nano17Spec | None = None
    release_tau_s: float | None = None
    release_delay_s: float = RELEASE_DELAY_S
    visuals: bool = True
    force_output: str = "generalized"
    progress: Callable[[float, float], None] | None = None
    log_grip: bool = False


def method_path(scenario: Scenario, material: Material, method: Method) -> LiftPath:
    """The method's path (T1 or T2) for the material at the scenario's strip placement, as the
    cell executes it (``cell.lift_paths.cell_lift_path``: T1 turns at the robot wrist's swept
    radius): the same path on the planar carrier and on the robot."""
    return cell_lift_path(scenario=scenario, material=material, method=method.trajectory)


def simulate_lift(*, material: Material, method: str, pressure_kpa: float,
                  scenario: Scenario | None = None, seed: int | None = None,
                  path: LiftPath | None = None, carrier: PlanarCarrier | None = None,
                  constants: PneumaticConstants | None = None,
                  options: LiftOptions | None = None) -> LiftResult:
    """Simulates grasp, lift and hold on the planar carrier; returns the samples and summary.

    Args:
        material: the strip's material.
        method: ``"A"`` ... ``"D"`` (trajectory T1/T2 with gripper G1/G2).
        pressure_kpa: gauge supply pressure (kPa).
        scenario: the placement, plant config, simulation settings and TCP speed (default
            ``Scenario()``); its gripper, material and robot are not used.
        seed: seed of the outflow vibration (default the scenario's; same seed, same rows).
        path: a custom TCP path in S (its ``tcp`` picks the gripper frame); default the
            method's (``method_path``).
        carrier: default a ``PlanarCarrier`` at the scenario's TCP speed.
        constants: the air-force constants (default the calibrated ones).
        options: ``LiftOptions``.

    Raises:
        InputError: an unknown method.
        SimulationDivergedError: non-finite or exploding state, or the contact solver failed.
    """
    m = method_of(method)
    sc = scenario or Scenario()
    sim = sc.simulation
    opts = options or LiftOptions()
    constants = constants or sc.air()
    carrier = carrier or PlanarCarrier(tcp_speed_m_per_s=sc.planning.max_tcp_speed_m_per_s)
    path = path or method_path(sc, material, m)
    seed = sc.random_seed if seed is None else seed

    builder = DiagramBuilder()
    plant, scene_graph, (rig,) = build_table_rigs(
        builder, plant_config=sc.plant_config, material=material,
        X_WS=placement_X_WS(sc.strip_placement()), num_links=sim.num_links,
        gripper_name=m.gripper, carriers=[carrier], visuals=opts.visuals,
        grip_stiction=sim.grip_stiction, fine_link_m=sim.fine_link_m)
    tcp_frame = rig.tcp_frame(plant, path.tcp)
    X_FT = plant.CalcRelativeTransform(plant.CreateDefaultContext(), rig.carrier.flange,
                                       tcp_frame)
    motion = carrier.motion(plant, rig.carrier, path=path, X_FT=X_FT,
                            stages=StageTimes(grasp_s=sim.grasp_s, hold_s=sim.hold_s))
    supply = AirSupply(pressure_kpa=pressure_kpa, seeds=[seed], constants=constants,
                       release_tau_s=opts.release_tau_s, release_delay_s=opts.release_delay_s,
                       force_output=opts.force_output)
    run = run_rigs(builder, plant, scene_graph, [rig], [motion], RunRequest(
        material_porous=material.porous, method=m, supply=supply,
        sample_rate_hz=sim.sensor_rate_hz, stop_when_dropped=opts.stop_when_dropped,
        sensor_rig=0, progress=opts.progress, log_grip=opts.log_grip,
        static_friction_ratio=sim.static_friction_ratio,
        breakaway_speed_m_per_s=sim.breakaway_speed_m_per_s))
    meta = {"material": material.label, "method": method, "pressure_kpa": pressure_kpa,
            "seed": seed, "num_links": sim.num_links, "time_step_s": sc.plant_config.time_step,
            "flow_scale": constants.flow_scale,
            "rim_opening_weight": constants.rim_opening_weight,
            "static_friction_ratio": sim.static_friction_ratio,
            "t_breakaway_s": first_breakaway_s(run.lying),
            "t_grip_breakaway_s": first_grip_breakaway_s(run.grip),
            "flutter_margin": run_flutter_margin(
                material=material, pressure_kpa=pressure_kpa,
                redirects_outflow=m.redirects_outflow, overhang_m=sc.edge_offset_m,
                constants=constants), "tcp": path.tcp,
            "gripper": m.gripper,
            "trajectory": m.trajectory, "carrier": carrier.kind}
    return lift_result(run, rig, motion.schedule, tcp_frame=tcp_frame,
                       radius_m=constants.face_radius_m, spec=opts.sensor_spec,
                       compensate_payload=sim.compensate_payload, meta=meta)
