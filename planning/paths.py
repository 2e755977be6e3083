"""The lift paths of the paper: T2 (dexterous, Algorithm 1) and T1 (reorient, then lift).

Both are lists of TCP waypoints, in the strip frame S (x, z, alpha) and in the cell frame W
(position and unit quaternion), see ``planning.geometry`` for the frames.

Lengths (paper Fig. 3): the strip of full length ``strip_length_m`` is gripped near one edge.
C (``edge_offset_m``) is the distance from that edge to the gripper face, D (``diameter_m``) the
face's diameter. Point A, where the strip leaves the face on the free-end side, is C + D from
the gripped edge, so the catenary length, the free length from A to the free end, is

    L = strip_length - C - D.

In S, A lies at x = L at the grasp, the face centre (classic TCP) at x = L + D/2.

Heights: before the air is switched on the face is ``grasp_gap_m`` (5 mm, paper Sec. II-B)
above the strip's top surface; the grasp pulls the strip's end up to the face. Both paths
therefore start with the face at z_start = thickness + grasp gap above the covering (the paper's
Algorithm 1 starts its loop at z1 = 0, which is ``z_start_m=0``), and both end with A at height
L, where the whole catenary length hangs and the free end just reaches the covering.

- T2 (shifted TCP = A): z1 = z_start, z_start + step, ..., L; x = x_1A(z1); alpha = alpha_t(z1).
  Since alpha_t(z_start) > 0 (the strip's end already hangs 5 mm), the cell path first turns
  the face about A from the flat grasp to alpha_t(z_start) (segment ``align``).
- T1 (classic TCP): the TCP turns about itself from alpha = 0 to 90 deg, then lifts straight up
  until A is at height L. Turning about the face centre swings the edge A down by D/2 sin alpha;
  where the face is lower than D/2 + clearance at the grasp, T1 first lifts straight up by the
  least amount that keeps A at least ``clearance_m`` above the covering throughout the turn
  (segment ``pre-lift``); the default clearance is the grasp height itself, so A never dips
  below where it was at the grasp and the pre-lift is exactly D/2. On a robot the turn also
  swings the wrist behind the gripper down (at 90 deg the tool axis is horizontal): the swept
  radius (``GripperGeometry.swept_radius_m``, the cell passes its wrist's) replaces D/2 there.
  The turn's waypoints are spaced so that A moves at most one step.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import pandas as pd

from dexlift.planning import catenary
from dexlift.planning.errors import InputError
from dexlift.planning.errors import finite_above as _finite_above
from dexlift.planning.errors import finite_at_least as _finite_at_least
from dexlift.planning.geometry import FACE_DIAMETER_M, StripPlacement, quaternion_WT

Method = Literal["T1", "T2"]

WAYPOINT_COLUMNS = [
    "segment",
    "z_strip_m",
    "x_strip_m",
    "alpha_deg",
    "x_m",
    "y_m",
    "z_m",
    "qw",
    "qx",
    "qy",
    "qz",
]

DEFAULT_STEP_M = 1e-3
"""Waypoint spacing of Algorithm 1 (1 mm)."""

GRASP_GAP_M = 5e-3
"""Face-to-strip distance before the air is switched on (paper Sec. II-B)."""


EDGE_OFFSET_M = 5e-3
"""C, from the strip's gripped edge to the face: an estimate (the paper gives no number)."""


@dataclass(frozen=True)
class GripperGeometry:
    """The gripper's size along the strip (paper Fig. 3).

    Attributes:
        edge_offset_m: C, from the strip's gripped edge to the face (m), >= 0; default 5 mm
            (an estimate).
        diameter_m: D, the face's diameter (m), > 0; default the gripper model's
            (``models/gripper/gripper.yaml``, 50 mm, an estimate).
        grasp_gap_m: face-to-strip gap before the grasp (m), >= 0.
        swept_radius_m: the largest radius, about the gripper's axis, of anything that T1's turn
            swings down towards the covering (m): the face itself (D/2) and, on a robot, the
            wrist behind it. None = D/2.
    """

    edge_offset_m: float = EDGE_OFFSET_M
    diameter_m: float = FACE_DIAMETER_M
    grasp_gap_m: float = GRASP_GAP_M
    swept_radius_m: float | None = None

    def __post_init__(self) -> None:
        _finite_at_least("gripper.edge_offset_m", self.edge_offset_m, 0.0)
        _finite_above("gripper.diameter_m", self.diameter_m, 0.0)
        _finite_at_least("gripper.grasp_gap_m", self.grasp_gap_m, 0.0)
        if self.swept_radius_m is not None:
            _finite_at_least("gripper.swept_radius_m", self.swept_radius_m,
                             0.5 * self.diameter_m)

    @property
    def turn_radius_m(self) -> float:
        return 0.5 * self.diameter_m if self.swept_radius_m is None else self.swept_radius_m

    @property
    def held_length_m(self) -> float:
        """C + D: the strip's length from its gripped edge to A, the part under the face and
        beyond it (m)."""
        return self.edge_offset_m + self.diameter_m


@dataclass(frozen=True)
class LiftPath:
    """A lift path's waypoints and the parameters that made it.

    Attributes:
        method: ``"T1"`` or ``"T2"``.
        tcp: ``"classic"`` (face centre) or ``"shifted"`` (face edge A).
        waypoints: one row per waypoint, columns ``WAYPOINT_COLUMNS``.
        meta: the path's parameters (JSON-serialisable).
    """

    method: Method
    tcp: str
    waypoints: pd.DataFrame
    meta: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.waypoints)


def catenary_length(strip_length_m: float, gripper: GripperGeometry) -> float:
    """The free length from A to the free end, L = strip length - C - D (m)."""
    _finite_above("length_m", strip_length_m, 0.0)
    L = strip_length_m - gripper.held_length_m
    if L <= 0.0:
        raise InputError(
            "length_m",
            f"a strip longer than C + D = {gripper.held_length_m:g} m",
            strip_length_m,
        )
    return L


def _frame(
    segment: np.ndarray, x_S: np.ndarray, z_S: np.ndarray, alpha: np.ndarray,
    placement: StripPlacement,
) -> pd.DataFrame:
    p_S = np.column_stack([x_S, np.zeros_like(x_S), z_S])
    p_W = placement.to_world(p_S)
    q_WT = quaternion_WT(alpha, placement.yaw_deg)
    return pd.DataFrame(
        {
            "segment": segment,
            "z_strip_m": z_S,
            "x_strip_m": x_S,
            "alpha_deg": np.rad2deg(alpha),
            "x_m": p_W[:, 0],
            "y_m": p_W[:, 1],
            "z_m": p_W[:, 2],
            "qw": q_WT[:, 0],
            "qx": q_WT[:, 1],
            "qy": q_WT[:, 2],
            "qz": q_WT[:, 3],
        },
        columns=WAYPOINT_COLUMNS,
    )


def dexterous_path(
    *,
    length_m: float,
    k: float,
    step_m: float = DEFAULT_STEP_M,
    z_start_m: float = 0.0,
    align_diameter_m: float | None = None,
    placement: StripPlacement | None = None,
) -> LiftPath:
    """T2, Algorithm 1: the shifted TCP (point A) at (x_1A(z1), z1) with orientation alpha_t(z1).

    Args:
        length_m: catenary length L (m).
        k: friction coefficient with the covering.
        step_m: height step between waypoints (m); the last step may be shorter.
        z_start_m: first height of A (m), in [0, L).
        align_diameter_m: the face's diameter D (m). When given and alpha_t(z_start) > 0, the
            path starts with an ``align`` segment: the gripper turns about A from the flat grasp
            (alpha = 0) to alpha_t(z_start), before Algorithm 1's waypoints (segment ``lift``).
        placement: the strip's pose in the cell; default ``StripPlacement()``.
    """
    placement = placement or StripPlacement()
    z1 = catenary.heights(length_m, step_m, start_m=z_start_m)
    st = catenary.solve(z1, length_m=length_m, k=k)
    seg = np.full(z1.shape, "lift", dtype=object)
    x_S, z_S, alpha = st.x_1A_m, z1, st.alpha_rad
    if align_diameter_m is not None and alpha[0] > 0.0:
        # Turn about A from the flat grasp (alpha = 0) to alpha_t(z_start); the face's far edge
        # (D from A) moves at most one step between waypoints.
        d = _finite_above("align_diameter_m", align_diameter_m, 0.0)
        n = max(1, int(np.ceil(alpha[0] * d / step_m - 1e-9)))
        seg = np.concatenate([np.full(n, "align", dtype=object), seg])
        x_S = np.concatenate([np.full(n, x_S[0]), x_S])
        z_S = np.concatenate([np.full(n, z_S[0]), z_S])
        alpha = np.concatenate([np.linspace(0.0, alpha[0], n + 1)[:-1], alpha])
    wp = _frame(seg, x_S, z_S, alpha, placement)
    return LiftPath(method="T2", tcp="shifted", waypoints=wp)


def classic_path(
    *,
    length_m: float,
    diameter_m: float,
    step_m: float = DEFAULT_STEP_M,
    z_start_m: float = 0.0,
    clearance_m: float = 1e-3,
    swept_radius_m: float | None = None,
    placement: StripPlacement | None = None,
) -> LiftPath:
    """T1: the classic TCP (face centre) turns to alpha = 90 deg about itself, then lifts.

    Args:
        length_m: catenary length L (m); the lift ends with A at height L.
        diameter_m: the face's diameter D (m).
        step_m: spacing of the waypoints (m): TCP travel in the lifts, travel of A in the turn.
        z_start_m: height of the face at the grasp (m).
        clearance_m: least height of A above the covering during the turn (m).
        swept_radius_m: radius that the turn swings down (m), >= D/2; None = D/2. The TCP
            turns at the height swept_radius + clearance (or the grasp height if higher).
        placement: the strip's pose in the cell; default ``StripPlacement()``.
    """
    placement = placement or StripPlacement()
    L = _finite_above("length_m", length_m, 0.0)
    step = _finite_above("step_m", step_m, 0.0)
    r = 0.5 * _finite_above("diameter_m", diameter_m, 0.0)
    r_swept = r if swept_radius_m is None else _finite_at_least("swept_radius_m",
                                                                 swept_radius_m, r)
    _finite_at_least("clearance_m", clearance_m, 0.0)
    if not np.isfinite(z_start_m) or z_start_m < 0.0 or z_start_m >= L:
        raise InputError("z_start_m", f"a height in [0, {L:g}) m", z_start_m)
    z_turn = max(z_start_m, r_swept + clearance_m)
    z_end = L + r
    if step > z_end - z_turn:
        raise InputError("step_m", f"a step in (0, {z_end - z_turn:g}] m", step)
    x_c = L + r

    segments, zs, alphas = [], [], []
    if z_turn > z_start_m:
        n = max(1, int(np.ceil((z_turn - z_start_m) / step - 1e-9)))
        zs.append(np.linspace(z_start_m, z_turn, n + 1)[:-1])
        alphas.append(np.zeros(n))
        segments.append(["pre-lift"] * n)
    n_turn = max(1, int(np.ceil(0.5 * np.pi * r / step - 1e-9)))
    zs.append(np.full(n_turn, z_turn))
    alphas.append(np.linspace(0.0, 0.5 * np.pi, n_turn + 1)[:-1])
    segments.append(["reorient"] * n_turn)
    z_lift = catenary.heights(z_end, step, start_m=z_turn)
    zs.append(z_lift)
    alphas.append(np.full(len(z_lift), 0.5 * np.pi))
    segments.append(["lift"] * len(z_lift))

    z_S = np.concatenate(zs)
    alpha = np.concatenate(alphas)
    seg = np.array([s for group in segments for s in group], dtype=object)
    wp = _frame(seg, np.full(z_S.shape, x_c), z_S, alpha, placement)
    return LiftPath(method="T1", tcp="classic", waypoints=wp)


def lift_path(
    method: str,
    *,
    strip_length_m: float,
    k: float,
    thickness_m: float = 0.0,
    gripper: GripperGeometry | None = None,
    step_m: float = DEFAULT_STEP_M,
    clearance_m: float | None = None,
    placement: StripPlacement | None = None,
) -> LiftPath:
    """The path of ``method`` for a strip of full length ``strip_length_m``, with its meta data.

    Args:
        method: ``"T1"`` or ``"T2"``.
        strip_length_m: the strip's full length (m); the catenary length is L = it - C - D.
        k: friction coefficient with the covering.
        thickness_m: the strip's thickness (m); the face starts at thickness + grasp gap.
        gripper: C, D and the grasp gap; default ``GripperGeometry()``.
        step_m: waypoint spacing (m), default 1 mm.
        clearance_m: T1's least height of A above the covering during the turn (m); default
            the grasp height (thickness + grasp gap): A never dips below where it was at the
            grasp, so the face stays as clear of the covering (and of the strip lying under A)
            as the grasp itself.
        placement: the strip's pose in the cell; default ``StripPlacement()``.
    """
    gripper = gripper or GripperGeometry()
    placement = placement or StripPlacement()
    _finite_above("k", k, 0.0)
    _finite_above("step_m", step_m, 0.0)
    _finite_at_least("thickness_m", thickness_m, 0.0)
    L = catenary_length(strip_length_m, gripper)
    if step_m > L:
        raise InputError("step_m", f"a step in (0, {L:g}] m (the catenary length)", step_m)
    z_start = thickness_m + gripper.grasp_gap_m
    if z_start >= L:
        raise InputError("length_m", f"a catenary length above the grasp height {z_start:g} m",
                         strip_length_m)
    if method == "T2":
        path = dexterous_path(length_m=L, k=k, step_m=step_m, z_start_m=z_start,
                              align_diameter_m=gripper.diameter_m, placement=placement)
        clearance = None
    elif method == "T1":
        clearance = z_start if clearance_m is None else clearance_m
        path = classic_path(length_m=L, diameter_m=gripper.diameter_m, step_m=step_m,
                            z_start_m=z_start, clearance_m=clearance,
                            swept_radius_m=gripper.swept_radius_m, placement=placement)
    else:
        raise InputError("method", "'T1' or 'T2'", method)
    meta = {
        "method": method,
        "tcp": path.tcp,
        "k": float(k),
        "strip_length_m": float(strip_length_m),
        "catenary_length_m": L,
        "step_m": float(step_m),
        "z_start_m": z_start,
        "clearance_m": clearance,
        "edge_offset_m": gripper.edge_offset_m,
        "gripper_diameter_m": gripper.diameter_m,
        "grasp_gap_m": gripper.grasp_gap_m,
        "swept_radius_m": gripper.turn_radius_m,
        "strip_pose": placement.as_dict(),
        "num_waypoints": len(path),
    }
    return LiftPath(method=path.method, tcp=path.tcp, waypoints=path.waypoints, meta=meta)


def k_envelope(
    *,
    length_m: float,
    k_min: float = 0.1,
    k_max: float = 3.0,
    num_k: int = 59,
    step_m: float = DEFAULT_STEP_M,
) -> pd.DataFrame:
    """The grey zone of the paper's Fig. 10: T2's x_1A and alpha over k in [k_min, k_max].

    Evaluated on ``num_k`` log-spaced friction values (both bounds included) at every height.

    Returns:
        Columns ``z1_m, x_1A_min_m, x_1A_max_m, alpha_min_deg, alpha_max_deg``.
    """
    _finite_above("k_min", k_min, 0.0)
    if not np.isfinite(k_max) or k_max <= k_min:
        raise InputError("k_max", f"a finite number > k_min = {k_min:g}", k_max)
    if num_k < 2:
        raise InputError("num_k", "an integer >= 2", num_k)
    z1 = catenary.heights(length_m, step_m)
    ks = np.geomspace(k_min, k_max, num_k)
    x = np.empty((num_k, z1.size))
    alpha = np.empty((num_k, z1.size))
    for i, k in enumerate(ks):
        st = catenary.solve(z1, length_m=length_m, k=float(k))
        x[i], alpha[i] = st.x_1A_m, st.alpha_rad
    return pd.DataFrame(
        {
            "z1_m": z1,
            "x_1A_min_m": x.min(axis=0),
            "x_1A_max_m": x.max(axis=0),
            "alpha_min_deg": np.rad2deg(alpha.min(axis=0)),
            "alpha_max_deg": np.rad2deg(alpha.max(axis=0)),
        }
    )
