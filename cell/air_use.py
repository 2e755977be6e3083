"""The gripper's air consumption and the energy to compress it: what a production engineer
compares between methods. Pure numpy, on the supply flow law of ``cell.air_laws`` (law 1).

Quantities and assumptions (every one is used the same way by the lift summaries and the
pressure study):

- Mass flow mdot(P) = Q(P) rho_air, with Q the nozzle law's volumetric flow at ambient density
  (``air_laws.supply_flow_m3_per_s``: an isentropic nozzle, choked above about 1.9 bar
  absolute, fed at p_atm + P, T0 = 293.15 K). The gripper's only outlet is its nozzle: the
  supply line, the valve and any leak are not counted.
- Normal litres: volume at the normal conditions of **DIN 1343** (T_n = 273.15 K,
  p_n = 101.325 kPa, dry air), rho_n = p_n / (R_air T_n) = 1.2923 kg/m^3 with the model's
  R_air = 287.05 J/(kg K). NL/min = mdot / rho_n x 60 000. (ISO 8778's ANR, 20 deg C, 100 kPa,
  65 % RH, rho about 1.185 kg/m^3, gives about 9 % more litres for the same mass; not
  used.)
- Air per lift (NL): the time integral of the normal flow at the supply pressure of each
  moment, from the valve's opening (the air is off before it, and the valve ramp of law 9 is
  included) to the end of the hold, or to the last sample of a run stopped early after a drop.
  Sampled runs use the trapezoid rule over their samples (``t_s``, ``supply_kpa``).
- Compression energy per lift (kJ): the ideal **isothermal** work, at T0, to compress the air
  used from p_atm to the supply's absolute pressure p_atm + P(t):
  W = integral of mdot(P(t)) R_air T0 ln((p_atm + P(t)) / p_atm) dt.
  This is the "air power" of flowing compressed air (Cai, Kawashima & Kagawa, J. Fluids Eng.
  128(2):402-405, 2006), the least work any compressor can do. A real compressor needs about
  1 / eta_iso more, eta_iso about 0.6-0.7 for an industrial screw compressor (an ESTIMATE;
  Shi, Cai, Xu & Wang, Chin. J. Mech. Eng. 32:42, 2019, put the air-production stage's
  pneumatic efficiency at 35-75 %). The factor is NOT applied; line losses, dryers, the valve
  and leakage are not counted either.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexlift.cell.air_laws import PneumaticConstants, supply_flow_m3_per_s

FloatArray = NDArray[np.float64]

NORMAL_T_K = 273.15
"""DIN 1343 normal temperature (K)."""
NORMAL_P_PA = 101_325.0
"""DIN 1343 normal pressure (Pa)."""
RAMP_POINTS = 201
"""Trapezoid points over the valve ramp in ``nominal_lift_air`` (the flow is smooth in P:
the ramp's integral is exact to about 1e-4 of itself, the flow growing as sqrt(P) near
0; a lift's total to far better)."""

AIR_FIELDS = ("air_flow_NL_per_min", "air_per_lift_NL", "compression_energy_per_lift_kJ")
"""The air fields of a lift's summary and of the study's table, in order."""


def normal_density_kg_per_m3(c: PneumaticConstants) -> float:
    """rho_n of dry air at DIN 1343's normal conditions, with the model's gas constant."""
    return NORMAL_P_PA / (c.R_air_J_per_kgK * NORMAL_T_K)


def mass_flow_kg_per_s(pressure_kpa: float, c: PneumaticConstants) -> float:
    """The supply's mass flow mdot at gauge pressure P (kPa): law 1's Q x rho_air; 0 for P <= 0."""
    return supply_flow_m3_per_s(pressure_kpa, c) * c.rho_air_kg_per_m3


def normal_flow_l_per_min(pressure_kpa: float, c: PneumaticConstants) -> float:
    """The supply's air consumption at gauge pressure P (kPa), normal litres per minute
    (DIN 1343: 0 deg C, 101.325 kPa)."""
    return mass_flow_kg_per_s(pressure_kpa, c) / normal_density_kg_per_m3(c) * 60_000.0


def compression_power_W(pressure_kpa: float, c: PneumaticConstants) -> float:
    """Ideal isothermal compression power of the supply's flow at gauge P (kPa), W:
    mdot R_air T0 ln((p_atm + P) / p_atm) (module docstring)."""
    if pressure_kpa <= 0.0:
        return 0.0
    ratio = (c.p_atm_Pa + pressure_kpa * 1e3) / c.p_atm_Pa
    return mass_flow_kg_per_s(pressure_kpa, c) * c.R_air_J_per_kgK * c.T0_K * float(
        np.log(ratio))


@dataclass(frozen=True)
class AirUse:
    """The air a lift used and the ideal energy to compress it.

    Attributes:
        air_NL: normal litres (DIN 1343).
        energy_kJ: ideal isothermal compression work at T0 (kJ; no compressor efficiency).
    """

    air_NL: float
    energy_kJ: float


def air_used(t_s: ArrayLike, supply_kpa: ArrayLike, c: PneumaticConstants) -> AirUse:
    """The air used over samples of the supply pressure (trapezoid rule over ``t_s``, s, and
    ``supply_kpa``, gauge kPa): the integrals of the normal flow and of the compression power
    (module docstring). Fewer than two samples: zero."""
    t = np.asarray(t_s, dtype=np.float64)
    p = np.asarray(supply_kpa, dtype=np.float64)
    if t.shape != p.shape or t.ndim != 1:
        raise ValueError("t_s and supply_kpa must be 1-D arrays of the same length")
    if len(t) < 2:
        return AirUse(air_NL=0.0, energy_kJ=0.0)
    flow = np.array([normal_flow_l_per_min(float(x), c) / 60.0 for x in p])  # NL/s
    power = np.array([compression_power_W(float(x), c) for x in p])  # W
    return AirUse(air_NL=float(np.trapezoid(flow, t)),
                  energy_kJ=float(np.trapezoid(power, t)) * 1e-3)


def nominal_lift_air(pressure_kpa: float, air_on_s: float, c: PneumaticConstants) -> AirUse:
    """The air of a lift at a set gauge pressure P (kPa) with the air on for ``air_on_s``
    (valve opening to the end of the hold, s), without simulating it: law 9's linear valve
    ramp over ``c.valve_ramp_s`` (integrated numerically), then P held (exact). Non-finite
    P or duration: NaN."""
    if not (np.isfinite(pressure_kpa) and np.isfinite(air_on_s)):
        return AirUse(air_NL=float("nan"), energy_kJ=float("nan"))
    duration = max(float(air_on_s), 0.0)
    ramp = min(max(c.valve_ramp_s, 0.0), duration)
    t = np.linspace(0.0, ramp, RAMP_POINTS) if ramp > 0.0 else np.zeros(1)
    if duration > ramp:
        t = np.append(t, duration)
    if c.valve_ramp_s > 0.0:
        p = pressure_kpa * np.minimum(1.0, t / c.valve_ramp_s)
    else:  # no ramp: P from the opening on
        p = np.full_like(t, pressure_kpa)
    return air_used(t, p, c)


def air_fields(pressure_kpa: float, use: AirUse, c: PneumaticConstants) -> dict[str, float]:
    """The ``AIR_FIELDS`` of a lift at set gauge pressure P (kPa) that used ``use``: the flow
    at P (NL/min; NaN for a non-finite P), the air (NL) and the energy (kJ)."""
    flow = normal_flow_l_per_min(pressure_kpa, c) if np.isfinite(pressure_kpa) else float("nan")
    return dict(zip(AIR_FIELDS, (flow, use.air_NL, use.energy_kJ), strict=True))


def saving_pct(air_NL: float, reference_NL: float) -> float:
    """100 (1 - air / reference): what a lift saves against the reference (method A); NaN if
    either is not finite or the reference is not positive."""
    if not (np.isfinite(air_NL) and np.isfinite(reference_NL)) or reference_NL <= 0.0:
        return float("nan")
    return 100.0 * (1.0 - air_NL / reference_NL)


__all__ = [
    "AIR_FIELDS",
    "NORMAL_P_PA",
    "NORMAL_T_K",
    "AirUse",
    "air_fields",
    "air_used",
    "compression_power_W",
    "mass_flow_kg_per_s",
    "nominal_lift_air",
    "normal_density_kg_per_m3",
    "normal_flow_l_per_min",
    "saving_pct",
]
