"""The one judge of a lift: whether the strip is held, when and in which stage it was lost.

"held": the strip seals at least ``SEALED_FRACTION_MIN`` of the face: the share of the face's
area (each position s along the classic TCP's x_T weighted by the face's chord there) over
which the strip lies within ``HELD_GAP_M`` of the grid face. A strip that falls, peels off, or
slides along the face until its gripped edge uncovers half of the face is lost (the old rule,
one link centre within 2 mm anywhere on the face, let a strip slid 40 mm along the face pass).
A lift succeeds when the strip is held at the end and was never lost after the lift began. The
same rule judges every sample of a single lift, every copy of a batch and the run loop's
periodic drop check.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import NDArray
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import RigidBody
from pydrake.systems.framework import Context

from dexlift.cell.face_heights import heights_along_face
from dexlift.cell.schedule import TcpSchedule
from dexlift.cell.strip import Strip

FloatArray = NDArray[np.float64]

HELD_GAP_M = 2e-3
"""The strip within this distance of the grid face (m) seals it there."""
SEALED_FRACTION_MIN = 0.5
"""An ESTIMATE: the least sealed share of the face's area at which a strip counts as held (at
half the face the depressurisation of ``cell.air_laws`` law 4 has taken most of the suction)."""
FACE_SAMPLES = 64
"""Positions along the face at which the sealed fraction is read."""


@dataclass(frozen=True)
class HeldSamples:
    """The judge's reading of K samples of one strip.

    Attributes:
        held: held at each sample (module docstring).
        free_end_x_m: the free end's x_S (m).
        alpha_A_deg: the strip's angle to x_S at A (deg): that of the first link whose centre
            lies past the face's A edge (s > R); NaN if none.
        edge_along_face_m: the gripped edge's position along the face's x_T from its centre (m).
        sealed_fraction: the sealed share of the face's area (module docstring).
    """

    held: NDArray[np.bool_]
    free_end_x_m: FloatArray
    alpha_A_deg: FloatArray
    edge_along_face_m: FloatArray
    sealed_fraction: FloatArray


def sealed_fraction(strip: Strip, nodes: NDArray[np.complex128], x_T: NDArray[np.complex128],
                    z_T: NDArray[np.complex128], p_STc: NDArray[np.complex128],
                    radius_m: float) -> FloatArray:
    """The sealed share of the face's area (K,) (module docstring)."""
    u = (np.arange(FACE_SAMPLES) + 0.5) / FACE_SAMPLES * 2.0 - 1.0
    chord = np.sqrt(1.0 - u * u)
    h = heights_along_face(nodes, x_T, z_T, p_STc, radius_m * u,
                           half_thickness_m=0.5 * strip.thickness_m, cap_m=1.0)
    return np.asarray((h < HELD_GAP_M) @ chord / chord.sum(), dtype=np.float64)


def held_samples(strip: Strip, Q: FloatArray, R_STc: FloatArray, p_STc: FloatArray,
                 radius_m: float) -> HeldSamples:
    """The judge on K samples: strip positions Q (K, nq), the classic TCP's rotations R_STc
    (K, 3, 3) and positions p_STc (K, 3) in S; ``radius_m`` the face's radius R."""
    _, nodes, centres = strip.planar_kinematics(Q)
    x_T = R_STc[:, 0, 0] + 1j * R_STc[:, 2, 0]
    z_T = R_STc[:, 0, 2] + 1j * R_STc[:, 2, 2]
    p = (p_STc[:, 0] + 1j * p_STc[:, 2])[:, None]
    rel = centres - p
    s = (rel * x_T.conjugate()[:, None]).real
    sealed = sealed_fraction(strip, nodes, x_T, z_T, p[:, 0], radius_m)
    held = sealed >= SEALED_FRACTION_MIN
    past = s > radius_m
    i = np.argmin(np.where(past, s, np.inf), axis=1)
    phi = np.add.accumulate(Q[:, 2:], axis=1)[np.arange(len(i)), i]  # unwrapped, unlike e's
    alpha = np.where(past.any(axis=1), np.rad2deg(phi), np.nan)
    edge = ((nodes[:, -1] - p[:, 0]) * x_T.conjugate()).real
    return HeldSamples(held=held, free_end_x_m=np.asarray(Q[:, 0], dtype=np.float64),
                       alpha_A_deg=alpha, edge_along_face_m=edge, sealed_fraction=sealed)


def held_now(plant: MultibodyPlant, plant_context: Context, *, strip: Strip,
             gripper_body: RigidBody, X_GTc: RigidTransform, radius_m: float) -> bool:
    """Whether the strip is held in the plant's current state (the run loop's drop check)."""
    Q = plant.GetPositions(plant_context, strip.model_instance)[None, :]
    X_STc = strip.X_WS.inverse() @ plant.EvalBodyPoseInWorld(plant_context, gripper_body) @ X_GTc
    return bool(held_samples(strip, Q, X_STc.rotation().matrix()[None],
                             X_STc.translation()[None], radius_m).held[0])


def summarise(df: pd.DataFrame, schedule: TcpSchedule) -> dict:
    """A lift's summary from its samples (columns t_s, held, free_end_x_m; F_N and saturated
    where a sensor was simulated): held (at the end, never lost after the lift began),
    dropped, t_drop_s (the first sample after the lift began at which it was not held),
    grasped (held at some sample of the grasp stage), peak_F_N (after the lift began), slip_m
    (the free end's travel to the lift's end), max_slip_m, saturated."""
    held = df["held"].to_numpy()
    t = df["t_s"].to_numpy()
    after = t >= schedule.t_lift_start_s
    lost = after & ~held
    x = df["free_end_x_m"].to_numpy()
    lift_end = t <= schedule.t_lift_end_s
    has_F = "F_N" in df and after.any()
    return {
        "held": bool(held[-1]) and not lost.any(),
        "dropped": bool(lost.any()),
        "t_drop_s": float(t[np.argmax(lost)]) if lost.any() else None,
        "grasped": bool(held[(t >= schedule.t_air_on_s) & (t < schedule.t_lift_start_s)].any()),
        "peak_F_N": float(df["F_N"].to_numpy()[after].max()) if has_F else float("nan"),
        "slip_m": float(x[lift_end][-1] - x[0]),
        "max_slip_m": float(np.abs(x - x[0]).max()),
        "saturated": bool(df["saturated"].any()) if "saturated" in df else False,
    }


def lost_stage(summary: dict, schedule: TcpSchedule) -> str:
    """The stage in which a lift lost its strip, from its summary (``held``, ``grasped``,
    ``t_drop_s``): "grasp" (never held, or lost before the lift began), "lift", "hold", or ""
    if held."""
    if summary["held"]:
        return ""
    if not summary["grasped"] or summary["t_drop_s"] is None:
        return "grasp"
    return str(schedule.stage(np.array([summary["t_drop_s"]]))[0])


def stopped_early(summary: dict, t_stopped_s: float | None) -> dict:
    """The summary of a run the drop check stopped at ``t_stopped_s``: a strip the check saw
    lost after the last sample (the samples lag the check by up to 1.5 periods) is not held."""
    out = {**summary, "t_stopped_s": t_stopped_s}
    if t_stopped_s is not None and out["held"]:
        out.update(held=False, dropped=True, t_drop_s=out["t_drop_s"] or t_stopped_s)
    return out
