"""From a run's logs to tables: the state at every sample, judged, and the Nano17's wrench.

The run loop (``cell.kernel``) logs the plant's state through a zero-order hold and, for a
single lift, the sensor's unquantised tared wrench, both at the sample rate. Row k of a log
holds the sample taken one period before its log time. ``rig_states`` turns the logged
positions into each rig's strip positions, classic-TCP pose in S and TCP pose in W;
``sensor_table`` compensates the payload (optional), quantises (``cell.ft_sensor``) and adds
the judge's columns (``cell.judge``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import NDArray
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame

from dexlift.cell.ft_sensor import Nano17Spec, payload_wrench, payload_wrenches, quantise_many
from dexlift.cell.judge import held_samples
from dexlift.cell.rig import Rig
from dexlift.cell.schedule import TcpSchedule
from dexlift.planning.errors import NoResultError

FloatArray = NDArray[np.float64]
POSE_COLUMNS = ["x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"]


class SimulationDivergedError(NoResultError):
    """The simulation produced non-finite or exploding states."""


@dataclass(frozen=True)
class RigStates:
    """One rig's sampled state: strip positions Q (n, nq), the classic TCP's R_STc (n, 3, 3)
    and p_STc (n, 3) in S, the TCP's pose in W (n, 7: x, y, z, qw, qx, qy, qz; None if not
    asked) and the payload body's rotation in W (n, 3, 3; None if not asked)."""

    Q: FloatArray
    R_STc: FloatArray
    p_STc: FloatArray
    pose_W: FloatArray | None
    R_W_payload: FloatArray | None


def logged(log, period_s: float) -> tuple[FloatArray, FloatArray]:
    """(sample times, rows) of a periodic log whose row k holds the sample taken at
    t_k - period; raises SimulationDivergedError on a non-finite value."""
    keep = log.sample_times() >= period_s - 1e-12
    t = log.sample_times()[keep] - period_s
    X = log.data()[:, keep].T
    if not np.all(np.isfinite(X)):
        raise SimulationDivergedError("non-finite samples")
    return t, X


def _wxyz(X_WT: RigidTransform) -> FloatArray:
    quat = X_WT.rotation().ToQuaternion()
    wxyz = np.array([quat.w(), quat.x(), quat.y(), quat.z()])
    return -wxyz if wxyz[0] < 0 else wxyz


def rig_states(plant: MultibodyPlant, rigs: list[Rig], X: FloatArray, X_GTc: RigidTransform, *,
               tcp_frame: Frame | None = None, payload_body=None) -> list[RigStates]:
    """Each rig's ``RigStates`` at the logged states X (n, num_multibody_states); the TCP pose
    and the payload's rotation are for rig 0 (the single lift's)."""
    ctx = plant.CreateDefaultContext()
    nq, n, K = plant.num_positions(), len(X), len(rigs)
    nq_strip = rigs[0].strip.planar_joint.num_positions() + rigs[0].strip.num_actuators
    Q = np.empty((K, n, nq_strip))
    R_STc = np.empty((K, n, 3, 3))
    p_STc = np.empty((K, n, 3))
    pose = np.zeros((n, 7)) if tcp_frame is not None else None
    R_Wp = np.zeros((n, 3, 3)) if payload_body is not None else None
    X_SW = [rig.strip.X_WS.inverse() for rig in rigs]
    for j in range(n):
        plant.SetPositions(ctx, X[j, :nq])
        for k, rig in enumerate(rigs):
            Q[k, j] = plant.GetPositions(ctx, rig.strip.model_instance)
            X_STc = X_SW[k] @ plant.EvalBodyPoseInWorld(ctx, rig.gripper_body) @ X_GTc
            R_STc[k, j] = X_STc.rotation().matrix()
            p_STc[k, j] = X_STc.translation()
        if pose is not None and tcp_frame is not None:
            X_WT = tcp_frame.CalcPoseInWorld(ctx)
            pose[j] = np.concatenate([X_WT.translation(), _wxyz(X_WT)])
        if R_Wp is not None:
            R_Wp[j] = plant.EvalBodyPoseInWorld(ctx, payload_body).rotation().matrix()
    return [RigStates(Q[k], R_STc[k], p_STc[k], pose if k == 0 else None,
                      R_Wp if k == 0 else None) for k in range(K)]


def state_table(rig: Rig, states: RigStates, t: FloatArray, schedule: TcpSchedule,
                radius_m: float) -> pd.DataFrame:
    """The judge's columns at the samples: t_s, stage, held, free_end_x_m, alpha_A_deg,
    edge_slide_m (the gripped edge's slide along the face since the lift began, towards A
    positive, m) and sealed_fraction (the sealed share of the face's area)."""
    h = held_samples(rig.strip, states.Q, states.R_STc, states.p_STc, radius_m)
    k_lift = min(int(np.searchsorted(t, schedule.t_lift_start_s - 1e-9)), len(t) - 1)
    edge = h.edge_along_face_m
    slide = np.where(t >= t[k_lift], edge - edge[k_lift], 0.0) if len(t) else edge
    return pd.DataFrame({"t_s": t, "stage": schedule.stage(t), "held": h.held,
                         "free_end_x_m": h.free_end_x_m, "alpha_A_deg": h.alpha_A_deg,
                         "edge_slide_m": slide, "sealed_fraction": h.sealed_fraction})


@dataclass(frozen=True)
class Payload:
    """The payload below the sensing weld (tool half + gripper): mass, centre of mass in the
    sensor frame at the tare, and the body whose rotation carries it."""

    mass_kg: float
    p_com: FloatArray
    body: object


def sensor_table(F: FloatArray, states: RigStates, t: FloatArray, schedule: TcpSchedule, *,
                 period_s: float, spec: Nano17Spec, payload: Payload | None) -> pd.DataFrame:
    """The Nano17 columns (Fx_N ... Tz_Nm, F_N, saturated) and the TCP pose (x_m ... qz) from
    the logged unquantised tared wrench F (n, 8); with ``payload``, the change of its static
    reaction since the tare is subtracted before quantisation."""
    wrench = F[:, :6].copy()
    if payload is not None and states.R_W_payload is not None:
        k_tare = int(np.searchsorted(t, schedule.t_air_on_s - period_s - 1e-9))
        if len(states.R_W_payload) < len(t):
            raise ValueError("fewer payload orientations than samples")
        W0 = payload_wrench(payload.mass_kg, payload.p_com, states.R_W_payload[k_tare])
        wrench -= payload_wrenches(payload.mass_kg, payload.p_com,
                                   states.R_W_payload[:len(t)]) - W0
    q, sat = quantise_many(wrench, spec)
    df = pd.DataFrame({name: q[:, i] for i, name in enumerate(
        ["Fx_N", "Fy_N", "Fz_N", "Tx_Nm", "Ty_Nm", "Tz_Nm"])})
    df["F_N"] = np.linalg.norm(q[:, :3], axis=1)
    df["saturated"] = sat > 0.5
    pose = states.pose_W if states.pose_W is not None else np.full((len(t), 7), np.nan)
    for i, name in enumerate(POSE_COLUMNS):
        df[name] = pose[:, i]
    return df
