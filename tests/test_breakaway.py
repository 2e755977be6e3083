"""Static and kinetic friction of the lying strip (``cell.breakaway``) against Coulomb's law.

The rig: the study's strip (20 links) lying flat on the table's covering, pulled along x_S at
its gripped end by a horizontal force rising at a known rate c (N/s), no gripper and no air.
Coulomb's law for the whole strip (mass M, every link lying) is the oracle: it sticks until
c t reaches mu_s M g = r k M g, then slides with M dv/dt = c t - k M g. The run goes through
the kernel's loop (``run_checking_drops``) that the lift simulations use.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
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
from dexlift.cell.rig import COVERING_STIFFNESS_N_PER_M, add_table, placement_X_WS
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
    """F(t) = rate x t along x_S on one body (ExternallyAppliedSpatialForce)."""

    def __init__(self, body_index, x_S_in_W: np.ndarray, rate_N_per_s: float) -> None:
        super().__init__()
        self._body, self._dir, self._rate = body_index, x_S_in_W, rate_N_per_s
        self.DeclareAbstractOutputPort(
            "forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]), self._calc)

    def _calc(self, context, out) -> None:
        f = ExternallyAppliedSpatialForce()
        f.body_index = self._body
        f.F_Bq_W = SpatialForce(np.zeros(3), self._rate * context.get_time() * self._dir)
        out.set_value([f])


def _pulled(*, ratio: float, material_number: int = 2, breakaway_s: float = BREAKAWAY_S):
    """Runs the pulled strip to END_S; returns (k M g in N, the pull rate in N/s, M in kg, the
    free end's x (m) and v (m/s) along x_S at the end, the LyingFriction or None)."""
    sc = Scenario()
    mat = material(material_number)
    X_WS = placement_X_WS(sc.strip_placement())
    builder = DiagramBuilder()
    plant, sg = AddMultibodyPlant(sc.plant_config, builder)
    parser = Parser(plant)
    parser.package_map().AddPackageXml(str(PACKAGE_XML))
    table = add_table(plant, parser, X_WS=X_WS, length_m=mat.length_m, visuals=False)
    strip = add_strip(plant, sg, material=mat, X_WS=X_WS, num_links=20, visual=False)
    set_friction(plant, sg, table, strip.friction.mu_covering,
                 point_stiffness_N_per_m=COVERING_STIFFNESS_N_PER_M)
    plant.Finalize()
    weight_N = float(np.sum(strip.mass_kg)) * GRAVITY
    rate = ratio * mat.k_covering * weight_N / breakaway_s
    pull = builder.AddSystem(_Pull(strip.bodies[-1].index(), X_WS.rotation().col(0), rate))
    builder.Connect(pull.get_output_port(), plant.get_applied_spatial_force_input_port())
    simulator = Simulator(builder.Build())
    root = simulator.get_mutable_context()
    pc = plant.GetMyMutableContextFromRoot(root)
    plant.get_desired_state_input_port(strip.model_instance).FixValue(
        pc, np.zeros(2 * strip.num_actuators))
    lying = None
    if ratio != 1.0:
        lying = LyingFriction.for_rigs(plant, sg, strips=[strip], table_bodies=[table],
                                       static_ratio=ratio, breakaway_speed_m_per_s=0.002,
                                       stiffness_N_per_m=COVERING_STIFFNESS_N_PER_M)
        lying.start(root)
    simulator.Initialize()
    schedule = TcpSchedule(t_s=np.array([0.0, END_S]), x_S_m=np.zeros(2), z_S_m=np.zeros(2),
                           alpha_rad=np.zeros(2), tcp="classic", t_air_on_s=0.0,
                           t_lift_start_s=0.0, t_lift_end_s=END_S, t_end_s=END_S)
    run_checking_drops(simulator, schedule, None, None, lying)
    x = float(strip.planar_joint.get_translation(pc)[0])
    v = float(strip.planar_joint.get_translational_velocity(pc)[0])
    return mat.k_covering * weight_N, rate, float(np.sum(strip.mass_kg)), x, v, lying


def _coulomb_speed(*, kinetic_N: float, static_N: float, rate: float, mass_kg: float,
                   t_break_s: float, t_switch_s: float) -> float:
    """Coulomb: v(END_S) of a body pulled by rate x t that breaks away at t_break_s, slides
    against static_N until the model switches to kinetic_N at t_switch_s (>= t_break_s)."""
    impulse = (0.5 * rate * (END_S**2 - t_break_s**2) - static_N * (t_switch_s - t_break_s)
               - kinetic_N * (END_S - t_switch_s))
    return impulse / mass_kg


@pytest.mark.parametrize("ratio", [1.0, 1.5])
def test_pulled_strip_breaks_away_at_static_and_slides_at_kinetic_friction(ratio: float) -> None:
    kinetic_N, rate, mass, x_end, v_end, lying = _pulled(ratio=ratio)
    t_switch = BREAKAWAY_S
    if lying is not None:
        # it broke away once, when the pull reached r k M g, give or take the time the strip
        # takes to reach the breakaway speed against mu_s (v = c (t - t_b)^2 / 2M) and one
        # check period
        t_switch = first_breakaway_s(lying)
        lag = math.sqrt(2.0 * mass * lying.breakaway_speed_m_per_s / rate)
        assert BREAKAWAY_S - 0.01 <= t_switch <= (BREAKAWAY_S + lag + FRICTION_CHECK_PERIOD_S
                                                  + 1e-9)
        assert [s.sticking for s in lying.switches] == [False]
    expected = _coulomb_speed(kinetic_N=kinetic_N, static_N=ratio * kinetic_N, rate=rate,
                              mass_kg=mass, t_break_s=BREAKAWAY_S, t_switch_s=t_switch)
    assert v_end == pytest.approx(expected, rel=0.03)
    assert x_end > 0.0


def test_static_friction_holds_a_pull_kinetic_friction_would_not() -> None:
    # the pull reaches 1.2 k M g at END_S, beyond kinetic friction (with r = 1 the strip slides
    # from k M g on: the test above) but within static friction at r = 1.5: the strip must not
    # move beyond the solver's creep
    _, _, _, x_static, v_static, lying = _pulled(ratio=1.5, breakaway_s=END_S * 1.5 / 1.2)
    assert lying is not None and lying.switches == []
    assert abs(x_static) < 2e-4 and abs(v_static) < lying.breakaway_speed_m_per_s


def test_bad_ratio_and_speed_are_refused() -> None:
    with pytest.raises(ValueError, match="static_friction_ratio"):
        LyingFriction.for_rigs(None, None, strips=[], table_bodies=[], static_ratio=2.5,
                               breakaway_speed_m_per_s=0.002, stiffness_N_per_m=1e6)
    with pytest.raises(ValueError, match="breakaway_speed"):
        LyingFriction.for_rigs(None, None, strips=[], table_bodies=[], static_ratio=1.2,
                               breakaway_speed_m_per_s=0.0, stiffness_N_per_m=1e6)


def test_t1_drags_the_lying_part_free_t2_keeps_it_sticking() -> None:
    """With mu_s = 1.5 k, the study's material 2 at 150 kPa (held by both): T1 (method A) breaks
    the lying part away once its lift has begun (the paper's drag), T2 (method D) never (its path
    keeps the lying part at rest, so the static coefficient is never reached)."""
    from dexlift.cell.lift_sim import simulate_lift
    from dexlift.cell.scenario import load_scenario

    sc = load_scenario(name="study").with_simulation(static_friction_ratio=1.5)
    runs = {m: simulate_lift(material=sc.material_of(2), method=m, pressure_kpa=150.0,
                             scenario=sc) for m in "AD"}
    a, d = runs["A"], runs["D"]
    assert a.summary["held"] and d.summary["held"]
    assert a.meta["static_friction_ratio"] == 1.5
    assert a.schedule.t_lift_start_s <= a.meta["t_breakaway_s"] < a.schedule.t_lift_end_s
    assert math.isnan(d.meta["t_breakaway_s"])
