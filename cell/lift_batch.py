"""K lifts of the same material, method and pressure simulated side by side in one plant.

A pressure search confirms a pressure with ten more trials that differ only by their seeds
(vibration, placement noise). ``simulate_lift_batch`` runs such trials together: K rigs of the
planar lift (``cell.rig.build_table_rigs``, ``COPY_SPACING_M`` apart along y_W) with one
``PneumaticGripper`` for all K grippers, run by the same loop as a single lift
(``cell.kernel.run_rigs``), judged by the same rule (``cell.judge``). Python's per-step cost
(the air forces, the simulator's callbacks) is then paid once per step for K trials.

Same physics as K separate ``simulate_lift`` runs, with two documented differences:

- SAP solves the K copies as one problem: each copy's step agrees with its separate run to the
  solver's tolerance, not bit for bit (``tests/test_pressure.py`` checks the trajectories agree
  to 0.1 mm over a whole lift);
- no sensor is simulated (a trial needs no wrench): "held" is judged on the state sampled at
  the scenario's ``simulation.sensor_rate_hz``; the plant samples its output ports as the
  scenario says when the grip ties (``simulation.grip_stiction``, ``cell.grip_stiction``) read
  its contact results, and not at all without them (``use_sampled_output_ports`` off: nothing
  reads its contact results or reaction forces, which a sampled plant computes at every step;
  the two take the same step by different code paths, whose solutions agree to the solver's
  tolerance);
- a copy lost after the lift began is parked (``park_lost``, ``cell.parking.park_strip``): out
  of contact, its joints locked, so the others no longer pay for it. Its verdict is the one
  the judge's samples already gave; its samples from the parking on are NaN.

A batch ends when every copy has lost its strip or at the end of the schedule. Its result is
reproducible: the same paths, seeds and order give the same outcomes; a trial's outcome can in
principle depend on its batch mates at the solver's tolerance (the pressure study always
batches the same trials for the same inputs).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from pydrake.systems.framework import DiagramBuilder

from dexlift.cell.carriers import PlanarCarrier
from dexlift.cell.grip_stiction import first_grip_breakaway_s
from dexlift.cell.judge import lost_stage, stopped_early, summarise
from dexlift.cell.kernel import AirSupply, RunRequest, run_rigs
from dexlift.cell.pneumatic import PneumaticConstants
from dexlift.cell.rig import COPY_SPACING_M, build_table_rigs, placement_X_WS
from dexlift.cell.samples import logged, rig_states, state_table
from dexlift.cell.scenario import Scenario
from dexlift.cell.schedule import StageTimes, TcpSchedule
from dexlift.planning.materials import Material
from dexlift.planning.methods import method as method_of
from dexlift.planning.paths import LiftPath


@dataclass(frozen=True)
class BatchOutcome:
    """One copy's outcome: ``held`` at the end (never lost after the lift began), ``grasped``
    (held at some sample of the grasp stage), ``t_drop_s`` (the first sample after the lift
    began at which it was not held; None if none), ``lost_in`` ("grasp", "lift", "hold" or
    "" if held; ``cell.judge.lost_stage``), the sample times, the free end's x_S there and the
    judge's whole table."""

    held: bool
    grasped: bool
    t_drop_s: float | None
    lost_in: str
    t_s: np.ndarray | None = None
    free_end_x_m: np.ndarray | None = None
    samples: pd.DataFrame | None = None
    """The judge's table at the samples (``cell.samples.state_table``: held, sealed_fraction,
    ...)."""
    schedule: TcpSchedule | None = None
    """The lift's stage times (every copy's)."""
    t_parked_s: float | None = None
    """When the copy's strip was parked after it was lost (``park_lost``; None: never); its
    samples from then on are NaN (held False)."""
    t_grip_breakaway_s: float = math.nan
    """When the copy's grip first let go under load (``cell.grip_stiction``; NaN: never, or no
    stiction)."""


def simulate_lift_batch(*, material: Material, method: str, pressure_kpa: float,
                        seeds: Sequence[int], paths: Sequence[LiftPath],
                        scenario: Scenario | None = None,
                        constants: PneumaticConstants | None = None,
                        stop_when_dropped: bool = True,
                        park_lost: bool = True) -> list[BatchOutcome]:
    """Simulates K = len(seeds) lifts on planar carriers in one plant (module docstring).

    Args:
        material, method, pressure_kpa, scenario, constants: as ``cell.lift_sim.simulate_lift``
            (the scenario's placement is copy 0's; copy k lies k ``COPY_SPACING_M`` further
            along y_W).
        seeds: each copy's vibration seed.
        paths: each copy's TCP path in its strip's frame S; all must have the same timing
            (shifted copies of one path do).
        stop_when_dropped: end the batch once every copy has lost its strip (the default);
            False runs the whole schedule.
        park_lost: with ``stop_when_dropped``, park each copy's strip once it is lost after the
            lift began (``cell.parking.park_strip``: out of contact, its joints locked), so the
            others run without it; its verdict (held, t_drop_s, lost_in) is the one the rest
            of the run would give, and its samples from the parking on are NaN; the batch
            then ends once every copy is parked (or at the schedule's end). False keeps
            every strip in the run to the end (whole trajectories: ``scripts/judge_rate.py``).

    Returns:
        One ``BatchOutcome`` per copy, in order.

    Raises:
        ValueError: no copies, seeds and paths of different lengths, or paths of different
            timing.
        SimulationDivergedError: non-finite or exploding state, or the contact solver failed.
    """
    if not seeds or len(seeds) != len(paths):
        raise ValueError("seeds and paths must be non-empty and of the same length")
    m = method_of(method)
    sc = scenario or Scenario()
    sim = sc.simulation
    constants = constants or sc.air()
    carriers = [PlanarCarrier(instance_name=f"carrier_{k}",
                              tcp_speed_m_per_s=sc.planning.max_tcp_speed_m_per_s)
                for k in range(len(seeds))]
    builder = DiagramBuilder()
    config = copy.deepcopy(sc.plant_config)
    if not sim.grip_stiction:
        # no sensor: nobody reads the plant's outputs (the grip ties read its contact results,
        # the last step's when sampled, the scenario's default)
        config.use_sampled_output_ports = False
    plant, scene_graph, rigs = build_table_rigs(
        builder, plant_config=config, material=material,
        X_WS=placement_X_WS(sc.strip_placement()), num_links=sim.num_links,
        gripper_name=m.gripper, carriers=carriers, visuals=False,
        grip_stiction=sim.grip_stiction, fine_link_m=sim.fine_link_m)
    ctx0 = plant.CreateDefaultContext()
    stages = StageTimes(grasp_s=sim.grasp_s, hold_s=sim.hold_s)
    motions = [carrier.motion(plant, rig.carrier, path=path, stages=stages,
                              X_FT=plant.CalcRelativeTransform(ctx0, rig.carrier.flange,
                                                               rig.tcp_frame(plant, path.tcp)))
               for carrier, rig, path in zip(carriers, rigs, paths, strict=True)]
    run = run_rigs(builder, plant, scene_graph, rigs, motions, RunRequest(
        material_porous=material.porous, method=m,
        supply=AirSupply(pressure_kpa=pressure_kpa, seeds=list(seeds), constants=constants),
        sample_rate_hz=sim.sensor_rate_hz, stop_when_dropped=stop_when_dropped,
        static_friction_ratio=sim.static_friction_ratio,
        breakaway_speed_m_per_s=sim.breakaway_speed_m_per_s, park_lost=park_lost))
    t, X = logged(run.state_log.FindLog(run.root), run.period_s)
    schedule = motions[0].schedule
    out = []
    for k, (rig, states) in enumerate(zip(rigs, rig_states(plant, rigs, X, run.X_GTc),
                                          strict=True)):
        judged = state_table(rig, states, t, schedule, constants.face_radius_m)
        t_parked = run.t_parked_s[k] if run.t_parked_s else None
        if t_parked is not None:
            judged = _masked_after(judged, t_parked)
        summary = stopped_early(summarise(judged, schedule), run.t_stopped_s)
        out.append(BatchOutcome(
            held=summary["held"], grasped=summary["grasped"], t_drop_s=summary["t_drop_s"],
            lost_in=lost_stage(summary, schedule), t_s=t,
            free_end_x_m=judged["free_end_x_m"].to_numpy(), samples=judged, schedule=schedule,
            t_parked_s=t_parked, t_grip_breakaway_s=first_grip_breakaway_s(run.grip, k)))
    return out


def _masked_after(judged: pd.DataFrame, t_parked_s: float) -> pd.DataFrame:
    """The judge's table with every sample from ``t_parked_s`` on marked as no lift: held False,
    the other numeric columns NaN (the parked strip's state is not a lift's)."""
    out = judged.copy()
    # the sample at the parking's own time already holds the parked state (the log's hold
    # latches the state after the check that parked it)
    after = out["t_s"].to_numpy() >= t_parked_s - 1e-9
    for column in out.columns:
        if column in ("t_s", "stage"):
            continue
        if column == "held":
            out.loc[after, column] = False
        elif pd.api.types.is_float_dtype(out[column]):
            out.loc[after, column] = np.nan
    return out


__all__ = ["COPY_SPACING_M", "BatchOutcome", "simulate_lift_batch"]
