"""The strip's stiction on the grid (``cell.grip_stiction``) against Newton and against the
creep it removes: the study's planar lift of material 3 with method D at 180 kPa (15 kPa above
its P_min), trial 8's placement (a T2 lift held by friction on the grid alone, f = 0.35)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pydrake.multibody.plant import ExternallyAppliedSpatialForce

from dexlift.cell import kernel, lift_sim
from dexlift.cell.grip_stiction import TIE_STIFFNESS_N_PER_M, breakaways
from dexlift.cell.scenario import load_scenario
from dexlift.cell.study_trials import nominal_path, placement_noise
from dexlift.planning.errors import InputError

MATERIAL, METHOD, PRESSURE_KPA, SEED = 3, "D", 180.0, 8
G_M_PER_S2 = 9.81


def _lift(monkeypatch: pytest.MonkeyPatch, *, stiction: bool):
    base = load_scenario(name="study")
    sc = dataclasses.replace(base, simulation=dataclasses.replace(
        base.simulation, grip_stiction=stiction))
    runs: list = []

    def spy(*args, **kwargs):
        runs.append(kernel.run_rigs(*args, **kwargs))
        return runs[-1]

    monkeypatch.setattr(lift_sim, "run_rigs", spy)
    result = lift_sim.simulate_lift(
        material=sc.material_of(MATERIAL), method=METHOD, pressure_kpa=PRESSURE_KPA, seed=SEED,
        scenario=sc, path=nominal_path(sc, MATERIAL, METHOD, placement_noise(sc, SEED)[0]),
        options=lift_sim.LiftOptions(stop_when_dropped=False, visuals=False))
    return result, runs[-1]


@pytest.fixture(scope="module")
def lifts():
    with pytest.MonkeyPatch.context() as mp:
        tied = _lift(mp, stiction=True)
        creeping = _lift(mp, stiction=False)
    return tied, creeping


def test_the_tie_carries_what_newton_says(lifts) -> None:
    """At the end of the hold the strip hangs at rest from the vertical face: the tie's force,
    the contacts' (grid and covering) and the air's on the strip balance its weight along the
    vertical (residual within 3 % of m g), and the tie's share is the bulk of the weight."""
    (result, run), _ = lifts
    assert result.summary["held"]
    grip = run.grip
    assert grip is not None and grip.tied == [True]
    plant = run.plant
    pc = plant.GetMyContextFromRoot(run.root)
    strip = grip.strips[0]
    weight = float(np.sum(strip.mass_kg)) * G_M_PER_S2
    # the tie's force on the strip, along P -> Q
    p_WP, p_WQ, _, _ = grip._points(pc, 0)  # the tie's ends, to resolve its force in W
    u = (p_WQ - p_WP) / np.linalg.norm(p_WQ - p_WP)
    f_tie = grip.tie_force_N(pc, 0) * u
    # every contact force on the strip's links
    links = {int(b.index()) for b in strip.bodies}
    contacts = plant.get_contact_results_output_port().Eval(pc)
    f_contact = np.zeros(3)
    for k in range(contacts.num_point_pair_contacts()):
        info = contacts.point_pair_contact_info(k)
        if int(info.bodyB_index()) in links:
            f_contact += info.contact_force()
        if int(info.bodyA_index()) in links:
            f_contact -= info.contact_force()
    # the air's forces on the links (the gripper's reaction excluded)
    air: list[ExternallyAppliedSpatialForce] = run.air.forces.Eval(
        run.air.GetMyContextFromRoot(run.root))
    f_air = sum((np.asarray(ef.F_Bq_W.translational()) for ef in air
                 if int(ef.body_index) in links), np.zeros(3))
    residual = f_tie[2] + f_contact[2] + f_air[2] - weight
    assert abs(residual) < 0.03 * weight, (f_tie, f_contact, f_air, weight)
    assert abs(f_tie[2]) > 0.8 * weight


def test_no_creep_below_the_limit(lifts) -> None:
    """Tied, the gripped edge moves along the face only by the tie's elastic yield (below
    0.5 mm: the load over 500 N/m is 0.2 mm) through a 21 s lift and hold, never letting go at
    this pressure; the same lift without the tie creeps millimetres along the face at the
    contact solver's regularised-friction speed (the artefact the tie removes)."""
    (tied, run), (creeping, _) = lifts
    slide_tied = float(np.nanmax(np.abs(tied.samples["edge_slide_m"])))
    slide_creeping = float(np.nanmax(np.abs(creeping.samples["edge_slide_m"])))
    assert slide_tied < 0.5e-3
    assert breakaways(run.grip) == [] and np.isnan(tied.meta["t_grip_breakaway_s"])
    assert slide_creeping > 2e-3
    # the yield is the load over the tie's stiffness (under the strip's weight)
    weight = float(np.sum(run.grip.strips[0].mass_kg)) * G_M_PER_S2
    assert slide_tied < 1.5 * weight / TIE_STIFFNESS_N_PER_M


def test_an_overloaded_grip_lets_go() -> None:
    """Method A on material 3 at 170 kPa: T1's pre-lift pulls the strip along the face beyond
    f N_c. The tie lets go under load (the gripper still pressing the strip: N_c > 0) before
    the strip is lost in the lift, the lift records that time (``meta["t_grip_breakaway_s"]``),
    and after it the gripped edge slides along the face far beyond the tie's elastic yield
    (over 5 mm, against the 0.5 mm a tied strip moves): Coulomb's law, broken out of."""
    base = load_scenario(name="study")
    runs: list = []
    with pytest.MonkeyPatch.context() as mp:
        def spy(*args, **kwargs):
            runs.append(kernel.run_rigs(*args, **kwargs))
            return runs[-1]

        mp.setattr(lift_sim, "run_rigs", spy)
        result = lift_sim.simulate_lift(
            material=base.material_of(3), method="A", pressure_kpa=170.0, seed=0,
            scenario=base, path=nominal_path(base, 3, "A", placement_noise(base, 0)[0]),
            options=lift_sim.LiftOptions(stop_when_dropped=True, visuals=False))
    assert not result.summary["held"]
    loaded = [e for e in runs[-1].grip.events if not e.tied and e.limit_N > 0.0]
    assert loaded
    first = min(e.t_s for e in loaded)
    assert first < result.summary["t_drop_s"]
    assert result.meta["t_grip_breakaway_s"] == first == breakaways(runs[-1].grip)[0]
    df = result.samples
    assert float(np.nanmax(np.abs(df.loc[df["t_s"] > first, "edge_slide_m"]))) > 5e-3


def test_tamsi_has_no_tie() -> None:
    """TAMSI has no distance constraints: a scenario asking for it with the grip's stiction
    is refused with one line naming the field; without the stiction it loads."""
    with pytest.raises(InputError, match=r"simulation\.grip_stiction"):
        load_scenario(text="{plant_config: {discrete_contact_approximation: tamsi}}")
    sc = load_scenario(text="{plant_config: {discrete_contact_approximation: tamsi}, "
                            "simulation: {grip_stiction: false}}")
    assert not sc.simulation.grip_stiction


def test_the_tie_needs_sampled_output_ports() -> None:
    """The tie's check adds the last step's contact forces to the tie's force of that step, so
    unsampled output ports are refused with the stiction (at scenario load, and by the tie's
    builder for a plant made otherwise); without the stiction they load."""
    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
    from pydrake.systems.framework import DiagramBuilder

    with pytest.raises(InputError, match=r"plant_config\.use_sampled_output_ports"):
        load_scenario(text="{plant_config: {use_sampled_output_ports: false}}")
    sc = load_scenario(text="{plant_config: {use_sampled_output_ports: false}, "
                            "simulation: {grip_stiction: false}}")
    assert not sc.plant_config.use_sampled_output_ports
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.002,
                                                      use_sampled_output_ports=False),
                                 DiagramBuilder())
    from dexlift.cell.grip_stiction import add_grip_tie

    with pytest.raises(ValueError, match="use_sampled_output_ports"):
        add_grip_tie(plant, strip=None, gripper_body=None)  # type: ignore[arg-type]
