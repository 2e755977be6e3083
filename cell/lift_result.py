"""A single lift's result: the samples table, the summary and the positions for replays.

``lift_result`` turns a finished K = 1 run (``cell.kernel.run_rigs`` with the sensor) into a
``LiftResult``: one row per sensor sample with the Nano17's quantised wrench (optionally
payload-compensated), the TCP pose in the world, the judge's columns and the supply pressure;
the summary (``cell.judge.summarise``, ``stopped_early``, and the air the lift used:
``cell.air_use``); the plant's positions at every sample.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from numpy.typing import NDArray
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame

from dexlift.cell.air_laws import PneumaticConstants
from dexlift.cell.air_use import air_fields, air_used
from dexlift.cell.ft_sensor import Nano17Spec
from dexlift.cell.judge import stopped_early, summarise
from dexlift.cell.kernel import KernelRun
from dexlift.cell.rig import Rig
from dexlift.cell.samples import (
    Payload,
    SimulationDivergedError,
    logged,
    rig_states,
    sensor_table,
    state_table,
)
from dexlift.cell.schedule import TcpSchedule

FloatArray = NDArray[np.float64]

SAMPLE_COLUMNS = ["t_s", "stage", "Fx_N", "Fy_N", "Fz_N", "Tx_Nm", "Ty_Nm", "Tz_Nm", "F_N",
                  "saturated", "held", "free_end_x_m", "alpha_A_deg", "edge_slide_m",
                  "sealed_fraction", "x_m",
                  "y_m", "z_m", "qw", "qx", "qy", "qz", "supply_kpa"]
"""The samples table's columns, in order."""


@dataclass
class LiftResult:
    """A lift's samples and summary.

    Attributes:
        samples: one row per sensor sample, ``SAMPLE_COLUMNS``: t_s, stage, the wrench at the
            Nano17 (Fx_N ... Tz_Nm, its tool frame), F_N (|F|), saturated, held,
            free_end_x_m, alpha_A_deg, edge_slide_m, sealed_fraction, the TCP pose in the
            world (x_m ... qz) and supply_kpa; with ``log_grip``, also grip_normal_N and
            grip_tangential_N (``cell.grip_log``).
        summary: held, dropped, t_drop_s, grasped, peak_F_N, slip_m, max_slip_m, saturated,
            t_stopped_s (``cell.judge``); air_flow_NL_per_min (the supply's consumption at the
            set pressure), air_per_lift_NL and compression_energy_per_lift_kJ (over the
            samples' supply pressure: ``lift_air``).
        schedule: the TCP schedule followed.
        meta: how it was made (material, method, pressure, seed, links, carrier, ...).
        positions: the plant's positions at every sample (rows as ``samples``), for replays.
    """

    samples: pd.DataFrame
    summary: dict
    schedule: TcpSchedule
    meta: dict = field(default_factory=dict)
    positions: NDArray[np.float64] | None = None


def payload_of(plant: MultibodyPlant, rig: Rig) -> Payload:
    """The payload below the sensing weld: the Nano17's tool half and the gripper, with their
    centre of mass in the tool frame at the default configuration."""
    ctx0 = plant.CreateDefaultContext()
    tool = plant.GetBodyByName("nano17_tool", rig.nano17)
    bodies = [tool, rig.gripper_body]
    m_p = sum(b.default_mass() for b in bodies)
    X_TW0 = plant.CalcRelativeTransform(ctx0, tool.body_frame(), plant.world_frame())
    p_com = sum(b.default_mass() * (X_TW0 @ plant.EvalBodyPoseInWorld(ctx0, b)).multiply(
        b.default_com()) for b in bodies) / m_p
    return Payload(mass_kg=m_p, p_com=np.asarray(p_com), body=tool)


def lift_air(samples: pd.DataFrame, pressure_kpa: float, c: PneumaticConstants) -> dict:
    """The summary's air fields (``cell.air_use.AIR_FIELDS``) of a lift at set gauge pressure
    P (kPa): the supply's normal flow at P (NL/min, DIN 1343), and the air (NL) and ideal
    isothermal compression energy (kJ) over its samples' ``supply_kpa`` (trapezoid over
    ``t_s``): from the valve's opening (the ramp included) to the last sample, one sensor
    period before the end of the hold, or, for a run stopped early after a drop, before
    the stop."""
    use = air_used(samples["t_s"].to_numpy(), samples["supply_kpa"].to_numpy(), c)
    return air_fields(pressure_kpa, use, c)


def grip_columns(grip: FloatArray, t: FloatArray) -> dict[str, FloatArray]:
    """The grip logger's N_c and T_c at the sample times t (the logger publishes at the same
    period: matched to the nearest; NaN where it has no row)."""
    out = {"grip_normal_N": np.full(len(t), np.nan),
           "grip_tangential_N": np.full(len(t), np.nan)}
    if len(grip) and len(t):
        j = np.clip(np.searchsorted(grip[:, 0], t - 1e-9), 0, len(grip) - 1)
        ok = np.abs(grip[j, 0] - t) < 1e-6
        out["grip_normal_N"][ok] = grip[j[ok], 1]
        out["grip_tangential_N"][ok] = grip[j[ok], 2]
    return out


def lift_result(run: KernelRun, rig: Rig, schedule: TcpSchedule, *, tcp_frame: Frame,
                radius_m: float, spec: Nano17Spec | None, compensate_payload: bool,
                meta: dict, constants: PneumaticConstants | None = None) -> LiftResult:
    """The ``LiftResult`` of a finished single run with the sensor (module docstring).
    ``constants``: the air laws' constants for the summary's air fields (default: those the
    run's air system used); the set pressure is ``meta["pressure_kpa"]`` (default: the
    samples' highest supply pressure)."""
    if run.wrench_log is None:
        raise ValueError("lift_result needs a run with the sensor")
    plant, period = run.plant, run.period_s
    t, F = logged(run.wrench_log.FindLog(run.root), period)
    t_x, X = logged(run.state_log.FindLog(run.root), period)
    if len(t_x) != len(t):
        raise SimulationDivergedError("the state and wrench logs disagree")
    payload = payload_of(plant, rig) if compensate_payload else None
    (states,) = rig_states(plant, [rig], X, run.X_GTc, tcp_frame=tcp_frame,
                           payload_body=None if payload is None else payload.body)
    judged = state_table(rig, states, t, schedule, radius_m)
    wrench = sensor_table(F, states, t, schedule, period_s=period, spec=spec or Nano17Spec(),
                          payload=payload)
    df = pd.concat([judged, wrench], axis=1)
    df["supply_kpa"] = [run.air.pressure_at(tt) for tt in t]
    df = df[SAMPLE_COLUMNS]
    if run.grip_log is not None:
        df = df.assign(**grip_columns(run.grip_log.table(), t))
    summary = stopped_early(summarise(df, schedule), run.t_stopped_s)
    p_set = float(meta.get("pressure_kpa", df["supply_kpa"].max()))
    summary.update(lift_air(df, p_set, constants or run.air.constants))
    positions = X[:, : plant.num_positions()].copy()
    return LiftResult(samples=df, summary=summary, schedule=schedule, meta=meta,
                      positions=positions)
