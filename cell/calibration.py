"""The calibration of the air-force laws: TWO constants, both fitted on material 2 alone.

1. ``flow_scale`` kappa (``cell.air_laws`` law 1): the smallest, to ``rel_tol``, at which method
   D (T2 + G2) lifts material 2 at 105 kPa (the paper's minimum pressure for D), by geometric
   bisection. D binds in the grasp (the strip's end drawn up across the 5 mm gap), which the
   rim-opening weight does not touch (the strip is parallel to the face there and tangent to it
   at A in the lift), so kappa is fitted first.
2. ``rim_opening_weight`` beta (law 4): with that kappa, the largest, to ``abs_tol``, at which
   method A (T1 + G1) still lifts material 2 at 125 kPa (the paper's minimum for A), by
   bisection on [0, 1]. A binds in the lift (its pre-lift peels the strip at A and drags the
   lying part), where beta sets how much of the peel's rim opening depressurises the face.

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
from dexlift.planning.materials import material

CALIBRATION_MATERIAL = 2
FLOW_METHOD = "D"
FLOW_PRESSURE_KPA = 105.0
"""The paper's figure kappa is fitted to: method D lifts material 2 at 105 kPa."""
RIM_METHOD = "A"
RIM_PRESSURE_KPA = 125.0
"""The paper's figure beta is fitted to: method A lifts material 2 at 125 kPa."""


def lift_succeeds(*, constants: PneumaticConstants, method: str, pressure_kpa: float,
                  scenario: Scenario) -> bool:
    """Whether ``method`` lifts and holds material 2 at ``pressure_kpa`` with these constants."""
    result = simulate_lift(material=material(CALIBRATION_MATERIAL), method=method,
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
              rim_bracket: tuple[float, float] = (0.0, 1.0), abs_tol: float = 0.02,
              ) -> Calibration:
    """Fits kappa, then beta (module docstring).

    Args:
        scenario: the simulation settings (default ``calibration_scenario()``).
        estimates: a-priori constants of ``PneumaticConstants`` replaced by name (default none).
        flow_bracket: kappa's bracket: D must fail at its low end and lift at its high end.
        rel_tol: kappa's bisection stops when hi / lo <= 1 + this.
        rim_bracket: beta's bracket in [0, 1]: A must lift at its low end (if it lifts at the
            high end, beta is the high end).
        abs_tol: beta's bisection stops when hi - lo <= this.

    Raises:
        NoResultError: a bracket does not hold (D lifts at the low kappa or fails at the high
            one; A fails at 125 kPa even with beta = 0, the local-gap law).
    """
    sc = scenario or calibration_scenario()
    base = dict(estimates or {})
    flow_trials: list[tuple[float, bool]] = []
    rim_trials: list[tuple[float, bool]] = []

    def d_lifts(kappa: float) -> bool:
        ok = lift_succeeds(constants=PneumaticConstants(**{**base, "flow_scale": kappa,
                                                           "rim_opening_weight": 1.0}),
                           method=FLOW_METHOD, pressure_kpa=FLOW_PRESSURE_KPA, scenario=sc)
        flow_trials.append((kappa, ok))
        return ok

    lo, hi = flow_bracket
    if not d_lifts(hi):
        raise NoResultError(f"method D fails on material 2 at {FLOW_PRESSURE_KPA:g} kPa even at "
                            f"flow scale {hi:g}: raise the bracket")
    if d_lifts(lo):
        raise NoResultError(f"method D already lifts material 2 at flow scale {lo:g}: lower "
                            "the bracket")
    while hi / lo > 1.0 + rel_tol:
        mid = float(np.sqrt(lo * hi))
        lo, hi = (lo, mid) if d_lifts(mid) else (mid, hi)
    kappa = hi

    def a_lifts(beta: float) -> bool:
        ok = lift_succeeds(constants=PneumaticConstants(**{**base, "flow_scale": kappa,
                                                           "rim_opening_weight": beta}),
                           method=RIM_METHOD, pressure_kpa=RIM_PRESSURE_KPA, scenario=sc)
        rim_trials.append((beta, ok))
        return ok

    b_lo, b_hi = rim_bracket
    if a_lifts(b_hi):
        beta = b_hi
    else:
        if not a_lifts(b_lo):
            raise NoResultError(f"method A fails on material 2 at {RIM_PRESSURE_KPA:g} kPa even "
                                f"at rim-opening weight {b_lo:g}: lower the bracket")
        while b_hi - b_lo > abs_tol:
            mid = 0.5 * (b_lo + b_hi)
            b_lo, b_hi = (mid, b_hi) if a_lifts(mid) else (b_lo, mid)
        beta = b_lo
    return Calibration(flow_scale=kappa, rim_opening_weight=beta,
                       flow_trials=tuple(flow_trials), rim_trials=tuple(rim_trials))
