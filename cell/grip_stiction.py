"""Stiction of the strip on the gripper's grid: the gripped part does not creep below Coulomb's
limit (issue 13, item 7).

**Why.** Drake's discrete contact (SAP with the ``lagged`` Hunt-Crossley approximation, the
project's) regularises friction with eps_s = max(v_s, mu R_t n0): R_t = sigma w, with sigma =
1e-3 fixed in Drake's SapDriver (not a plant setting), w the contact's Delassus estimate and n0
the previous step's normal impulse, which is N dt. A contact loaded below its friction limit
slides at v = eps_s f^-1(T / (mu N)) (f(s) = s / sqrt(1 + s^2)), about sigma w dt T for small
loads: independent of the friction coefficient and of the plant's stiction tolerance (v_s),
proportional to the time step, and large for the strip's light links (w ~ 1 / m). Measured on
the study's planar lift (material 3, D, 180 kPa, trial 8, 2 ms): the gripped edge creeps along
the face at 0.2-0.3 mm/s through the lift and 0.6-1 mm/s in the hold with the grid's friction
margin f N_c / T_c at 1.4-1.8 through most of the lift and 1.1-1.3 at its end and in the hold,
8.6 mm by the lift's end (C, the edge's distance from the face's rim, is 5 mm), and the strip is
lost in the hold; at 1 ms it creeps about 0.6 x as fast and holds, and its threshold falls from
185 to 155-165 kPa; v_s = 1e-5 instead of 1e-4 changes
nothing. Real fabric on a grid does not creep below the limit: the creep is the
discretisation's, and it loses strips held by shear (T2's) by time spent, not by load.

**What.** ``GripStiction`` gives each rig a compliant tangential tie between the strip and the
gripper, a Drake distance constraint (implicit in SAP) between the gripped edge P (the last
link's far node) and a point Q of the gripper body ``TIE_ARM_M`` from P along the face's x_T,
fixed where the tie was made, so the tie resists the strip's slide along the face and (to first
order) nothing else. Every ``FRICTION_CHECK_PERIOD_S`` (10 ms) each rig is checked:

- **tied**: the strip's tangential load along the face, T = the tie's force along x_T plus the
  contacts' (Drake's friction still acts while tied, as a stiff damper, and shares the load
  with the tie), is compared with the friction available, f N_c (f: the strip-gripper pair's
  coefficient, N_c: the normal force the gripper, its grid and rim, exerts on the strip, both
  from the plant's contact results); the tie lets go when |T| > f N_c (the strip breaks away
  and slides against Drake's friction, at its limit), and when N_c = 0 (the strip has left the
  gripper);
- **untied**: the strip is tied again, at its current place, when it touches the gripper
  (N_c > 0), slides along the face slower than ``RESTICK_SPEED_M_PER_S`` and the contacts'
  tangential load is below ``RETIE_LOAD_FRACTION`` x f N_c (a strip sliding at the limit is not
  tied again).

Assumptions (named):

- The gripped part moves along the face as one (the strip is inextensible): one tie per strip,
  and Coulomb's law for the whole grip, |T| <= f N_c, not contact by contact; the rim's
  contacts (T1's strip wraps it) count in N_c (their normal forces' sum) and T (their forces'
  component along x_T) with the grid's. T is along x_T only: the strip is planar (its loads
  along y_T vanish). ``cell.grip_log`` logs the grid's net normal force and the tangential
  magnitude instead, so its margin f N_c / T_c is the criterion's only where the strip lies
  flat on the grid.
- The loads are one step's: the plant's contact results at the check are those of the step that
  ended there (sampled output ports, required: the scenario refuses unsampled ones with the
  stiction), and the tie's k (d - d0) + c d_dot at the state that step reached is the force its
  compliant constraint applied in that step (semi-implicit Euler: d_n+1 = d_n + dt d_dot_n+1),
  so the two add up within one step. Unsampled ports would give the next step's contact
  forces beside the last step's tie force: tried in session 11, 13 % faster on the study's
  lifts, but it moved the calibration's beta from 0.246 to 0.270 and the study's A by +5 to
  +15 kPa (T1's thresholds are that sensitive to the check's timing). A one-step spike above
  the limit lets go.
- The tie's stiffness ``TIE_STIFFNESS_N_PER_M`` (500 N/m) is an ESTIMATE: a few tenths of a
  millimetre of elastic yield at the grip's loads (0.05-0.3 N), the order of a woven fabric's
  shear compliance on a grid; it is soft enough for SAP's compliant regime, so that its force
  is k (d - d0) + c d_dot (``tests/test_grip_stiction.py`` checks it against the weight the tie
  carries). ``TIE_DAMPING_N_S_PER_M`` damps it near critically for a strip of about 10 g.
- Between a breakaway and the check that sees it the tie holds on for at most 10 ms (as the
  lying part's static friction, ``cell.breakaway``).
- One coefficient (Table 1's f) for sticking and sliding on the grid: the static one is not
  published.
- Between 0.9 and 1 x the limit an untied strip that has slowed down is not tied again and
  creeps as without the tie (the re-tie band keeps a strip at its limit from being tied and
  let go at every check).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import cast

import numpy as np
from numpy.typing import NDArray
from pydrake.math import RigidTransform
from pydrake.multibody.plant import ContactResults, DistanceConstraintParams, MultibodyPlant
from pydrake.multibody.tree import MultibodyConstraintId, RigidBody
from pydrake.systems.framework import Context

from dexlift.cell.strip import Strip, combined_friction

FloatArray = NDArray[np.float64]

TIE_STIFFNESS_N_PER_M = 500.0
"""The grip tie's tangential stiffness (N/m): an estimate (module docstring)."""
TIE_DAMPING_N_S_PER_M = 4.0
"""The grip tie's damping (N s/m): about critical for a 10 g strip on the 500 N/m tie."""
TIE_ARM_M = 0.2
"""Distance from the gripped edge P to the tie's anchor Q along the face (m; Q need not lie on
the gripper's material): the tie acts along the face to first order; a normal offset e tilts
it by e / TIE_ARM_M and stretches it by e^2 / (2 TIE_ARM_M), and under a tension F0 it resists
e with a stiffness F0 / TIE_ARM_M (0.5 N/m at 0.1 N)."""
RESTICK_SPEED_M_PER_S = 0.001
"""An untied strip touching the gripper is tied again when its edge slides slower than this..."""
RETIE_LOAD_FRACTION = 0.9
"""... and the contacts' tangential load is below this fraction of f N_c (a strip sliding at
the limit is not tied again at once)."""


def add_grip_tie(plant: MultibodyPlant, *, strip: Strip,
                 gripper_body: RigidBody) -> MultibodyConstraintId:
    """The distance constraint of one strip's grip tie (before Finalize): the gripped edge
    node on the strip's last link to a placeholder anchor on the gripper. Drake makes a
    constraint active by default: ``GripStiction.start`` opens it before a run (the kernel's
    ``run_rigs`` does), then moves the anchor and switches it; a plant simulated otherwise must
    do the same.

    Raises:
        ValueError: the plant's contact approximation is TAMSI (no constraints), or its output
            ports are not sampled (module docstring: the loads are one step's)."""
    from pydrake.multibody.plant import DiscreteContactApproximation

    if plant.get_discrete_contact_approximation() == DiscreteContactApproximation.kTamsi:
        raise ValueError("simulation.grip_stiction needs a SAP contact approximation (lagged, "
                         "similar or sap), not tamsi")
    if not plant.has_sampled_output_ports():
        raise ValueError("simulation.grip_stiction needs plant_config.use_sampled_output_ports "
                         "true (the tie's check reads the last step's contact forces)")
    return plant.AddDistanceConstraint(
        strip.bodies[-1], _edge_point_L(strip), gripper_body,
        np.zeros(3), TIE_ARM_M, TIE_STIFFNESS_N_PER_M, TIE_DAMPING_N_S_PER_M)


def _edge_point_L(strip: Strip) -> FloatArray:
    """The gripped edge P, the tie's end on the strip, in its last link's frame (m)."""
    return np.array([float(strip.lengths_m[-1]), 0.0, 0.0])


@dataclass(frozen=True)
class TieEvent:
    """One change of a rig's grip: rig index, time (s), tied or not, the strip's tangential
    load along the face (the tie's and the contacts', N; 0 when tying) and the friction
    available at that moment (N); ``parked``: the tie opened because the strip was parked."""

    rig: int
    t_s: float
    tied: bool
    force_N: float
    limit_N: float
    parked: bool = False


@dataclass
class GripStiction:
    """The grip ties of K rigs (module docstring). Build with ``for_rigs``; ``start`` once on
    the run's root context before the simulator is initialised, then ``update`` every
    ``FRICTION_CHECK_PERIOD_S``."""

    plant: MultibodyPlant
    strips: Sequence[Strip]
    gripper_bodies: Sequence[RigidBody]
    tie_ids: Sequence[MultibodyConstraintId]
    friction: Sequence[float]
    """Each strip's pair coefficient with the grid, f."""
    x_T_G: FloatArray
    """The face's x_T in the gripper body frame (the same for every gripper)."""
    tied: list[bool] = field(default_factory=list)
    events: list[TieEvent] = field(default_factory=list)
    excluded: set[int] = field(default_factory=set)
    """Rigs out of the run (parked strips): untied and never tied again."""
    _owner_map: dict[tuple[int, int], tuple[int, bool]] = field(default_factory=dict,
                                                                repr=False)

    @classmethod
    def for_rigs(cls, plant: MultibodyPlant, *, strips: Sequence[Strip],
                 gripper_bodies: Sequence[RigidBody], tie_ids: Sequence[MultibodyConstraintId],
                 X_GTc: RigidTransform) -> GripStiction:
        """The ties of K rigs (their strips, grippers and tie constraints, in order)."""
        if not len(strips) == len(gripper_bodies) == len(tie_ids):
            raise ValueError("one strip, gripper and tie per rig")
        f = [combined_friction(s.friction.mu_strip, s.friction.mu_gripper) for s in strips]
        return cls(plant=plant, strips=strips, gripper_bodies=gripper_bodies, tie_ids=tie_ids,
                   friction=f, x_T_G=X_GTc.rotation().matrix()[:, 0].copy())

    def start(self, root: Context) -> None:
        """Every tie open (the strips lie on the table, off the grid), no events."""
        pc = self.plant.GetMyMutableContextFromRoot(root)
        self.tied = [False] * len(self.strips)
        self.events = []
        self.excluded = set()
        for tie in self.tie_ids:
            self.plant.SetConstraintActiveStatus(pc, tie, False)

    def exclude(self, root: Context, i: int) -> None:
        """Rig i is out of the run (its strip parked): its tie opens for good."""
        if self.tied[i]:
            self._untie(root, i, force_N=math.nan, limit_N=math.nan, parked=True)
        self.excluded.add(i)

    def update(self, root: Context) -> None:
        """Opens each tie whose strip's tangential load exceeds the friction available (or
        whose strip left the gripper) and ties each strip that touches the gripper, slides
        slowly and is loaded clearly below the limit (module docstring)."""
        pc = self.plant.GetMyContextFromRoot(root)
        x_T_W = self._faces_x_T_W(pc)
        normal, tangential = self._loads_N(pc, x_T_W)
        for i in range(len(self.strips)):
            if i in self.excluded:
                continue
            limit = self.friction[i] * normal[i]
            if self.tied[i]:
                load = tangential[i] + self._tie_forces(pc, i, x_T_W[i])[1]
                if normal[i] <= 0.0 or abs(load) > limit:
                    self._untie(root, i, force_N=load, limit_N=limit)
            elif (normal[i] > 0.0 and abs(tangential[i]) < RETIE_LOAD_FRACTION * limit
                  and abs(self.slide_speed_m_per_s(pc, i)) < RESTICK_SPEED_M_PER_S):
                self._tie(root, i, limit_N=limit)

    def gripper_loads_N(self, pc: Context) -> tuple[FloatArray, FloatArray]:
        """(N_c, T_c) of every rig: the normal force its gripper exerts on its strip (N, >= 0:
        the point contacts' forces on the strip along their normals, pushing it off the
        gripper) and their sum along the face's x_T (N, signed), from the plant's contact
        results; the tie's force is not in them."""
        return self._loads_N(pc, self._faces_x_T_W(pc))

    def _face_x_T_W(self, pc: Context, i: int) -> FloatArray:
        """Gripper i's face axis x_T in W."""
        return self.plant.EvalBodyPoseInWorld(pc, self.gripper_bodies[i]).rotation().matrix() \
            @ self.x_T_G

    def _faces_x_T_W(self, pc: Context) -> list[FloatArray]:
        """Each gripper's face axis x_T in W."""
        return [self._face_x_T_W(pc, i) for i in range(len(self.gripper_bodies))]

    def _loads_N(self, pc: Context, x_T_W: list[FloatArray]) -> tuple[FloatArray, FloatArray]:
        """``gripper_loads_N`` with the faces' x_T in W given."""
        results = cast(ContactResults, self.plant.get_contact_results_output_port().Eval(pc))
        normal = np.zeros(len(self.strips))
        tangential = np.zeros(len(self.strips))
        owner = self._owners()
        for k in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(k)
            pair = owner.get((int(info.bodyA_index()), int(info.bodyB_index())))
            if pair is None:
                continue
            rig, on_strip = pair
            f_B = np.asarray(info.contact_force(), dtype=np.float64)
            # f_Bc_W is the force on B and nhat_BA_W points from B into A: the compressive
            # normal force is -f . nhat whichever of the two is the strip
            normal[rig] += max(0.0, -float(np.dot(f_B, info.point_pair().nhat_BA_W)))
            tangential[rig] += float(np.dot(f_B if on_strip else -f_B, x_T_W[rig]))
        return normal, tangential

    def _owners(self) -> dict[tuple[int, int], tuple[int, bool]]:
        """(body A, body B) -> (rig, whether B is the strip), for every strip link / gripper
        pair (either order)."""
        if not self._owner_map:
            for i, (strip, grip) in enumerate(zip(self.strips, self.gripper_bodies, strict=True)):
                g = int(grip.index())
                for body in strip.bodies:
                    self._owner_map[(g, int(body.index()))] = (i, True)
                    self._owner_map[(int(body.index()), g)] = (i, False)
        return self._owner_map

    def _points(self, pc: Context, i: int, params: DistanceConstraintParams | None = None,
                ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """(p_WP, p_WQ, v_WP, v_WQ): the tie's ends and their velocities in W (Q as a point of
        the gripper body), for its parameters ``params`` (None: read from the context)."""
        if params is None:
            params = self.plant.GetDistanceConstraintParams(pc, self.tie_ids[i])
        last = self.strips[i].bodies[-1]
        grip = self.gripper_bodies[i]
        X_WL = self.plant.EvalBodyPoseInWorld(pc, last)
        X_WG = self.plant.EvalBodyPoseInWorld(pc, grip)
        V_WL = self.plant.EvalBodySpatialVelocityInWorld(pc, last)
        V_WG = self.plant.EvalBodySpatialVelocityInWorld(pc, grip)
        p_WP = np.asarray(X_WL.multiply(params.p_AP()), dtype=np.float64)
        p_WQ = np.asarray(X_WG.multiply(params.p_BQ()), dtype=np.float64)
        v_WP = np.asarray(V_WL.Shift(p_WP - X_WL.translation()).translational(), dtype=np.float64)
        v_WQ = np.asarray(V_WG.Shift(p_WQ - X_WG.translation()).translational(), dtype=np.float64)
        return p_WP, p_WQ, v_WP, v_WQ

    def _tie_forces(self, pc: Context, i: int, x_T_W: FloatArray | None = None,
                    ) -> tuple[float, float]:
        """(the tie's tension k (d - d0) + c d_dot, its force on the strip along the face's
        x_T), N, from one reading of its ends (``x_T_W``: the face's x_T in W, if known)."""
        params = self.plant.GetDistanceConstraintParams(pc, self.tie_ids[i])
        p_WP, p_WQ, v_WP, v_WQ = self._points(pc, i, params)
        r = p_WQ - p_WP
        d = math.sqrt(float(r.dot(r)))  # np.linalg.norm's own formula for a real vector
        d_dot = float(np.dot(r, v_WQ - v_WP)) / max(d, 1e-12)
        tension = params.stiffness() * (d - params.distance()) + params.damping() * d_dot
        if x_T_W is None:
            x_T_W = self._face_x_T_W(pc, i)
        return tension, tension * float(np.dot(r, x_T_W)) / max(d, 1e-12)

    def tie_force_N(self, pc: Context, i: int) -> float:
        """The tie's tension k (d - d0) + c d_dot (N; positive pulls P towards Q)."""
        return self._tie_forces(pc, i)[0]

    def tie_force_along_face_N(self, pc: Context, i: int) -> float:
        """The tie's force on the strip along the face's x_T (N, signed)."""
        return self._tie_forces(pc, i)[1]

    def tied_force_along_face_N(self, pc: Context, i: int) -> float:
        """``tie_force_along_face_N`` while rig i is tied, else 0 (the grip log's reading)."""
        return self.tie_force_along_face_N(pc, i) if self.tied[i] else 0.0

    def slide_speed_m_per_s(self, pc: Context, i: int) -> float:
        """The gripped edge's speed along the face's x_T relative to the gripper (m/s)."""
        grip = self.gripper_bodies[i]
        last = self.strips[i].bodies[-1]
        X_WG = self.plant.EvalBodyPoseInWorld(pc, grip)
        X_WL = self.plant.EvalBodyPoseInWorld(pc, last)
        V_WL = self.plant.EvalBodySpatialVelocityInWorld(pc, last)
        V_WG = self.plant.EvalBodySpatialVelocityInWorld(pc, grip)
        p_WP = np.asarray(X_WL.multiply(_edge_point_L(self.strips[i])), dtype=np.float64)
        v_WL = np.asarray(V_WL.Shift(p_WP - X_WL.translation()).translational(), dtype=np.float64)
        v_WG = np.asarray(V_WG.Shift(p_WP - X_WG.translation()).translational(), dtype=np.float64)
        v_rel = v_WL - v_WG
        return float(np.dot(v_rel, X_WG.rotation().matrix() @ self.x_T_G))

    def _tie(self, root: Context, i: int, *, limit_N: float) -> None:
        """Ties rig i where its strip is now: the anchor Q at TIE_ARM_M from P along x_T."""
        pc = self.plant.GetMyMutableContextFromRoot(root)
        last = self.strips[i].bodies[-1]
        grip = self.gripper_bodies[i]
        p_LP = _edge_point_L(self.strips[i])
        X_GW = self.plant.EvalBodyPoseInWorld(pc, grip).inverse()
        p_GP = X_GW.multiply(self.plant.EvalBodyPoseInWorld(pc, last).multiply(p_LP))
        params = DistanceConstraintParams(last.index(), p_LP, grip.index(),
                                          p_GP + TIE_ARM_M * self.x_T_G, TIE_ARM_M,
                                          TIE_STIFFNESS_N_PER_M, TIE_DAMPING_N_S_PER_M)
        self.plant.SetDistanceConstraintParams(pc, self.tie_ids[i], params)
        self.plant.SetConstraintActiveStatus(pc, self.tie_ids[i], True)
        self.tied[i] = True
        self.events.append(TieEvent(rig=i, t_s=root.get_time(), tied=True, force_N=0.0,
                                    limit_N=limit_N))

    def _untie(self, root: Context, i: int, *, force_N: float, limit_N: float,
               parked: bool = False) -> None:
        pc = self.plant.GetMyMutableContextFromRoot(root)
        self.plant.SetConstraintActiveStatus(pc, self.tie_ids[i], False)
        self.tied[i] = False
        self.events.append(TieEvent(rig=i, t_s=root.get_time(), tied=False, force_N=force_N,
                                    limit_N=limit_N, parked=parked))


def breakaways(grip: GripStiction | None, rig: int = 0) -> list[float]:
    """The times (s) at which rig ``rig``'s grip tie let go under load, its strip still pressed
    on the gripper (not parked, not off the gripper; empty: never, or no ties)."""
    if grip is None:
        return []
    return [e.t_s for e in grip.events
            if e.rig == rig and not e.tied and not e.parked and e.limit_N > 0.0]


def first_grip_breakaway_s(grip: GripStiction | None, rig: int = 0) -> float:
    """When rig ``rig``'s grip tie first let go under load (s; NaN: never, or no ties)."""
    times = breakaways(grip, rig)
    return times[0] if times else math.nan


__all__ = ["RESTICK_SPEED_M_PER_S", "RETIE_LOAD_FRACTION", "TIE_ARM_M", "TIE_DAMPING_N_S_PER_M",
           "TIE_STIFFNESS_N_PER_M", "GripStiction", "TieEvent", "add_grip_tie", "breakaways",
           "first_grip_breakaway_s"]
