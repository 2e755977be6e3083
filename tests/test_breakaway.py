"""Static and kinetic friction of the lying strip (``cell.breakaway``) against Coulomb's law.

The rig: the study's strip (20 links) lying flat on the table's covering, pulled along x_S at
its gripped end by a horizontal force rising at a known rate c (N/s), no gripper and no air.
Coulomb's law for the whole strip (mass M, every link lying) is the oracle: it sticks until
c t reaches mu_s M g = r k M g, then slides with M dv/dt = c t - k M g. The run goes through
the kernel's loop (``run_checking_drops``) that the lift simulations use.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, ExternallyAppliedSpatialForce
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from dexlift.cell.breakaway import (
    FRICTION_CHECK_PERIOD_S,
    LyingFriction,
    first_breakaway_s,
)
from dexlift.cell.kernel import run_checking_drops
from dexlift.cell.rig import COPY_SPACING_M, COVERING_STIFFNESS_N_PER_M, add_table, placement_X_WS
from dexlift.cell.scenario import Scenario
from dexlift.cell.schedule import TcpSchedule
from dexlift.cell.strip import add_strip, set_friction
from dexlift.models import PACKAGE_XML
from dexlift.planning.materials import material

GRAVITY = 9.81
BREAKAWAY_S = 0.6
"""The oracle's breakaway time: the pull rate is set so that c t = mu_s M g at this time."""
END_S = 0.75


class _Pull(LeafSystem):
    """F_k(t) = rate_k x t along x_S on body k of each rig (ExternallyAppliedSpatialForce)."""

    def __init__(self, bodies: list, x_S_in_W: np.ndarray, rates_N_per_s: list[float]) -> None:
        super().__init__()
        self._bodies, self._dir, self._rates = bodies, x_S_in_W, rates_N_per_s
        self.DeclareAbstractOutputPort(
            "forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]), self._calc)

    def _calc(self, context, out) -> None:
        forces = []
        for body, rate in zip(self._bodies, self._rates, strict=True):
            f = ExternallyAppliedSpatialForce()
            f.body_index = body
            f.F_Bq_W = SpatialForce(np.zeros(3), rate * context.get_time() * self._dir)
            forces.append(f)
        out.set_value(forces)


@dataclass
class Pulled:
    """One pulled strip's run: k M g (N), the pull rate (N/s), M (kg), the free end's x (m) and
    v (m/s) along x_S at END_S."""

    kinetic_N: float
    rate_N_per_s: float
    mass_kg: float
    x_m: float
    v_m_per_s: float


def _pulled(*, ratio: float, breakaway_s: tuple[float, ...] = (BREAKAWAY_S,),
            material_number: int = 2) -> tuple[list[Pulled], LyingFriction | None]:
    """K = len(breakaway_s) strips in one plant, each on its own table (``COPY_SPACING_M``
    apart), strip k pulled so that its pull reaches r k M g at breakaway_s[k]; run to END_S
    through the kernel's loop."""
    sc = Scenario()
    mat = material(material_number)
    X_WS0 = placement_X_WS(sc.strip_placement())
    builder = DiagramBuilder()
    plant, sg = AddMultibodyPlant(sc.plant_config, builder)
    parser = Parser(plant)
    parser.package_map().AddPackageXml(str(PACKAGE_XML))
    parser.SetAutoRenaming(True)
    strips, tables = [], []
    for k in range(len(breakaway_s)):
        X_WS = RigidTransform(X_WS0.rotation(),
                              X_WS0.translation() + np.array([0.0, COPY_SPACING_M * k, 0.0]))
        table = add_table(plant, parser, X_WS=X_WS, length_m=mat.length_m, visuals=False)
        strip = add_strip(plant, sg, material=mat, X_WS=X_WS, num_links=20, visual=False,
                          name=f"strip_{k}")
        set_friction(plant, sg, table, strip.friction.mu_covering,
                     point_stiffness_N_per_m=COVERING_STIFFNESS_N_PER_M)
        strips.append(strip)
        tables.append(table)
    plant.Finalize()
    mass = float(np.sum(strips[0].mass_kg))
    kinetic = mat.k_covering * mass * GRAVITY
    rates = [ratio * kinetic / t for t in breakaway_s]
    pull = builder.AddSystem(_Pull([s.bodies[-1].index() for s in strips],
                                   X_WS0.rotation().col(0), rates))
    builder.Connect(pull.get_output_port(), plant.get_applied_spatial_force_input_port())
    simulator = Simulator(builder.Build())
    root = simulator.get_mutable_context()
    pc = plant.GetMyMutableContextFromRoot(root)
    for strip in strips:
        plant.get_desired_state_input_port(strip.model_instance).FixValue(
            pc, np.zeros(2 * strip.num_actuators))
    lying = None
    if ratio != 1.0:
        lying = LyingFriction.for_rigs(plant, sg, strips=strips, table_bodies=tables,
                                       static_ratio=ratio, breakaway_speed_m_per_s=0.002,
                                       stiffness_N_per_m=COVERING_STIFFNESS_N_PER_M)
        lying.start(root)
    simulator.Initialize()
    schedule = TcpSchedule(t_s=np.array([0.0, END_S]), x_S_m=np.zeros(2), z_S_m=np.zeros(2),
                           alpha_rad=np.zeros(2), tcp="classic", t_air_on_s=0.0,
                           t_lift_start_s=0.0, t_lift_end_s=END_S, t_end_s=END_S)
    run_checking_drops(simulator, schedule, None, None, lying)
    runs = [Pulled(kinetic_N=kinetic, rate_N_per_s=rate, mass_kg=mass,
                   x_m=float(s.planar_joint.get_translation(pc)[0]),
                   v_m_per_s=float(s.planar_joint.get_translational_velocity(pc)[0]))
            for s, rate in zip(strips, rates, strict=True)]
    return runs, lying


def _coulomb_speed(*, kinetic_N: float, static_N: float, rate: float, mass_kg: float,
                   t_break_s: float, t_switch_s: float) -> float:
    """Coulomb: v(END_S) of a body pulled by rate x t that breaks away at t_break_s, slides
    against static_N until the model switches to kinetic_N at t_switch_s (>= t_break_s)."""
    impulse = (0.5 * rate * (END_S**2 - t_break_s**2) - static_N * (t_switch_s - t_break_s)
               - kinetic_N * (END_S - t_switch_s))
    return impulse / mass_kg


def _check_breakaway(run: Pulled, lying: LyingFriction, rig: int) -> float:
    """The rig broke away once, when its pull reached r k M g, give or take the time it takes
    to reach the breakaway speed against mu_s (v = c (t - t_b)^2 / 2M) and one check period;
    returns the switch's time."""
    t_switch = first_breakaway_s(lying, rig)
    lag = math.sqrt(2.0 * run.mass_kg * lying.breakaway_speed_m_per_s / run.rate_N_per_s)
    assert BREAKAWAY_S - 0.01 <= t_switch <= BREAKAWAY_S + lag + FRICTION_CHECK_PERIOD_S + 1e-9
    assert [s.sticking for s in lying.switches if s.rig == rig] == [False]
    return t_switch


# The speed's tolerance: the strip is 20 rigid links on point contacts, SAP's regularised
# friction lets a sticking contact creep and a sliding one lag by a fraction of a mm/s, against
# a final speed of 0.3-1.7 m/s; measured 0.9-1.3 % off the oracle.
SPEED_REL = 0.02


@pytest.mark.parametrize("ratio", [1.0, 1.5])
def test_pulled_strip_breaks_away_at_static_and_slides_at_kinetic_friction(ratio: float) -> None:
    (run,), lying = _pulled(ratio=ratio)
    t_switch = BREAKAWAY_S if lying is None else _check_breakaway(run, lying, 0)
    expected = _coulomb_speed(kinetic_N=run.kinetic_N, static_N=ratio * run.kinetic_N,
                              rate=run.rate_N_per_s, mass_kg=run.mass_kg,
                              t_break_s=BREAKAWAY_S, t_switch_s=t_switch)
    assert run.v_m_per_s == pytest.approx(expected, rel=SPEED_REL)


def test_static_friction_holds_a_pull_kinetic_friction_would_not() -> None:
    # the pull reaches 1.2 k M g at END_S, beyond kinetic friction (with r = 1 the strip slides
    # from k M g on: the test above) but within static friction at r = 1.5: the strip must not
    # move beyond the solver's creep (measured 0.13 mm/s at 80 % of the static limit)
    (run,), lying = _pulled(ratio=1.5, breakaway_s=(END_S * 1.5 / 1.2,))
    assert lying is not None and lying.switches == []
    assert abs(run.x_m) < 2e-4 and abs(run.v_m_per_s) < 5e-4


def test_rigs_of_a_batch_stick_and_slide_each_on_its_own() -> None:
    """Two strips in one plant, each on its own table: the one pulled past r k M g at
    BREAKAWAY_S breaks away then (and slides at kinetic friction), the other, pulled to 0.8 of
    its static limit by END_S, stays; switching one covering leaves the other's."""
    runs, lying = _pulled(ratio=1.5, breakaway_s=(BREAKAWAY_S, END_S / 0.8))
    assert lying is not None
    t_switch = _check_breakaway(runs[0], lying, 0)
    first = runs[0]
    assert first.v_m_per_s == pytest.approx(_coulomb_speed(
        kinetic_N=first.kinetic_N, static_N=1.5 * first.kinetic_N, rate=first.rate_N_per_s,
        mass_kg=first.mass_kg, t_break_s=BREAKAWAY_S, t_switch_s=t_switch), rel=SPEED_REL)
    assert math.isnan(first_breakaway_s(lying, 1))
    assert abs(runs[1].x_m) < 2e-4 and lying.sticking == [False, True]


def test_bad_ratio_and_speed_are_refused() -> None:
    with pytest.raises(ValueError, match="static_friction_ratio"):
        LyingFriction.for_rigs(None, None, strips=[], table_bodies=[], static_ratio=2.5,
                               breakaway_speed_m_per_s=0.002, stiffness_N_per_m=1e6)
    with pytest.raises(ValueError, match="breakaway_speed"):
        LyingFriction.for_rigs(None, None, strips=[], table_bodies=[], static_ratio=1.2,
                               breakaway_speed_m_per_s=0.0, stiffness_N_per_m=1e6)
    with pytest.raises(ValueError, match="tables"):
        LyingFriction.for_rigs(None, None, strips=[None], table_bodies=[], static_ratio=1.2,
                               breakaway_speed_m_per_s=0.002, stiffness_N_per_m=1e6)


def test_t1_drags_the_lying_part_free_t2_keeps_it_sticking() -> None:
    """With mu_s = 1.5 k, the study's material 2 at 170 kPa (held by both): T1 (method A) breaks
    the lying part away once its lift has begun (the paper's drag), T2 (method D) not at all on
    this material (its path keeps the lying part at rest in the lift, so the static coefficient
    is not reached; on material 4 its grasp can jerk it free once, docs/results.md)."""
    from dexlift.cell.lift_sim import simulate_lift
    from dexlift.cell.scenario import load_scenario

    sc = load_scenario(name="study").with_simulation(static_friction_ratio=1.5)
    runs = {m: simulate_lift(material=sc.material_of(2), method=m, pressure_kpa=170.0,
                             scenario=sc) for m in "AD"}
    a, d = runs["A"], runs["D"]
    assert a.summary["held"] and d.summary["held"]
    assert a.meta["static_friction_ratio"] == 1.5
    assert a.schedule.t_lift_start_s <= a.meta["t_breakaway_s"] < a.schedule.t_lift_end_s
    assert math.isnan(d.meta["t_breakaway_s"])


def test_switching_the_cell_rigs_covering_keeps_its_collision_filters() -> None:
    """In the robot cell the table comes from the model directives and the simulated cell
    filters robot-table pairs: replacing the covering's properties must keep every filter
    (the same collision candidates before and after each switch) and reach its geometry."""
    from pydrake.systems.framework import DiagramBuilder as Builder

    from dexlift.cell.rig import build_cell_rig
    from dexlift.cell.robot_carrier import RobotCarrier

    builder = Builder()
    sc = Scenario()
    # the carrier arms the robot and filters the cell's collisions; its plan is not needed to
    # build the plant (only to drive it)
    cell, rig = build_cell_rig(builder, scenario=sc, material=material(2), num_links=20,
                               carrier=RobotCarrier(plan=None))  # type: ignore[arg-type]
    diagram = builder.Build()
    root = diagram.CreateDefaultContext()
    sg = cell.scene_graph

    def candidates() -> set:
        query = sg.get_query_output_port().Eval(sg.GetMyContextFromRoot(root))
        return set(query.inspector().GetCollisionCandidates())

    before = candidates()
    lying = LyingFriction.for_rigs(cell.plant, sg, strips=[rig.strip],
                                   table_bodies=[rig.table_body], static_ratio=1.5,
                                   breakaway_speed_m_per_s=0.002,
                                   stiffness_N_per_m=COVERING_STIFFNESS_N_PER_M)
    assert lying.covering_ids[0]
    lying.start(root)
    assert candidates() == before
    query = sg.get_query_output_port().Eval(sg.GetMyContextFromRoot(root))
    mu = query.inspector().GetProximityProperties(lying.covering_ids[0][0]).GetProperty(
        "material", "coulomb_friction").static_friction()
    assert mu == pytest.approx(lying.mu_covering_static[0])
