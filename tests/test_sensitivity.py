"""The sensitivity study's pieces, and (slow) the trend it asks about at the nominal values."""

import pytest

from dexlift.cell.air_laws import PneumaticConstants
from dexlift.cell.executors import make_executor
from dexlift.cell.sensitivity import (
    ESTIMATES,
    MATERIALS,
    SCENARIO_ESTIMATES,
    estimate_value,
    scenario_variant,
    variant_row,
)


def test_each_estimate_is_a_constant_of_the_laws_and_scales_as_asked():
    nominal = PneumaticConstants()
    for name in ESTIMATES:
        if name in SCENARIO_ESTIMATES:
            assert estimate_value(name, 1.5) == {}
            continue
        for factor in (0.5, 1.5):
            (key, value), = estimate_value(name, factor).items()
            assert hasattr(nominal, key)
            if name == "g2_kept_fraction":
                assert 1.0 - value == pytest.approx(factor * (1.0 - nominal.g2_redirected_fraction))
            else:
                assert value == pytest.approx(factor * getattr(nominal, key))


@pytest.mark.slow
def test_nominal_trend_a_above_d_on_every_material():
    """At the nominal estimates, recalibrated, method A needs more supply pressure than D on
    materials 1, 3 and 4 (two confirmations per search)."""
    with make_executor(workers=2, scheduler=None) as ex:
        row = variant_row(name="nominal", factor=1.0, executor=ex, confirm=2, base_seed=0)
    for n in MATERIALS:
        assert row[f"P_A_{n}"] > row[f"P_D_{n}"], (n, row)
    assert row["A_above_D_all"]


def test_a_variant_is_recorded_in_its_scenario(tmp_path):
    """The scenario's air_constants carry a variant's constants into every lift and back from
    its record; an unknown constant is refused naming it."""
    import dataclasses

    from dexlift.cell.scenario import load_scenario, save_resolved
    from dexlift.planning.errors import InputError

    sc = dataclasses.replace(load_scenario(name="study"),
                             air_constants={"grid_standoff_m": 1.5e-3, "flow_scale": 2.5})
    save_resolved(sc, tmp_path / "r.csv")
    back = load_scenario(filename=tmp_path / "r.csv.scenario.yaml")
    assert back.air_constants == sc.air_constants
    assert (back.air().grid_standoff_m, back.air().flow_scale) == (1.5e-3, 2.5)
    with pytest.raises(InputError, match=r"air_constants\.foo"):
        load_scenario(name="study", text="{air_constants: {foo: 1.0}}")


def test_scenario_estimates_change_the_strip_and_the_paths():
    """bending_rigidity scales every material's rigidity (and nothing else of it); C moves the
    face along the strip: the catenary length is L = strip - C - D (paper Fig. 3): T1's centre
    TCP starts at L + D/2, T2's A ends at height L."""
    import dataclasses

    from dexlift.cell.lift_sim import method_path
    from dexlift.cell.scenario import load_scenario
    from dexlift.planning.geometry import FACE_DIAMETER_M
    from dexlift.planning.methods import method

    sc = load_scenario(name="study")
    stiff = scenario_variant(sc, "bending_rigidity", 1.5)
    for n in (1, 2, 3, 4):
        m0, m1 = sc.material_of(n), stiff.material_of(n)
        assert m1.bending_rigidity_Nm == pytest.approx(1.5 * m0.bending_rigidity_Nm)
        assert dataclasses.replace(m1, bending_rigidity_Nm=m0.bending_rigidity_Nm) == m0
    long_c = scenario_variant(sc, "edge_offset_C", 1.5)
    assert long_c.edge_offset_m == pytest.approx(1.5 * sc.edge_offset_m)
    m = sc.material_of(2)
    for variant in (sc, long_c):
        L = m.length_m - variant.edge_offset_m - FACE_DIAMETER_M
        t2 = method_path(variant, m, method("D")).waypoints  # the shifted TCP is A
        assert t2["z_strip_m"].iloc[-1] == pytest.approx(L, abs=1e-9)  # A ends at height L
        t1 = method_path(variant, m, method("A")).waypoints
        assert t1["x_strip_m"].iloc[0] == pytest.approx(L + 0.5 * FACE_DIAMETER_M, abs=1e-9)
    assert scenario_variant(sc, "grid_standoff_m", 1.5) == sc


def test_static_friction_variant_sets_the_ratio_itself_and_no_air_constant():
    """A static-friction row's factor is r = mu_s / mu_k itself (its nominal, 1, is one
    coefficient) and changes nothing but that setting."""
    import dataclasses

    from dexlift.cell.scenario import load_scenario
    from dexlift.cell.sensitivity import STATIC_FRICTION

    sc = load_scenario(name="study")
    variant = scenario_variant(sc, STATIC_FRICTION, 1.25)
    assert variant.simulation.static_friction_ratio == 1.25
    assert sc.simulation.static_friction_ratio == 1.0
    assert dataclasses.replace(variant, simulation=sc.simulation) == sc
    assert estimate_value(STATIC_FRICTION, 1.25) == {}
