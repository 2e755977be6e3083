"""The ATI Nano17 reading: the reaction wrench of the weld ``nano17_sensing_joint``.

What is measured: Drake's ``get_reaction_forces_output_port()`` gives, for the weld
``nano17_mount -> nano17_tool``, the spatial force on the child body ``nano17_tool`` at the
joint's child frame (the tool-face centre), expressed in that frame (z along the flange z,
away from the robot). The reading is that reaction (sign: a load hanging from the tool makes
the reaction point up in the world, i.e. along -z of a tool frame that looks down).

Model (cell-facts section 2, calibration SI-25-0.25 of the paper):

- Sampling: a periodic discrete update at ``rate_hz`` (the scenario's
  ``simulation.sensor_rate_hz``, 500 Hz by default, an assumption: the paper does not give its
  rate; Fig. 15 resolves the stages, a few Hz) holds the raw wrench in state, so nothing is
  evaluated between samples.
- Tare: the first sample at or after ``t_tare_s`` stores the raw wrench as the bias; every
  later reading is relative to it, like the paper's calibration right before the air is
  switched on (the recorded force is relative to the unloaded gripper at the grasp pose).
  Samples before the tare are reported relative to zero bias.
- Quantisation: forces to 1/160 N, torques to 1/32 N*mm = 3.125e-5 N*m (the Nano17 SI-25-0.25
  torque resolution as remembered from ATI's datasheet: an estimate, cell-facts gives only the
  force resolution).
- Range: |Fx|, |Fy| > 25 N, |Fz| > 35 N or |T| > 0.25 N*m flags the sample ``saturated`` and
  clips the value to the range.
- Payload compensation (optional): subtracting a known payload's weight in the sensor frame
  (``payload_compensation``) instead of the tare; off by default.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import numpy as np
from numpy.typing import NDArray
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import BasicVector, Context, DiscreteValues, LeafSystem

from dexlift.planning.materials import GRAVITY_M_PER_S2

FloatArray = NDArray[np.float64]

FORCE_RESOLUTION_N = 1.0 / 160.0
TORQUE_RESOLUTION_NM = 1.0 / 32.0 * 1e-3
FORCE_RANGE_N = (25.0, 25.0, 35.0)
TORQUE_RANGE_NM = 0.25
SENSING_JOINT = "nano17_sensing_joint"


@dataclass(frozen=True)
class Nano17Spec:
    """Resolution and range of the sensor (SI-25-0.25); see the module docstring."""

    force_resolution_N: float = FORCE_RESOLUTION_N
    torque_resolution_Nm: float = TORQUE_RESOLUTION_NM
    force_range_N: tuple[float, float, float] = FORCE_RANGE_N
    torque_range_Nm: float = TORQUE_RANGE_NM


def quantise(wrench: FloatArray, spec: Nano17Spec | None = None) -> tuple[FloatArray, bool]:
    """Clips to the range and rounds to the resolution a (6,) [Fx Fy Fz Tx Ty Tz] wrench.

    Returns:
        The reading and whether any channel was beyond its range.
    """
    reading, saturated = quantise_many(np.asarray(wrench, dtype=np.float64)[None, :], spec)
    return reading[0], bool(saturated[0])


def quantise_many(wrenches: FloatArray, spec: Nano17Spec | None = None,
                  ) -> tuple[FloatArray, NDArray[np.bool_]]:
    """``quantise`` for K wrenches at once: (K, 6) rows [Fx Fy Fz Tx Ty Tz].

    Returns:
        The readings (K, 6) and, per row, whether any channel was beyond its range.
    """
    spec = spec or Nano17Spec()
    W = np.asarray(wrenches, dtype=np.float64)
    lim = np.concatenate([np.asarray(spec.force_range_N, dtype=np.float64),
                          np.full(3, spec.torque_range_Nm)])
    res = np.concatenate([np.full(3, spec.force_resolution_N),
                          np.full(3, spec.torque_resolution_Nm)])
    saturated = np.any(np.abs(W) > lim, axis=1)
    return np.round(np.clip(W, -lim, lim) / res) * res, saturated


class Nano17Sensor(LeafSystem):
    """Samples, tares, quantises and range-checks the sensing weld's reaction wrench.

    Input ports:
        reaction_forces: plant.get_reaction_forces_output_port().
    Output ports:
        wrench: (8,) [Fx Fy Fz Tx Ty Tz saturated tared] in the sensor (tool-face) frame,
            N and N*m, quantised; ``saturated`` and ``tared`` are 0/1.
        raw: (6,) the last sampled raw wrench [Fx Fy Fz Tx Ty Tz] (no tare, no quantisation).
    State: discrete [raw (6), bias (6), tared (1)].
    """

    def __init__(self, *, plant: MultibodyPlant, t_tare_s: float, rate_hz: float,
                 spec: Nano17Spec | None = None,
                 payload_compensation: FloatArray | None = None, quantised: bool = True) -> None:
        """
        Args:
            plant: the finalized plant holding ``nano17_sensing_joint``.
            t_tare_s: tare time (s): the first sample at or after it becomes the bias.
            rate_hz: sample rate (Hz).
            spec: resolution and ranges.
            payload_compensation: optional (6,) wrench subtracted from every reading instead
                of the tare (e.g. the gripper's weight in the sensor frame).
            quantised: False reports the tared wrench as is (no rounding, no range check:
                ``saturated`` stays 0), for callers that quantise the samples afterwards
                (``cell.lift_sim``: after the payload compensation, in one batch).
        """
        super().__init__()
        # The reaction port holds one entry per existing joint, in JointIndex order: once joints
        # were removed (the idle arm welded, cell.station) the indices have gaps, so the entry
        # is the joint's rank among the existing indices (its "ordinal"), not its index.
        joint_index = plant.GetJointByName(SENSING_JOINT).index()
        self._joint_ordinal = sorted(int(j) for j in plant.GetJointIndices()).index(
            int(joint_index))
        self._t_tare = float(t_tare_s)
        self._spec = spec or Nano17Spec()
        self._quantised = bool(quantised)
        self._payload = None if payload_compensation is None else \
            np.asarray(payload_compensation, dtype=float)
        self.period_s = 1.0 / rate_hz
        self.reaction_forces = self.DeclareAbstractInputPort(
            "reaction_forces", AbstractValue.Make([SpatialForce()]))
        self._state = self.DeclareDiscreteState(13)
        self.DeclarePeriodicDiscreteUpdateEvent(self.period_s, 0.0, self._sample)
        self.wrench = self.DeclareVectorOutputPort("wrench", 8, self._calc_wrench,
                                                   {self.discrete_state_ticket(self._state)})
        self.raw = self.DeclareVectorOutputPort("raw", 6, self._calc_raw,
                                                {self.discrete_state_ticket(self._state)})

    def _sample(self, context: Context, state: DiscreteValues) -> None:
        # Drake fills ``state`` with the current values before the update: only the raw wrench
        # and, at the tare, the bias and the flag are written, in place.
        F = cast(list, self.reaction_forces.Eval(context))[self._joint_ordinal]
        x = state.get_mutable_vector(self._state).get_mutable_value()
        x[:3] = F.translational()
        x[3:6] = F.rotational()
        if x[12] < 0.5 and context.get_time() >= self._t_tare - 1e-12:
            x[6:12] = x[:6]
            x[12] = 1.0

    def _calc_raw(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(context.get_discrete_state(self._state).value()[:6])

    def _calc_wrench(self, context: Context, output: BasicVector) -> None:
        x = context.get_discrete_state(self._state).value()
        bias = self._payload if self._payload is not None else x[6:12]
        out = output.get_mutable_value()
        if self._quantised:
            out[:6], saturated = quantise(x[:6] - bias, self._spec)
            out[6] = float(saturated)
        else:
            np.subtract(x[:6], bias, out=out[:6])
            out[6] = 0.0
        out[7] = x[12]


def payload_wrench(mass_kg: float, p_SC_S: FloatArray, R_WS: FloatArray,
                   g_m_per_s2: float = GRAVITY_M_PER_S2) -> FloatArray:
    """Static reaction [F; tau] (6,) in the sensor frame S of a payload of mass m with its
    centre of mass at p_SC_S (m, in S), when the sensor frame has orientation R_WS.

    The parent holds the payload up: F = m g R_SW e_z, tau = p_SC x F (about S's origin).
    Subtracting its change since the tare removes the gripper's own weight from the reading
    as the gripper turns (optional payload compensation).
    """
    F = mass_kg * g_m_per_s2 * np.asarray(R_WS).T @ np.array([0.0, 0.0, 1.0])
    return np.concatenate([F, np.cross(p_SC_S, F)])


def payload_wrenches(mass_kg: float, p_SC_S: FloatArray, R_WS: FloatArray,
                     g_m_per_s2: float = GRAVITY_M_PER_S2) -> FloatArray:
    """``payload_wrench`` (n, 6) for n orientations R_WS (n, 3, 3) at once (the same values:
    R_WS^T e_z is R_WS's last row)."""
    F = (mass_kg * g_m_per_s2) * np.asarray(R_WS)[:, 2, :]
    return np.concatenate([F, np.cross(p_SC_S, F)], axis=1)
