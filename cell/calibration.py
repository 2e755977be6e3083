"""The calibration of the air-force laws: TWO constants, both fitted on material 2 alone.

1. ``flow_scale`` kappa (``cell.air_laws`` law 1): the smallest, to ``rel_tol``, at which method
   D (T2 + G2) lifts material 2 at 105 kPa (the paper's minimum pressure for D), by geometric
   bisection. On the seed the calibration runs, D is limited by the grasp (the strip's end
   drawn up across the 5 mm gap), where beta acts only through the rising end's rim gaps.
2. ``rim_opening_weight`` beta (law 4): with that kappa, the largest, to ``abs_tol`` (0.005), at
   which method A (T1 + G1) still lifts material 2 at 125 kPa (the paper's minimum for A), by
   bisection on [0, 1]. A binds in the lift (its pre-lift peels the strip at A and drags the
   lying part), where beta sets how much of the peel's rim opening depressurises the face.
3. The two are refitted in turn until neither moves (``calibrate``'s ``rounds``).

The result is stored in one place, ``cell.air_laws.CALIBRATION``, with the trials that gave it;
nothing is keyed by material or method (every other material, and methods B and C, are
predictions). ``dexlift calibrate`` runs it; ``calibrate(estimates=...)`` redoes it with other
a-priori estimates (the sensitivity study).
"""

from __future__ import annotations

import numpy as np

from dexlift.cell.air_laws import Calibration, PneumaticConstants
from dexlift.cell.lift_sim import LiftOptions, simulate_lift
from dexlift.cell.scenario import Scenario
from dexlift.planning.errors import NoResultError

CALIBRATION_MATERIAL = 2
FLOW_METHOD = "D"
FLOW_PRESSURE_KPA = 105.0
"""The paper's figure kappa is fitted to: method D lifts material 2 at 105 kPa."""
RIM_METHOD = "A"
RIM_PRESSURE_KPA = 125.0
"""The paper's figure beta is fitted to: method A lifts material 2 at 125 kPa."""


def lift_succeeds(*, constants: PneumaticConstants, method: str, pressure_kpa: float,
                  scenario: Scenario) -> bool:
    """Whether ``method`` lifts and holds material 2 (as the scenario has it: its strip length
    and bending-rigidity scale) at ``pressure_kpa`` with these constants."""
    result = simulate_lift(material=scenario.material_of(CALIBRATION_MATERIAL), method=method,
                           pressure_kpa=pressure_kpa, scenario=scenario, constants=constants,
                           options=LiftOptions(stop_when_dropped=True, visuals=False))
    return bool(result.summary["held"])


def calibration_scenario() -> Scenario:
    """The calibration's scenario: the shipped ``study`` one (20 links, 50 Hz judging), the
    strip where the study's trials put it on average."""
    from dexlift.cell.scenario import load_scenario

    return load_scenario(name="study")


def calibrate(*, scenario: Scenario | None = None, estimates: dict[str, float] | None = None,
              flow_bracket: tuple[float, float] = (1.0, 8.0), rel_tol: float = 0.02,
              rim_bracket: tuple[float, float] = (0.0, 1.0), abs_tol: float = 0.005,
              rounds: int = 3, beta_start: float = 1.0) -> Calibration:
    """Fits kappa, then beta, and again until neither moves (module docstring).

    kappa is fitted with beta = ``beta_start`` first, then beta with that kappa; since beta also
    shapes the grasp (the rising end's rim gaps), kappa is refitted with the new beta (bisection
    within a factor 1.25 of the last value) and beta with the new kappa, until a round changes kappa
    by at most ``rel_tol`` and beta by at most ``abs_tol`` (at most ``rounds`` rounds).

    Args:
        scenario: the simulation settings (default ``calibration_scenario()``); its
            ``air_constants`` (other than the two fitted here) are the estimates used.
        estimates: further a-priori constants of ``PneumaticConstants`` replaced by name.
        flow_bracket: kappa's first bracket: D must fail at its low end and lift at its high end.
        rel_tol: kappa's bisection stops when hi / lo <= 1 + this.
        rim_bracket: beta's bracket in [0, 1]: A must lift at its low end (if it lifts at the
            high end, beta is the high end).
        abs_tol: beta's bisection stops when hi - lo <= this.
        rounds: the most rounds of the two fits.
        beta_start: the rim-opening weight the first kappa fit runs with.

    Raises:
        NoResultError: a bracket does not hold (D lifts at the low kappa or fails at the high
            one; A fails at 125 kPa at the low beta).
    """
    sc = scenario or calibration_scenario()
    fitted = ("flow_scale", "rim_opening_weight")
    base = {**{k: v for k, v in sc.air_constants.items() if k not in fitted},
            **(estimates or {})}
    flow_trials: list[tuple[float, bool]] = []
    rim_trials: list[tuple[float, bool]] = []

    def lifts(method: str, pressure_kpa: float, kappa: float, beta: float) -> bool:
        return lift_succeeds(constants=PneumaticConstants(
            **{**base, "flow_scale": kappa, "rim_opening_weight": beta}), method=method,
            pressure_kpa=pressure_kpa, scenario=sc)

    def d_lifts(kappa: float, beta: float) -> bool:
        ok = lifts(FLOW_METHOD, FLOW_PRESSURE_KPA, kappa, beta)
        flow_trials.append((kappa, ok))
        return ok

    def a_lifts(kappa: float, beta: float) -> bool:
        ok = lifts(RIM_METHOD, RIM_PRESSURE_KPA, kappa, beta)
        rim_trials.append((beta, ok))
        return ok

    beta = beta_start
    kappa = _fit_kappa(d_lifts, beta, flow_bracket, rel_tol)
    beta = _fit_beta(a_lifts, kappa, rim_bracket, abs_tol)
    for _ in range(rounds - 1):
        k_new = _fit_kappa(d_lifts, beta, (kappa / 1.25, kappa * 1.25), rel_tol)
        b_new = _fit_beta(a_lifts, k_new, rim_bracket, abs_tol)
        done = abs(np.log(k_new / kappa)) <= np.log1p(rel_tol) and abs(b_new - beta) <= abs_tol
        kappa, beta = k_new, b_new
        if done:
            break
    return Calibration(flow_scale=kappa, rim_opening_weight=beta,
                       flow_trials=tuple(flow_trials), rim_trials=tuple(rim_trials))


def _fit_kappa(d_lifts, beta: float, bracket: tuple[float, float], rel_tol: float) -> float:
    """The smallest kappa in ``bracket`` (to ``rel_tol``) at which D lifts, with this beta."""
    lo, hi = bracket
    if not d_lifts(hi, beta):
        raise NoResultError(f"method D fails on material 2 at {FLOW_PRESSURE_KPA:g} kPa even at "
                            f"flow scale {hi:g}: raise the bracket")
    if d_lifts(lo, beta):
        raise NoResultError(f"method D already lifts material 2 at flow scale {lo:g}: lower "
                            "the bracket")
    while hi / lo > 1.0 + rel_tol:
        mid = float(np.sqrt(lo * hi))
        lo, hi = (lo, mid) if d_lifts(mid, beta) else (mid, hi)
    return hi


def _fit_beta(a_lifts, kappa: float, bracket: tuple[float, float], abs_tol: float) -> float:
    """The largest beta in ``bracket`` (to ``abs_tol``) at which A still lifts, with this
    kappa."""
    b_lo, b_hi = bracket
    if a_lifts(kappa, b_hi):
        return b_hi
    if not a_lifts(kappa, b_lo):
        raise NoResultError(f"method A fails on material 2 at {RIM_PRESSURE_KPA:g} kPa even at "
                            f"rim-opening weight {b_lo:g}: lower the bracket")
    while b_hi - b_lo > abs_tol:
        mid = 0.5 * (b_lo + b_hi)
        b_lo, b_hi = (mid, b_hi) if a_lifts(kappa, mid) else (b_lo, mid)
    return b_lo
