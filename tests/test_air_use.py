"""Air and energy per lift (``cell.air_use``), checked against independent hand computations.

Oracles: the nozzle's mass flow from the isentropic energy equation (exit temperature,
density and velocity; the sonic state when choked), not from the model's psi form; closed
forms for a constant pressure; a numerical quadrature of the valve ramp; a short real lift's
own samples; a quasi-static study's table.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import quad

from dexlift.cell.air_laws import PneumaticConstants, calibrated_constants
from dexlift.cell.air_use import (
    AIR_FIELDS,
    air_used,
    compression_power_W,
    nominal_lift_air,
    normal_flow_l_per_min,
)

C = calibrated_constants()
RHO_N = 101_325.0 / (287.05 * 273.15)  # DIN 1343: 0 deg C, 101.325 kPa
EXAMPLE_MATERIAL = (Path(__file__).resolve().parents[1] / "models" / "materials" / "examples"
                    / "wool_felt.yaml")


def hand_mass_flow(pressure_kpa: float, c: PneumaticConstants = C) -> float:
    """Isentropic nozzle, by the energy equation: the exit expands to p_atm (or, choked, to
    the sonic state), T_e = T0 (p_e / P0)^((g - 1) / g), v_e = sqrt(2 cp (T0 - T_e)),
    mdot = kappa C_d A p_e / (R T_e) v_e (kappa: the calibrated flow scale, law 1)."""
    g, R, T0 = c.gamma, c.R_air_J_per_kgK, c.T0_K
    P0 = c.p_atm_Pa + pressure_kpa * 1e3
    p_star = P0 * (2.0 / (g + 1.0)) ** (g / (g - 1.0))
    p_e = max(c.p_atm_Pa, p_star)
    T_e = T0 * (p_e / P0) ** ((g - 1.0) / g)
    v_e = math.sqrt(2.0 * g / (g - 1.0) * R * (T0 - T_e))
    return (c.flow_scale * c.nozzle_cd * math.pi * c.nozzle_radius_m**2 * p_e / (R * T_e)
            * v_e)


def hand_nl_per_min(pressure_kpa: float) -> float:
    return hand_mass_flow(pressure_kpa) / RHO_N * 60_000.0


def hand_power_W(pressure_kpa: float) -> float:
    P_abs = C.p_atm_Pa + pressure_kpa * 1e3
    return hand_mass_flow(pressure_kpa) * C.R_air_J_per_kgK * C.T0_K * math.log(
        P_abs / C.p_atm_Pa)


@pytest.mark.parametrize("pressure_kpa, choked", [(40.0, False), (150.0, True)])
def test_normal_flow_is_the_isentropic_nozzle_in_normal_litres(pressure_kpa, choked):
    P0 = C.p_atm_Pa + pressure_kpa * 1e3
    assert (C.p_atm_Pa / P0 < 0.528) == choked
    assert normal_flow_l_per_min(pressure_kpa, C) == pytest.approx(
        hand_nl_per_min(pressure_kpa), rel=1e-9)
    if choked:  # the textbook choked flow: C_d A P0 sqrt(g / (R T0)) (2 / (g + 1))^3
        g = C.gamma
        choked_mdot = (C.flow_scale * C.nozzle_cd * math.pi * C.nozzle_radius_m**2 * P0
                       * math.sqrt(g / (C.R_air_J_per_kgK * C.T0_K))
                       * (2.0 / (g + 1.0)) ** ((g + 1.0) / (2.0 * (g - 1.0))))
        assert hand_mass_flow(pressure_kpa) == pytest.approx(choked_mdot, rel=1e-12)
    assert normal_flow_l_per_min(0.0, C) == 0.0 and compression_power_W(0.0, C) == 0.0


def test_normal_density_is_din_1343():
    assert abs(RHO_N - 1.2922) < 2e-4  # DIN 1343's dry air, kg/m^3


def test_air_and_energy_at_a_constant_pressure_are_the_closed_forms():
    P, T = 150.0, 3.7
    t = np.sort(np.concatenate([[0.0, T], np.random.default_rng(1).uniform(0.0, T, 40)]))
    use = air_used(t, np.full_like(t, P), C)
    assert use.air_NL == pytest.approx(hand_nl_per_min(P) / 60.0 * T, rel=1e-9)
    assert use.energy_kJ == pytest.approx(hand_power_W(P) * T / 1e3, rel=1e-9)
    # before the valve opens: no air
    assert air_used(t, np.zeros_like(t), C).air_NL == 0.0


def test_nominal_lift_air_with_and_without_the_valve_ramp():
    P, T = 120.0, 16.5
    flow_s = hand_nl_per_min(P) / 60.0
    no_ramp = dataclasses.replace(C, valve_ramp_s=0.0)
    assert nominal_lift_air(P, T, no_ramp).air_NL == pytest.approx(flow_s * T, rel=1e-9)
    ramp = C.valve_ramp_s
    ramp_air, _ = quad(lambda s: hand_nl_per_min(P * s / ramp) / 60.0, 0.0, ramp, limit=200)
    ramp_energy, _ = quad(lambda s: hand_power_W(P * s / ramp), 0.0, ramp, limit=200)
    use = nominal_lift_air(P, T, C)
    assert use.air_NL == pytest.approx(flow_s * (T - ramp) + ramp_air, rel=1e-6)
    assert use.energy_kJ == pytest.approx(
        (hand_power_W(P) * (T - ramp) + ramp_energy) / 1e3, rel=1e-6)
    assert flow_s * (T - ramp) < use.air_NL < flow_s * T
    assert math.isnan(nominal_lift_air(math.inf, T, C).air_NL)


def test_a_short_lift_reports_the_air_of_its_own_samples():
    from dexlift.cell.lift_sim import simulate_lift
    from dexlift.cell.scenario import Scenario
    from dexlift.planning.materials import material
    from dexlift.planning.paths import LiftPath, lift_path

    m = material(2)
    base = lift_path("T2", strip_length_m=m.length_m, k=m.k_covering, thickness_m=m.thickness_m)
    short = LiftPath(method="T2", tcp="shifted", waypoints=base.waypoints.iloc[:40])
    P = 150.0
    r = simulate_lift(material=m, method="C", pressure_kpa=P, path=short, seed=3,
                      scenario=Scenario().with_simulation(num_links=10, hold_s=0.2))
    s, df = r.summary, r.samples
    assert set(AIR_FIELDS) <= set(s)
    flow_s = hand_nl_per_min(P) / 60.0
    assert s["air_flow_NL_per_min"] == pytest.approx(hand_nl_per_min(P), rel=1e-9)
    hand = np.trapezoid([hand_nl_per_min(p) / 60.0 for p in df.supply_kpa], df.t_s)
    assert s["air_per_lift_NL"] == pytest.approx(hand, rel=1e-9)
    energy = np.trapezoid([hand_power_W(p) for p in df.supply_kpa], df.t_s) / 1e3
    assert s["compression_energy_per_lift_kJ"] == pytest.approx(energy, rel=1e-9)
    on_s = r.schedule.t_end_s - r.schedule.t_air_on_s
    assert flow_s * (on_s - C.valve_ramp_s) < s["air_per_lift_NL"] < flow_s * on_s


def _qs_results(scenario, materials, methods):
    from dexlift.cell.pressure_study import SearchSpec, search_task
    from dexlift.cell.study_trials import TrialModel, quasi_static_hold, quasi_static_trial

    qs = TrialModel(quasi_static_trial, quasi_static_hold)
    return [search_task(scenario, SearchSpec(n, m, "bisect", 2), qs)
            for n in materials for m in methods]


def _estimates(results):
    return {(r.material, r.method): float("nan") for r in results}


def test_the_study_table_reports_air_and_savings_against_a(tmp_path):
    from dexlift.cell.cli.pressure_cmd import study_table, write_study
    from dexlift.cell.scenario import load_scenario

    scenario = load_scenario(name="study")
    results = _qs_results(scenario, [2, 4], "ABCD")
    table = study_table(results, _estimates(results), scenario=scenario)
    new = ["air_on_s", *AIR_FIELDS, "air_saving_vs_A_pct", "energy_saving_vs_A_pct"]
    assert set(new) <= set(table.columns)
    sim = scenario.simulation
    for row in table.itertuples():
        P, on_s = row.p_min_kpa, row.air_on_s
        assert on_s > sim.grasp_s + sim.hold_s  # the lift itself takes time
        assert row.air_flow_NL_per_min == pytest.approx(hand_nl_per_min(P), rel=1e-9)
        flow_s = hand_nl_per_min(P) / 60.0
        assert flow_s * (on_s - C.valve_ramp_s) < row.air_per_lift_NL < flow_s * on_s
        a = table[(table.material == row.material) & (table.method == "A")].iloc[0]
        assert row.air_saving_vs_A_pct == pytest.approx(
            100.0 * (1.0 - row.air_per_lift_NL / a.air_per_lift_NL), abs=1e-9)
        assert row.energy_saving_vs_A_pct == pytest.approx(100.0 * (
            1.0 - row.compression_energy_per_lift_kJ / a.compression_energy_per_lift_kJ),
            abs=1e-9)
    a_rows = table[table.method == "A"]
    assert (a_rows.air_saving_vs_A_pct == 0.0).all()
    assert (a_rows.energy_saving_vs_A_pct == 0.0).all()
    # against A on the same schedule (B: T1 too), a lower pressure saves air and energy and an
    # equal one saves nothing; the flow and the work per litre both grow with the pressure
    a_of = table[table.method == "A"].set_index("material")
    same = table[(table.method == "B")]
    for row in same.itertuples():
        a = a_of.loc[row.material]
        assert row.air_on_s == pytest.approx(a.air_on_s)
        if row.p_min_kpa < a.p_min_kpa:
            assert row.air_saving_vs_A_pct > 0 and row.energy_saving_vs_A_pct > 0
        elif row.p_min_kpa == a.p_min_kpa:
            assert row.air_saving_vs_A_pct == 0 and row.energy_saving_vs_A_pct == 0
    assert (same.p_min_kpa < a_of.loc[same.material].p_min_kpa.to_numpy()).any()
    out = tmp_path / "results.csv"
    written = write_study(out, results, _estimates(results), protocol="bisect", confirm=2,
                          model="quasi-static", scenario=scenario)
    pd.testing.assert_frame_equal(pd.read_csv(out)[new], written[new], rtol=1e-5)
    assert out.with_suffix(".png").read_bytes()[:4] == b"\x89PNG"


def test_the_study_table_without_a_or_with_an_infinite_minimum_is_nan(tmp_path):
    from dexlift.cell.cli.pressure_cmd import study_table, write_study
    from dexlift.cell.scenario import load_scenario

    scenario = load_scenario(name="study")
    results = _qs_results(scenario, [4], "CD")
    table = study_table(results, _estimates(results), scenario=scenario)
    assert table.air_per_lift_NL.notna().all() and table.air_saving_vs_A_pct.isna().all()
    write_study(tmp_path / "results.csv", results, _estimates(results), protocol="bisect",
                confirm=2, model="quasi-static", scenario=scenario)  # the chart copes
    results = _qs_results(scenario, [4], "AD")
    results[0] = dataclasses.replace(results[0], p_min_kpa=math.inf)
    table = study_table(results, _estimates(results), scenario=scenario)
    assert table[list(AIR_FIELDS)].iloc[0].isna().all()
    assert table.air_saving_vs_A_pct.isna().all()


def test_the_study_table_of_a_user_material():
    from dexlift.cell.cli.pressure_cmd import study_table
    from dexlift.cell.scenario import load_scenario

    scenario = dataclasses.replace(load_scenario(name="study"),
                                   material_file=str(EXAMPLE_MATERIAL))
    results = _qs_results(scenario, [None], "AD")
    assert all(isinstance(r.material, str) for r in results)
    table = study_table(results, _estimates(results), scenario=scenario)
    assert table.air_per_lift_NL.notna().all()
    assert table.set_index("method").air_saving_vs_A_pct["A"] == 0.0
    # without the scenario that names it, the material is unknown: NaN, not another's air
    assert study_table(results, _estimates(results)).air_per_lift_NL.isna().all()


def test_a_run_stopped_after_a_drop_counts_the_air_up_to_its_stop():
    from dexlift.cell.lift_sim import LiftOptions, simulate_lift
    from dexlift.cell.scenario import Scenario
    from dexlift.planning.materials import material
    from dexlift.planning.paths import LiftPath, lift_path

    m = material(2)
    base = lift_path("T2", strip_length_m=m.length_m, k=m.k_covering, thickness_m=m.thickness_m)
    short = LiftPath(method="T2", tcp="shifted", waypoints=base.waypoints.iloc[:40])
    P = 5.0  # far too low: the strip is never grasped
    r = simulate_lift(material=m, method="C", pressure_kpa=P, path=short, seed=3,
                      scenario=Scenario().with_simulation(num_links=10, hold_s=0.2),
                      options=LiftOptions(stop_when_dropped=True, visuals=False))
    s, t_on = r.summary, r.schedule.t_air_on_s
    assert s["dropped"] and s["t_stopped_s"] < r.schedule.t_end_s
    flow_s = hand_nl_per_min(P) / 60.0
    t_last = float(r.samples.t_s.iloc[-1])
    assert flow_s * (t_last - t_on - C.valve_ramp_s) < s["air_per_lift_NL"]
    assert s["air_per_lift_NL"] < flow_s * (s["t_stopped_s"] - t_on)
