"""Sensitivity of the predictions to the a-priori estimates (issue 13, item 8).

For each estimate in ``ESTIMATES`` (a constant of ``cell.air_laws.PneumaticConstants``, or one
of the two ``SCENARIO_ESTIMATES``), at -50 % and +50 % of its value: the calibration is redone
with it (``cell.calibration.calibrate``: kappa from D on material 2 at 105 kPa with the
nominal beta, then beta from A at 125 kPa; one round, where the nominal calibration took three
to settle: its second round moved kappa by 4 % and beta by 0.03), then methods A and D are
searched on materials 1, 3 and 4 (``cell.pressure_study``, bisect, the same seeds as the
nominal row), and the row reports both constants, each P_min and A's excess over D. The
question: does the trend (A above D on every material; the A-over-D rank) survive, and how far do
the reductions move? Every variant is recorded in its scenario: the air-law ones in its
``air_constants``, the others in their own fields.

What is varied and how (the estimates the issue names that live in the air laws):
``grid_standoff_m`` (g_s), ``exit_gap_m`` (h_e, the rim jet's thickness),
``uncovered_gap_m`` (law 4's gap of an uncovered sector), ``permeance_ref_m_per_sPa``
(the fabrics' permeance), ``drag_coefficient``, ``turbulence_intensity``, ``jet_spread_tan``
and ``vibration_rate_hz`` (the jet and its vibration), and G2's kept outflow
1 - ``g2_redirected_fraction`` (varied as the kept share, 0.1 +-50 %).
Two estimates outside the air laws, varied through the scenario (``SCENARIO_ESTIMATES``):
every material's bending rigidity (``Scenario.bending_rigidity_scale``: all four rigidities are
estimates, placed in or near the measured denim range, ``models/materials/README.md``) and C,
the strip's overhang beyond the face (``Scenario.edge_offset_m``, 5 mm). C's +-50 % (2.5 and
7.5 mm) is below the strip's 10 mm links at the gripped edge: it moves the face against the
link centres by a quarter link, so the row resolves it only at that granularity (and through
L = strip - C - D). Not varied: the face diameter D (50 mm, an estimate): it is the gripper
model's geometry (the SDF, the shifted TCP, the face weight table), not a setting of a
scenario.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable

import numpy as np
import pandas as pd

from dexlift.cell.air_laws import CALIBRATION, PneumaticConstants
from dexlift.cell.calibration import calibrate, calibration_scenario
from dexlift.cell.pressure_study import run_study, study_specs
from dexlift.cell.scenario import Scenario
from dexlift.planning.errors import NoResultError

SCENARIO_ESTIMATES = ("bending_rigidity", "edge_offset_C")
"""The estimates varied through the scenario: bending rigidity (all materials' times the
factor) and C."""
ESTIMATES = ("grid_standoff_m", "exit_gap_m", "uncovered_gap_m", "permeance_ref_m_per_sPa",
             "drag_coefficient", "turbulence_intensity", "g2_kept_fraction",
             *SCENARIO_ESTIMATES, "jet_spread_tan", "vibration_rate_hz")
"""The varied estimates (``g2_kept_fraction`` is 1 - ``g2_redirected_fraction``)."""
STATIC_FRICTION = "static_friction_ratio"
"""The row name of a static-friction variant (``static_friction_rows``): its ``factor`` is
r = mu_s / mu_k itself (the nominal, r = 1, is one coefficient, so +-50 % has no meaning)."""
FACTORS = (0.5, 1.5)
MATERIALS = (1, 3, 4)
METHODS = ("A", "D")
PAPER_A_OVER_D_PCT = {1: 35.0, 2: 19.0, 3: 76.0, 4: 65.0}
"""The paper's A over D (%), from its Fig. 11 minimum pressures."""


def scenario_variant(sc: Scenario, name: str, factor: float) -> Scenario:
    """The scenario with a ``SCENARIO_ESTIMATES`` estimate at ``factor`` x its value, or, for
    ``STATIC_FRICTION``, with mu_s / mu_k = ``factor`` itself (other names: the scenario
    unchanged)."""
    if name == STATIC_FRICTION:
        return sc.with_simulation(static_friction_ratio=factor)
    if name == "bending_rigidity":
        return dataclasses.replace(sc, bending_rigidity_scale=sc.bending_rigidity_scale * factor)
    if name == "edge_offset_C":
        return dataclasses.replace(sc, edge_offset_m=sc.edge_offset_m * factor)
    return sc


def estimate_value(name: str, factor: float) -> dict[str, float]:
    """The air-law constants that set estimate ``name`` to ``factor`` x its value (none for
    the ``SCENARIO_ESTIMATES`` and ``STATIC_FRICTION``)."""
    if name in SCENARIO_ESTIMATES or name == STATIC_FRICTION:
        return {}
    nominal = PneumaticConstants()
    if name == "g2_kept_fraction":
        kept = (1.0 - nominal.g2_redirected_fraction) * factor
        return {"g2_redirected_fraction": 1.0 - kept}
    return {name: getattr(nominal, name) * factor}


def variant_row(*, name: str, factor: float, executor, confirm: int, base_seed: int,
                scenario: Scenario | None = None,
                flow_bracket: tuple[float, float] = (1.0, 8.0)) -> dict:
    """One row of the table: recalibrate with the estimate changed (kappa bisected in
    ``flow_bracket``), then search A and D."""
    t0 = time.perf_counter()
    estimates = {} if name == "nominal" else estimate_value(name, factor)
    sc = scenario_variant(scenario or calibration_scenario(), name, factor)
    cal = calibrate(scenario=sc, estimates=estimates, rounds=1, flow_bracket=flow_bracket,
                    beta_start=CALIBRATION.rim_opening_weight)
    air = {**estimates, "flow_scale": cal.flow_scale,
           "rim_opening_weight": cal.rim_opening_weight}
    study_sc = dataclasses.replace(sc, air_constants=air)
    specs = study_specs(materials=list(MATERIALS), methods=list(METHODS), protocol="bisect",
                        confirm=confirm, base_seed=base_seed)
    results = run_study(scenario=study_sc, specs=specs, model="planar", executor=executor)
    row: dict = {"estimate": name, "factor": factor,
                 **{f"value_{k}": v for k, v in estimates.items()},
                 **({"value_bending_rigidity_scale": sc.bending_rigidity_scale}
                    if name == "bending_rigidity" else {}),
                 **({"value_edge_offset_m": sc.edge_offset_m} if name == "edge_offset_C" else {}),
                 **({"value_static_friction_ratio": sc.simulation.static_friction_ratio}
                    if name == STATIC_FRICTION else {}),
                 "flow_scale": cal.flow_scale, "rim_opening_weight": cal.rim_opening_weight}
    p = {(r.material, r.method): r.p_min_kpa for r in results}
    for n in MATERIALS:
        pa, pd_ = p[(n, "A")], p[(n, "D")]
        row[f"P_A_{n}"], row[f"P_D_{n}"] = pa, pd_
        row[f"A_over_D_pct_{n}"] = 100.0 * (pa / pd_ - 1.0) if np.isfinite(pa + pd_) else np.nan
    row["A_above_D_all"] = all(row[f"A_over_D_pct_{n}"] > 0.0 for n in MATERIALS)
    order = sorted(MATERIALS, key=lambda n: -row[f"A_over_D_pct_{n}"])
    row["rank_1_3_4"] = " > ".join(str(n) for n in order)
    row["wall_s"] = time.perf_counter() - t0
    return row


def sensitivity_table(*, executor, confirm: int = 2, base_seed: int = 0,
                      estimates: tuple[str, ...] = ESTIMATES, nominal: bool = True,
                      static_friction_ratios: tuple[float, ...] = (),
                      progress: Callable[[pd.DataFrame], None] | None = None,
                      flow_bracket: tuple[float, float] = (1.0, 8.0)) -> pd.DataFrame:
    """The nominal row (unless ``nominal`` is False), then each estimate at each of
    ``FACTORS`` (module docstring), then a ``STATIC_FRICTION`` row for each of
    ``static_friction_ratios`` (r = mu_s / mu_k, ``cell.breakaway``); ``progress`` gets the
    table so far after each row; ``flow_bracket`` is kappa's first bracket in every row (D must
    fail at its low end and lift at its high end: a row where it does not is an error row)."""
    rows = []
    variants = [("nominal", 1.0)] if nominal else []
    variants += [(e, f) for e in estimates for f in FACTORS]
    for name, factor in variants + [(STATIC_FRICTION, r) for r in static_friction_ratios]:
        try:
            row = variant_row(name=name, factor=factor, executor=executor, confirm=confirm,
                              base_seed=base_seed, flow_bracket=flow_bracket)
        except NoResultError as err:  # the calibration's bracket fails for this variant
            row = {"estimate": name, "factor": factor, "error": str(err)}
        rows.append(row)
        if progress is not None:
            progress(pd.DataFrame(rows))
    return pd.DataFrame(rows)
