"""The sensitivity study's pieces, and (slow) the trend it asks about at the nominal values."""

import pytest

from dexlift.cell.air_laws import PneumaticConstants
from dexlift.cell.executors import make_executor
from dexlift.cell.sensitivity import ESTIMATES, MATERIALS, estimate_value, variant_row


def test_each_estimate_is_a_constant_of_the_laws_and_scales_as_asked():
    nominal = PneumaticConstants()
    for name in ESTIMATES:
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
