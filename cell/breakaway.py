"""Static and kinetic friction of the strip's lying part on the covering (issue 13, item 4).

Drake's discrete contact solvers use one friction coefficient per pair, the dynamic one
(drake-notes "Simulation"). ``LyingFriction`` gives the strip-covering pair two, by state:

- **sticking** (the start: the strip lies at rest): the pair's coefficient is mu_s = r k, with k
  the material's covering friction (Table 1: the paper's "coefficient of sliding friction")
  and r = ``static_friction_ratio``;
- **sliding**: mu_k = k.

The lying part breaks away (sticking -> sliding) when the free end's speed along the covering
exceeds ``breakaway_speed_m_per_s`` v_b, and sticks again (sliding -> sticking) when it falls
below ``RESTICK_FRACTION`` x v_b (a hysteresis, so that a state never flips on the solver's
creep). The switch replaces the covering's proximity properties in the running context
(SceneGraph's context-level ``AssignRole``; the plant reads a pair's friction from them at
every step), so SAP treats sticking and sliding implicitly, as it treats one coefficient.

Assumptions (named):

- The lying part moves as one: the strip is inextensible and lies flat, so every lying link
  slides at the free end's speed along x_S (the free-end link is the last to lift in T1 and
  T2). The free end's speed is the root ``PlanarJoint``'s velocity along x_S.
- The state is checked every ``FRICTION_CHECK_PERIOD_S`` (10 ms, 5 steps of the study's 2 ms):
  between a breakaway and the check that sees it, the lying part slides against mu_s (the
  tension stays at the breakaway load for at most that long).
- r is one number for every material: no static coefficient of these fabrics on the neoprene
  is published (the paper gives one coefficient, k); r = 1 (the default) is the single
  coefficient, the model before this module.
- A free end more than ``LIFTED_M`` above the covering has no lying part behind it: the state
  is then left as it is (a strip that lands again lands in that state).
- The breakaway speed v_b (default 2 mm/s, an ESTIMATE) lies above SAP's creep of a sticking
  contact (below 0.5 mm/s at 80 % of the static limit: ``tests/test_breakaway.py``). In T1's
  lift the lying part sticks and slips (its free end advances in bursts), so v_b lies inside
  the motion's own range of speeds and decides which stick-slip events happen: a trial's
  threshold moves by one or two 5 kPa steps and its lift-stage peak by up to a factor of 2
  with v_b (docs/results.md reports both against v_b).
- The lying part sticks at the start (the strip lies at rest).
- The covering's coefficient is replaced for all its pairs: strip-covering, and also the
  gripper's and the Nano17's with the covering, which never touch in a lift.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from pydrake.geometry import GeometryId, RoleAssign, SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import RigidBody
from pydrake.systems.framework import Context

from dexlift.cell.scenario_settings import STATIC_FRICTION_RATIO_RANGE
from dexlift.cell.strip import Strip, combined_friction, contact_properties, partner_mu

FRICTION_CHECK_PERIOD_S = 0.01
"""How often the lying parts' states are checked (s)."""
RESTICK_FRACTION = 0.5
"""A sliding lying part sticks again below this fraction of the breakaway speed."""
LIFTED_M = 0.001
"""A free end more than this above where it lies (m) has left the covering: the strip has no
lying part then, and its state is left as it is."""


@dataclass(frozen=True)
class Switch:
    """One change of a lying part's state: rig index, time (s), the new state."""

    rig: int
    t_s: float
    sticking: bool


@dataclass
class LyingFriction:
    """The stick/slide state of K rigs' lying parts (module docstring); ``update`` switches.

    Build it with ``for_rigs``; call ``start`` once on the run's root context (before the
    simulator is initialised), then ``update`` every ``FRICTION_CHECK_PERIOD_S``.
    """

    plant: MultibodyPlant
    scene_graph: SceneGraph
    strips: Sequence[Strip]
    covering_ids: Sequence[Sequence[GeometryId]]
    mu_covering_static: Sequence[float]
    mu_covering_kinetic: Sequence[float]
    breakaway_speed_m_per_s: float
    stiffness_N_per_m: float
    sticking: list[bool] = field(default_factory=list)
    switches: list[Switch] = field(default_factory=list)
    excluded: set[int] = field(default_factory=set)
    """Rigs out of the run (parked strips): never switched."""

    @classmethod
    def for_rigs(cls, plant: MultibodyPlant, scene_graph: SceneGraph, *,
                 strips: Sequence[Strip], table_bodies: Sequence[RigidBody],
                 static_ratio: float, breakaway_speed_m_per_s: float,
                 stiffness_N_per_m: float) -> LyingFriction:
        """The lying friction of K rigs (their strips and tables, in order).

        Raises:
            ValueError: r outside ``STATIC_FRICTION_RATIO_RANGE`` or a non-positive breakaway speed.
        """
        lo, hi = STATIC_FRICTION_RATIO_RANGE
        if not lo <= static_ratio <= hi:
            raise ValueError(f"static_friction_ratio must be in [{lo}, {hi}], got {static_ratio}")
        if not breakaway_speed_m_per_s > 0.0:
            raise ValueError("breakaway_speed_m_per_s must be > 0, got "
                             f"{breakaway_speed_m_per_s}")
        if len(strips) != len(table_bodies):
            raise ValueError(f"{len(strips)} strips but {len(table_bodies)} tables")
        covering_ids = [list(plant.GetCollisionGeometriesForBody(b)) for b in table_bodies]
        if not all(covering_ids):
            raise ValueError("a table has no collision geometry (no covering to switch)")
        static, kinetic = [], []
        for strip in strips:
            fr = strip.friction
            k = combined_friction(fr.mu_strip, fr.mu_covering)
            static.append(partner_mu(static_ratio * k, fr.mu_strip))
            kinetic.append(fr.mu_covering)
        return cls(plant=plant, scene_graph=scene_graph, strips=strips,
                   covering_ids=covering_ids,
                   mu_covering_static=static, mu_covering_kinetic=kinetic,
                   breakaway_speed_m_per_s=breakaway_speed_m_per_s,
                   stiffness_N_per_m=stiffness_N_per_m)

    def start(self, root: Context) -> None:
        """Every lying part sticking (the covering at mu_s), at the run's start; no switches."""
        self.sticking = [True] * len(self.strips)
        self.switches = []
        self.excluded = set()
        for i in range(len(self.strips)):
            self._apply(root, i)

    def free_end_speed_m_per_s(self, root: Context, i: int) -> float:
        """|v| of rig i's free end along x_S (m/s)."""
        pc = self.plant.GetMyContextFromRoot(root)
        return abs(float(self.strips[i].planar_joint.get_translational_velocity(pc)[0]))

    def free_end_lying(self, root: Context, i: int) -> bool:
        """Whether rig i's free end is on the covering: its centre line at most
        ``LIFTED_M`` above where it lies (the planar joint's second coordinate is
        z_S - thickness / 2)."""
        pc = self.plant.GetMyContextFromRoot(root)
        return float(self.strips[i].planar_joint.get_translation(pc)[1]) <= LIFTED_M

    def exclude(self, i: int) -> None:
        """Rig i is out of the run (its strip parked, ``cell.parking``): no more switches."""
        self.excluded.add(i)

    def update(self, root: Context) -> None:
        """Switches each rig whose lying part broke away or came to rest; a rig whose free end
        has left the covering has no lying part and keeps its state, as does an excluded one."""
        for i, sticking in enumerate(self.sticking):
            if i in self.excluded or not self.free_end_lying(root, i):
                continue
            v = self.free_end_speed_m_per_s(root, i)
            if sticking and v > self.breakaway_speed_m_per_s:
                self._set(root, i, sticking=False)
            elif not sticking and v < RESTICK_FRACTION * self.breakaway_speed_m_per_s:
                self._set(root, i, sticking=True)

    def _set(self, root: Context, i: int, *, sticking: bool) -> None:
        self.sticking[i] = sticking
        self._apply(root, i)
        self.switches.append(Switch(rig=i, t_s=root.get_time(), sticking=sticking))

    def _apply(self, root: Context, i: int) -> None:
        """Rig i's covering at mu_s or mu_k as its state says (in the running context)."""
        mu = self.mu_covering_static[i] if self.sticking[i] else self.mu_covering_kinetic[i]
        props = contact_properties(mu, point_stiffness_N_per_m=self.stiffness_N_per_m)
        sg_context = self.scene_graph.GetMyMutableContextFromRoot(root)
        for gid in self.covering_ids[i]:
            self.scene_graph.AssignRole(sg_context, self.plant.get_source_id(), gid, props,
                                        RoleAssign.kReplace)


def first_breakaway_s(lying: LyingFriction | None, rig: int = 0) -> float:
    """When rig ``rig``'s lying part first broke away (s; NaN: never, or one coefficient)."""
    if lying is None:
        return math.nan
    return next((sw.t_s for sw in lying.switches if sw.rig == rig and not sw.sticking), math.nan)


__all__ = ["FRICTION_CHECK_PERIOD_S", "RESTICK_FRACTION", "LyingFriction", "Switch",
           "first_breakaway_s"]
