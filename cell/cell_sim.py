"""The lift simulated in the cell: the robot follows its verified plan.

``simulate_cell_lift`` builds the scenario's cell with the method's gripper and the strip
(``cell.rig.build_cell_rig``: the same models the planner used), drives the robot along its
verified plan (``cell.robot_carrier.RobotCarrier``), runs it with the kernel and returns its
``LiftResult``. Every setting comes from the scenario: links, sample rate, grasp and hold
(``simulation``), the plant (``plant_config``), the placement, the seed (default).

The recording starts at the tare, right before the air is switched on, as in the paper (the
robot's first ``SETTLE_S``, while its PD settles at the grasp pose, are not part of it).
"""

from __future__ import annotations

import dataclasses
import math

from pydrake.systems.framework import DiagramBuilder

from dexlift.cell.breakaway import first_breakaway_s
from dexlift.cell.flutter import run_flutter_margin
from dexlift.cell.grip_stiction import first_grip_breakaway_s
from dexlift.cell.kernel import AirSupply, RunRequest, run_rigs
from dexlift.cell.lift_result import LiftResult, lift_result
from dexlift.cell.lift_sim import LiftOptions
from dexlift.cell.pneumatic import PneumaticConstants
from dexlift.cell.rig import build_cell_rig
from dexlift.cell.robot_carrier import RobotCarrier
from dexlift.cell.scenario import Scenario
from dexlift.cell.schedule import SETTLE_S, StageTimes
from dexlift.planning.errors import InputError
from dexlift.planning.joint_plan import JointPlan, PlanningError
from dexlift.planning.lift_plan import plan_and_verify
from dexlift.planning.materials import Material
from dexlift.planning.methods import Method
from dexlift.planning.methods import method as method_of
from dexlift.planning.paths import LiftPath


def method_scenario(scenario: Scenario, method: Method) -> Scenario:
    """The scenario with the method's gripper (A/C: G1, B/D: G2)."""
    return dataclasses.replace(scenario, gripper=method.gripper_version)


def verified_plan(*, scenario: Scenario, material: Material,
                  method: str) -> tuple[JointPlan, LiftPath]:
    """The verified (JointPlan, LiftPath) of method A-D's trajectory in the scenario's cell
    with the method's gripper.

    Raises:
        PlanningError: no verified plan (the message lists the verification's failures).
    """
    m = method_of(method)
    planned = plan_and_verify(scenario=method_scenario(scenario, m), material=material,
                              method=m.trajectory)
    if not planned.passed or planned.plan is None:
        raise PlanningError(f"no verified plan for {m.trajectory}: "
                            + "; ".join(planned.report.get("failures", [])), planned.report)
    return planned.plan, planned.path


def simulate_cell_lift(*, scenario: Scenario, material: Material, method: str,
                       pressure_kpa: float, seed: int | None = None,
                       plan: tuple[JointPlan, LiftPath] | None = None,
                       constants: PneumaticConstants | None = None,
                       options: LiftOptions | None = None) -> LiftResult:
    """Simulates method A-D in the scenario's cell with the robot following its plan.

    Args:
        scenario: the cell and every setting; its ``gripper`` is replaced by the method's.
        material: the strip's material.
        method: ``"A"`` ... ``"D"``.
        pressure_kpa: gauge supply pressure (kPa).
        seed: the vibration's seed (default the scenario's).
        plan: a verified (JointPlan, LiftPath) of the method's trajectory; default: planned now.
        constants: air-force constants (default: the calibrated ones).
        options: ``LiftOptions`` (``visuals`` and ``release_*`` do not apply).

    Raises:
        InputError: an unknown method or a bad pressure.
        PlanningError: no verified plan for the method's trajectory.
        SimulationDivergedError: the simulation blew up.
    """
    m = method_of(method)
    if not math.isfinite(pressure_kpa) or pressure_kpa < 0:
        raise InputError("pressure_kpa", "a finite number >= 0 (kPa, gauge)", pressure_kpa)
    sc = method_scenario(scenario, m)
    sim, opts = sc.simulation, options or LiftOptions()
    seed = sc.random_seed if seed is None else seed
    constants = constants or sc.air()
    joint_plan, path = plan or verified_plan(scenario=sc, material=material, method=method)
    carrier = RobotCarrier(plan=joint_plan, working_arm=sc.working_arm)

    builder = DiagramBuilder()
    cell, rig = build_cell_rig(builder, scenario=sc, material=material,
                               num_links=sim.num_links, carrier=carrier)
    plant = cell.plant
    tcp_frame = cell.tcp_frame(sc.tcp_for(m.trajectory))
    X_FT = plant.CalcRelativeTransform(plant.CreateDefaultContext(), rig.carrier.flange,
                                       tcp_frame)
    motion = carrier.motion(plant, rig.carrier, path=path, X_FT=X_FT,
                            stages=StageTimes(grasp_s=sim.grasp_s, hold_s=sim.hold_s))
    run = run_rigs(builder, plant, cell.scene_graph, [rig], [motion], RunRequest(
        material_porous=material.porous, method=m,
        supply=AirSupply(pressure_kpa=pressure_kpa, seeds=[seed], constants=constants),
        sample_rate_hz=sim.sensor_rate_hz, stop_when_dropped=opts.stop_when_dropped,
        sensor_rig=0, progress=opts.progress, log_grip=opts.log_grip,
        static_friction_ratio=sim.static_friction_ratio,
        breakaway_speed_m_per_s=sim.breakaway_speed_m_per_s))
    meta = {"material": material.label, "material_number": material.number, "method": method,
            "pressure_kpa": pressure_kpa, "seed": seed, "num_links": sim.num_links,
            "time_step_s": sc.plant_config.time_step, "flow_scale": constants.flow_scale,
            "rim_opening_weight": constants.rim_opening_weight,
            "static_friction_ratio": sim.static_friction_ratio,
            "t_breakaway_s": first_breakaway_s(run.lying),
            "t_grip_breakaway_s": first_grip_breakaway_s(run.grip),
            "flutter_margin": run_flutter_margin(
                material=material, pressure_kpa=pressure_kpa,
                redirects_outflow=m.redirects_outflow, overhang_m=sc.edge_offset_m,
                constants=constants),
            "tcp": path.tcp, "gripper": m.gripper, "trajectory": m.trajectory,
            "carrier": carrier.kind, "plan_duration_s": joint_plan.duration_s,
            "gripper_version": sc.gripper, "scenario": sc}
    result = lift_result(run, rig, motion.schedule, tcp_frame=tcp_frame,
                         radius_m=constants.face_radius_m, spec=opts.sensor_spec,
                         compensate_payload=sim.compensate_payload, meta=meta)
    keep = (result.samples["t_s"] >= SETTLE_S - 1.0 / sim.sensor_rate_hz - 1e-9).to_numpy()
    result.samples = result.samples[keep].reset_index(drop=True)
    if result.positions is not None:
        result.positions = result.positions[keep]
    return result
