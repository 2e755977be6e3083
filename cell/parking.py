"""Parking the lost strips of a batch: a copy whose strip is lost stops costing its batch mates.

A pressure search runs a pressure's confirmation trials side by side in plants of up to five
(``cell.lift_batch``); a copy that has lost its strip would otherwise be simulated to the end of
the batch, its strip sliding and tumbling on the covering, every step paying for its contacts.
Once the judge's samples show it lost (not held at a sample after the lift began: the judge's
own rule), ``LostStripParking`` parks it (``park_strip``): moved ``PARK_DROP_M`` down, out of
every contact, stopped, its joints locked, so SAP drops its degrees of freedom and the geometry
query finds no pair with it. Its verdict is then the one the rest of the run would give. The
batch then stops when every copy is parked (the samples' rule, not the drop check's state rule,
which a parked strip would satisfy early: so a copy's verdict never depends on whether its batch
mates were parked); its batch mates' steps change only at the contact solver's tolerance.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Context
from pydrake.systems.primitives import VectorLogSink

from dexlift.cell.breakaway import LyingFriction
from dexlift.cell.grip_stiction import GripStiction
from dexlift.cell.judge import held_samples
from dexlift.cell.rig import Rig
from dexlift.cell.samples import rig_states
from dexlift.cell.schedule import TcpSchedule
from dexlift.cell.strip import Strip

PARK_DROP_M = 5.0
"""How far below its place a lost strip is parked (``park_strip``): below every table and
gripper of a batch, out of every contact."""


def park_strip(plant: MultibodyPlant, plant_context: Context, strip: Strip) -> None:
    """Takes a lost strip out of the rest of its batch's run: moves it ``PARK_DROP_M`` straight
    down (out of every contact), stops it and locks every joint of it, so that SAP drops its
    degrees of freedom and the geometry query finds no pair with it. What it did before is in
    the log; from the sample at the parking on, its samples are not a lift (``cell.lift_batch``
    masks them)."""
    q = plant.GetPositions(plant_context, strip.model_instance).copy()
    q[1] -= PARK_DROP_M  # the planar joint's second coordinate is z_S
    plant.SetPositions(plant_context, strip.model_instance, q)
    plant.SetVelocities(plant_context, strip.model_instance, np.zeros(q.size))
    for index in plant.GetJointIndices(strip.model_instance):
        plant.get_joint(index).Lock(plant_context)


class LostStripParking:
    """Parks each strip of a batch (``park_strip``) at the first drop check after the judge's
    samples show it lost: not held at a sample after the lift began, the judge's own rule
    (``cell.judge.summarise``), read from the state log with the judge's function
    (``held_samples``). ``check()`` is the run loop's ``after_check``: True once every strip is
    parked (the run then stops)."""

    def __init__(self, *, plant: MultibodyPlant, root: Context, rigs: Sequence[Rig],
                 log: VectorLogSink, schedule: TcpSchedule, X_GTc: RigidTransform,
                 period_s: float, radius_m: float, lying: LyingFriction | None = None,
                 grip: GripStiction | None = None) -> None:
        self._plant, self._root, self._rigs, self._log = plant, root, list(rigs), log
        self._pc = plant.GetMyMutableContextFromRoot(root)
        self._schedule, self._X_GTc = schedule, X_GTc
        self._period, self._radius, self._lying, self._grip = period_s, radius_m, lying, grip
        self._rows = 0
        self.t_parked_s: list[float | None] = [None] * len(rigs)

    def check(self) -> bool:
        """Parks the strips the new samples show lost; True once every strip is parked."""
        log = self._log.FindLog(self._root)
        n = log.num_samples()
        live = [k for k, t_p in enumerate(self.t_parked_s) if t_p is None]
        if n > self._rows and live:
            t = log.sample_times()[self._rows:n] - self._period  # row k: the sample at t_k - dt
            X = log.data()[:, self._rows:n].T
            self._rows = n
            rows = (t >= -1e-12) & (t >= self._schedule.t_lift_start_s)
            if rows.any():
                states = rig_states(self._plant, [self._rigs[k] for k in live], X[rows],
                                    self._X_GTc)
                for k, st in zip(live, states, strict=True):
                    strip = self._rigs[k].strip
                    if not held_samples(strip, st.Q, st.R_STc, st.p_STc,
                                        self._radius).held.all():
                        park_strip(self._plant, self._pc, strip)
                        self.t_parked_s[k] = float(self._root.get_time())
                        if self._lying is not None:
                            self._lying.exclude(k)
                        if self._grip is not None:
                            self._grip.exclude(self._root, k)
        return all(t_p is not None for t_p in self.t_parked_s)


__all__ = ["PARK_DROP_M", "LostStripParking", "park_strip"]
