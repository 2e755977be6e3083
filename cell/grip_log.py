"""The grip's friction use, logged during a run: the contact force the gripper exerts on the
strip, split into its part normal to the face (pressing the strip on) and along the face.

``GripLogger`` reads the plant's contact results (point contact: every strip sphere touching
the gripper's grid) and the gripper's pose at the sample period and records, per sample,
N_c (N, the normal force the grid exerts on the strip, positive pressing it off the face:
the reaction to the suction and to what pulls the strip onto the grid) and T_c (N, the
tangential force along the face's x_T and y_T, magnitude; with the grip's stiction the tie's
force, which stands for the sticking friction, is in it). The friction margin is then
f N_c / T_c (f the strip-grid friction): above 1 the grid could carry more, at 1 the strip
slides along the face. A diagnostic for the holding-margin picture; the study does not use it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import cast

import numpy as np
from numpy.typing import NDArray
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.multibody.tree import RigidBody
from pydrake.systems.framework import Context, EventStatus, LeafSystem

FloatArray = NDArray[np.float64]


class GripLogger(LeafSystem):
    """Logs (t, N_c, T_c) of one gripper on one strip (module docstring).

    Input ports:
        contact_results: the plant's get_contact_results_output_port().
        body_poses: the plant's get_body_poses_output_port().
    """

    def __init__(self, *, plant: MultibodyPlant, gripper_body: RigidBody,
                 strip_bodies: tuple[RigidBody, ...], X_GTc: RigidTransform,
                 period_s: float) -> None:
        super().__init__()
        self._gripper = gripper_body.index()
        self._strip = {b.index() for b in strip_bodies}
        self._X_GTc = X_GTc
        self.contact_results = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))
        self.body_poses = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()] * plant.num_bodies()))
        self.DeclarePeriodicPublishEvent(period_s, 0.0, self._record)
        self._rows: list[tuple[float, float, float]] = []
        self.tie_force: Callable[[], float] | None = None
        """With the grip's stiction (``cell.grip_stiction``): the tie's force on the strip
        along x_T now (N), added to the contacts' (the tie stands for the grid's sticking
        friction); set by the kernel once the run's context exists."""

    def _record(self, context: Context) -> EventStatus:
        results = cast(ContactResults, self.contact_results.Eval(context))
        poses = cast(list, self.body_poses.Eval(context))
        R_WT = (poses[int(self._gripper)] @ self._X_GTc).rotation().matrix()
        f_W = np.zeros(3)  # the force of the gripper on the strip, in W
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            a, b = info.bodyA_index(), info.bodyB_index()
            if a == self._gripper and b in self._strip:
                f_W += info.contact_force()  # on B (the strip)
            elif b == self._gripper and a in self._strip:
                f_W -= info.contact_force()
        f_T = R_WT.T @ f_W
        if self.tie_force is not None:
            f_T[0] += self.tie_force()
        self._rows.append((context.get_time(), float(f_T[2]), float(np.hypot(f_T[0], f_T[1]))))
        return EventStatus.Succeeded()

    def table(self) -> FloatArray:
        """(n, 3): t_s, N_c (N, normal, pushing the strip off the face), T_c (N, tangential)."""
        return np.array(self._rows, dtype=np.float64).reshape(-1, 3)

