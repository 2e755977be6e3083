"""The air-force laws of the pneumatic gripper, as functions of gap, sealing and pressure.

Every constant is in ``PneumaticConstants`` with its units and status (physical, ESTIMATE or
CALIBRATED). ``cell.air_field.AirField`` applies the laws to the strip's links at every step;
the quasi-static estimate (``cell.quasi_static``) and the pictures use the same functions.
Pure numpy.

Laws (SI units; references: cell-facts section 4; Li & Kagawa, J. Eng. Mech. 140(9), 2014
and ASME J. Fluids Eng. 141(10):101201, 2019 for radial-outflow grippers; the derivations and
what could and could not be read of the literature: docs/design/issue-13-research.md):

1. Supply flow. Isentropic nozzle of radius r_n and discharge coefficient C_n fed at the
   absolute pressure P0 = p_atm + P (P the gauge supply pressure):
   mdot = kappa C_n pi r_n^2 P0 sqrt(2 / (R T0)) psi(max(p_atm / P0, 0.528)),
   psi(x)^2 = gamma/(gamma-1) (x^(2/gamma) - x^((gamma+1)/gamma)); the max() is choking
   (above about 1.9 bar absolute mdot is proportional to P0). Q = mdot / rho (m^3/s, ambient).
   kappa (``flow_scale``, CALIBRATED) scales the nozzle's effective area: the one number that
   sets the size of every air effect below (suction ~ Q^2, repulsion gap ~ 1/Q, leak ~ F / Q,
   rim jet ~ Q^2) together, so they stay consistent with one another and with the momentum
   the air carries, and the air consumption with them.
2. Force against gap, over the whole gap range (a sheet parallel to the face at flow gap g):
   the inviscid radial diffuser's suction A / g^2 and the laminar lubrication (viscous)
   repulsion of the same flow V / g^3,
       F(g) = A / g^2 - V / g^3 = (A / g^2) (1 - g* / g),
       A = rho Q^2 B / (4 pi),  B = ln(R / r0) - (1 - r0^2 / R^2) / 2,
       V = 12 mu Q I,  I = R^2 / 4 - (r0^2 / 2) ln(R / r0) - r0^2 / 4,
   with F = 0 at the levitation gap g* = V / A, a stable region g* < g < 1.5 g*, the peak at
   1.5 g* and the decaying tail ~ 1/g^2: the shape Li & Kagawa (2014) and the ASME 2019 work
   describe (repulsion ~ 1/h^3 at small gaps, a stable equilibrium, a peak, an unstable tail).
   No constant beyond the nozzle and face geometry: g* = 0.17 mm and the peak 0.25 mm at the
   calibrated flow (105 kPa), inside the 0.1-0.3 mm commercial grippers are quoted at. The
   anti-vibration grid holds the material ``grid_standoff_m`` (g_s) off the flow channel, so
   the flow gap is g = h + g_s with h the gap from the strip's surface to the grid face; a
   strip on the grid sits in the tail (g_s > 1.5 g*). Drawn up from h = 5 mm, a light sheet's
   end rises once F(h) exceeds its weight and bending shear, then snaps onto the grid as the
   force grows: a lower pressure grips it from closer (the paper's observation).
3. Distribution over the face: the local suction pressure of the radial flow is proportional
   to (1/r^2 - 1/R^2) (Bernoulli with u = Q / (2 pi r g)) over the annulus r0 ... R, the region
   law 2 integrates; inside r0 the nozzle's jet meets the sheet (the supply's region) and
   carries none.
   Integrated across the strip's width it gives a weight G(s) along the face axis x_T
   (normalised: its integral over the whole face is 1). A link whose projection on x_T spans
   [s_lo, s_hi] (overlapping the face) receives F(g) w lambda along -z_T, w the integral of G
   over that span (``face_weight_integrals``), applied at the span's weight centroid (so the
   suction's moment on the link is the distributed load's), with g the flow gap at that point
   after law 4 and lambda law 5's factor: the total weight of a strip covering the face is
   the face's whatever its nodes' placement (a link's centre sample of G, the form before,
   gave a strip of 10 mm links covering the face 0.83 ... 1.40 x the face's weight as it
   shifted by 0 ... 9 mm, and the grasp threshold swings of 45 kPa: docs/node_spacing/).
   The reaction (the same force, reversed) acts on the gripper body, so the sensor sees the
   suction only through the strip's weight and contact, as on the real device.
4. Depressurisation: with the nozzle fixing Q and one core pressure, the flow leaves each rim
   sector in proportion to its exit gap, so the suction over the face is that of a parallel
   sheet at the strip's MEAN exit gap around the rim, g_e = g_s + beta (1 / 2 pi)
   closed-integral h(R cos phi) d phi, h the strip's height above the grid at the rim point (a
   sector the strip does not cover, or covers farther than ``uncovered_gap_m`` off the grid,
   counts as ``uncovered_gap_m``). Each link then sees the flow gap max(g_link, g_e): a
   parallel sheet (the grasp) and a strip leaving tangentially at A (T2) keep the local-gap
   law; a strip peeling at an angle, bending over the edge, or whose gripped edge slides
   towards or past the far rim loses suction over the whole face. beta
   (``rim_opening_weight``, CALIBRATED, in [0, 1]) is the share of the rim opening the exit
   flow sees: 1 is the mean-exit-gap law (the strong end: every sector's flow proportional to
   its exit gap), 0 the local-gap law (the weak end: an inviscid sector model whose throat is
   the inner gap 2 pi r0 g_s, 12.5 x narrower than the rim, barely feels a peel at the rim).
5. Porous leak (``porous`` materials): air drawn through the fabric under the face (Darcy,
   permeance K = K_ref t_ref / t in m/(s Pa), thinner is leakier) refills the suction region.
   The leak flow is K times the integral of the local deficit, K F, against the supply flow Q:
   self-consistently (the leak lowers the deficit that drives it) the deficit falls by
   lambda = 2 / (1 + sqrt(1 + 4 Lambda0)), Lambda0 = K F0 / Q, F0 the leak-free suction on the
   strip at its CURRENT gaps (one value per gripper and step): a porous strip 5 mm off the face
   leaks about 30 x less than one on the grid.
6. G1's outflow. The flow leaves the rim at V_R = Q / (2 pi R h_e) as a plane wall jet along
   +-x_T, of momentum flux per unit rim length J0 = rho Q V_R / (2 pi R), decaying as
   J0 R / (R + d) with the distance d past the rim and spreading to the width
   b = h_e + 2 d tan(theta_j), centred h_e / 2 in front of the face (and so reaching behind the
   face plane by d tan(theta_j): a strip wrapping the rim meets it). A link outside the
   footprint intercepts the part of the jet its projection on z_T covers (overlap o, m); the
   drag on it is C_d (J / b) / 2 * width * o along the jet, J0 taken at the supply's pressure of
   the moment (valve ramp, release). Momentum is conserved: each rim's mean jet load on one strip
   is clipped to what the half of the rim jet heading towards it can give by being turned back,
   2 mdot V_R / pi (``jet_force_bound_N``), the vibration of law 8 scaled with it. G2's rounded
   rim turns the fraction ``g2_redirected_fraction`` of its outflow away from the material (its
   jet, the vibration and the flutter below are scaled by 1 - that fraction).
7. Flutter: no force law of its own, because the criterion predicts none for this radial jet
   (a non-fanning slot jet would make the heavy strips flutter). ``cell.flutter``
   solves the linear stability of the strip in the wall jet of law 6 where the jet runs along
   it (the overhang, the hanging strip; the jet's turning is a follower load, with the jet's
   inertia and the strip's bending damping): with these constants every margin at the study's
   P_min is above 1 (9.1 at the least; 4.5 with h_e halved), so no flutter modulates the gap.
   G1's random jet load (law 8) still moves the strip where it leaves the face; where the
   strip is peeled open at the rim this modulates the exit gap, and law 4 turns that into
   suction lost over the whole face; a strip sealed at the rim (T2) does not open. G2 keeps
   1 - ``g2_redirected_fraction`` of the load.
8. Vibration: turbulent, flapping outflow loads each link in the jet with a random force
   normal to the link of standard deviation ``turbulence_intensity`` x its mean drag,
   piecewise constant over 1 / ``vibration_rate_hz``; the sequence is drawn once from
   ``numpy.random.default_rng(seed)`` (same seed, same forces).
9. Valve: the supply pressure ramps linearly from 0 to P over ``valve_ramp_s`` after the air
   is switched on (line filling; an estimate). Optionally (``release``) it then decays
   exponentially from a given time (the pressure study's static-hold search).

Calibration: exactly TWO numbers, both on material 2 (``cell.calibration``; ``dexlift
calibrate`` re-derives them): ``flow_scale`` kappa, the smallest at which method D (T2 + G2)
lifts material 2 at 105 kPa (D binds in the grasp), and ``rim_opening_weight`` beta, the largest
at which method A (T1 + G1) still lifts it at 125 kPa (the paper's minimum for A; A binds in the
lift) with that kappa. They are stored once, in ``CALIBRATION``; none is keyed by material or
method. The friction of the lying part on the covering is not an air law: ``cell.breakaway``
gives it a static and a kinetic coefficient (default: one, r = 1; docs/simulation.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dexlift.planning.geometry import FACE_DIAMETER_M

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PneumaticConstants:
    """Every constant of the air-force laws (SI units; sources and status in the comments).

    ``flow_scale`` and ``rim_opening_weight`` are the TWO calibrated numbers (their defaults here
    are the uncalibrated laws: the nozzle as estimated and the whole mean rim opening;
    ``calibrated_constants()`` gives the calibrated ones);
    all others are physical constants or a-priori estimates.
    """

    rho_air_kg_per_m3: float = 1.204  # air at 20 C, 1 atm
    mu_air_Pa_s: float = 1.81e-5  # air at 20 C
    p_atm_Pa: float = 101_325.0
    T0_K: float = 293.15
    R_air_J_per_kgK: float = 287.05
    gamma: float = 1.4
    nozzle_radius_m: float = 0.75e-3  # ESTIMATE: 1.5 mm supply nozzle (no public drawing)
    nozzle_cd: float = 0.8  # ESTIMATE: discharge coefficient of a short nozzle
    inner_radius_m: float = 2.0e-3  # ESTIMATE: r0, where the radial outflow starts
    face_radius_m: float = 0.5 * FACE_DIAMETER_M  # D / 2, models/gripper/gripper.yaml
    grid_standoff_m: float = 1.0e-3  # ESTIMATE: g_s, grid face to flow channel
    uncovered_gap_m: float = 5.0e-3  # ESTIMATE: law 4's gap of an uncovered rim sector (the
    #                                  grasp distance, beyond which F is ~3 % of contact)
    exit_gap_m: float = 0.3e-3  # ESTIMATE: h_e, jet thickness at the rim (V_R tens of m/s)
    jet_spread_tan: float = 0.11  # plane-jet half-width growth rate (about 6 deg)
    drag_coefficient: float = 1.2  # plate normal to a flow (cell-facts 4)
    g2_redirected_fraction: float = 0.9  # ESTIMATE: share of G2's outflow sent away
    turbulence_intensity: float = 0.3  # ESTIMATE: rms/mean of the jet load on a flapping sheet
    vibration_rate_hz: float = 50.0  # ESTIMATE: flutter band of a 0.1-0.5 m strip
    permeance_ref_m_per_sPa: float = 1.0e-3  # ESTIMATE: 10 cm^3/(cm^2 s) at 100 Pa (denim) ...
    permeance_ref_thickness_m: float = 0.5e-3  # ... for a 0.5 mm fabric; K ~ 1 / thickness
    valve_ramp_s: float = 0.05  # ESTIMATE: valve opening and line filling
    flow_scale: float = 1.0  # CALIBRATED kappa (law 1); 1.0 = the uncalibrated nozzle
    rim_opening_weight: float = 1.0  # CALIBRATED beta (law 4); 1.0 = the whole mean opening


@dataclass(frozen=True)
class Calibration:
    """The two calibrated constants and the trials that gave them (``cell.calibration``)."""

    flow_scale: float
    rim_opening_weight: float
    flow_trials: tuple[tuple[float, bool], ...] = ()
    rim_trials: tuple[tuple[float, bool], ...] = ()


CALIBRATION = Calibration(
    flow_scale=1.7574211607440378, rim_opening_weight=0.0703125,
    flow_trials=((8, True), (1, False), (2.8284, True), (1.6818, False), (2.181, True),
                (1.9152, True), (1.7947, False), (1.854, False), (1.8843, True), (2.3554, True),
                (1.5075, False), (1.8843, True), (1.6854, False), (1.7821, True), (1.7331, False),
                (1.7574, True), (2.1968, True), (1.4059, False), (1.7574, True), (1.5719, False),
                (1.6621, False), (1.7091, False), (1.7331, False)),
    rim_trials=((1, False), (0, True), (0.5, False), (0.25, False), (0.125, False), (0.0625, True),
                (0.09375, True), (0.109375, True), (0.117188, False), (0.113281, False),
                (1, False), (0, True), (0.5, False), (0.25, False), (0.125, False), (0.0625, True),
                (0.09375, False), (0.078125, False), (0.070312, True), (0.074219, False),
                (1, False), (0, True), (0.5, False), (0.25, False), (0.125, False), (0.0625, True),
                (0.09375, False), (0.078125, False), (0.070312, True), (0.074219, False)))
"""The ONE place of the calibrated constants: the result of ``dexlift calibrate``
(``cell.calibration.calibrate()``: the ``study`` scenario, kappa to 2 % in [1, 8] with beta = 1,
then beta to 0.005 in [0, 1], then both refitted in turn: kappa 1.884 -> 1.757 -> 1.757, beta
0.109 -> 0.070 -> 0.070; 4.2 min in session 15), with its trials (value, lifted): method D
lifts material 2 at 105 kPa from kappa = 1.757 on (Q = 60 L/min at 20 C), method A lifts it at
125 kPa up to beta = 0.070 (and, there, fails at 120 kPa in the lift; D fails at 100 in the
grasp: ``tests/test_calibration.py``). Refitted in session 15 for law 3 integrated over each
link's span (before, sampled at the link centres: kappa 1.992, beta 0.246, with the grip's
stiction; 1.992 and 0.203 without it, ``simulation.grip_stiction: false``, a pair for the
centre-sampled law, not refitted since). Stored as found, unrounded."""


def calibrated_constants(**estimates: float) -> PneumaticConstants:
    """The constants with the calibrated ``flow_scale`` and ``rim_opening_weight``, and any
    constant replaced by keyword (e.g. ``grid_standoff_m=1.5e-3``, with the constants
    recalibrated for it: the sensitivity study; ``Scenario.air_constants``)."""
    return PneumaticConstants(**{"flow_scale": CALIBRATION.flow_scale,
                                 "rim_opening_weight": CALIBRATION.rim_opening_weight,
                                 **estimates})


def supply_flow_m3_per_s(pressure_kpa: float, c: PneumaticConstants) -> float:
    """Volumetric supply flow Q at ambient density (law 1, with ``flow_scale``), m^3/s; 0 for
    P <= 0."""
    P = pressure_kpa * 1e3
    if P <= 0.0:
        return 0.0
    P0 = c.p_atm_Pa + P
    g = c.gamma
    x = max(c.p_atm_Pa / P0, (2.0 / (g + 1.0)) ** (g / (g - 1.0)))
    psi = np.sqrt(g / (g - 1.0) * (x ** (2.0 / g) - x ** ((g + 1.0) / g)))
    mdot = (c.flow_scale * c.nozzle_cd * np.pi * c.nozzle_radius_m**2 * P0
            * np.sqrt(2.0 / (c.R_air_J_per_kgK * c.T0_K)) * psi)
    return float(mdot / c.rho_air_kg_per_m3)


def _radial_integrals(c: PneumaticConstants) -> tuple[float, float]:
    """(B, I) of law 2: the inviscid and the viscous radial integrals over r0 ... R."""
    R, r0 = c.face_radius_m, c.inner_radius_m
    B = float(np.log(R / r0) - 0.5 * (1.0 - r0 * r0 / (R * R)))
    I_m2 = float(R * R / 4.0 - 0.5 * r0 * r0 * np.log(R / r0) - 0.25 * r0 * r0)
    return B, I_m2


def gap_law(pressure_kpa: float, c: PneumaticConstants) -> tuple[float, float]:
    """(A in N m^2, g* in m) of law 2 at the gauge pressure P: F(g) = A / g^2 (1 - g* / g).
    (0, 0) for P <= 0."""
    Q = supply_flow_m3_per_s(pressure_kpa, c)
    if Q <= 0.0:
        return 0.0, 0.0
    B, I_m2 = _radial_integrals(c)
    A = c.rho_air_kg_per_m3 * Q * Q * B / (4.0 * np.pi)
    return float(A), float(12.0 * c.mu_air_Pa_s * Q * I_m2 / A)


def suction_force_N(h_m: FloatArray | float, pressure_kpa: float, c: PneumaticConstants,
                    ) -> FloatArray:
    """F(h) of law 2 on a sheet covering the face parallel to it at gap h to the grid (the
    flow gap g = h + g_s; may be negative, a repulsion, for g < g*), N. No leak (law 5)."""
    h = np.maximum(np.asarray(h_m, dtype=np.float64), 0.0)
    A, g_star = gap_law(pressure_kpa, c)
    g = h + c.grid_standoff_m
    return np.asarray(A / (g * g) * (1.0 - g_star / g), dtype=np.float64)


def flow_gap_force_N(g_m: FloatArray | float, pressure_kpa: float, c: PneumaticConstants,
                     ) -> FloatArray:
    """F of law 2 against the flow gap g itself (no grid; for the force-against-gap picture
    and its stable region and peak), N."""
    g = np.asarray(g_m, dtype=np.float64)
    A, g_star = gap_law(pressure_kpa, c)
    return np.asarray(A / (g * g) * (1.0 - g_star / g), dtype=np.float64)


def leak_factor(F0_N: FloatArray | float, pressure_kpa: float, thickness_m: float,
                c: PneumaticConstants) -> FloatArray:
    """lambda of law 5 for leak-free suctions F0 (N) on a porous strip of this thickness."""
    Q = supply_flow_m3_per_s(pressure_kpa, c)
    F0 = np.maximum(np.asarray(F0_N, dtype=np.float64), 0.0)
    if Q <= 0.0:
        return np.ones_like(F0)
    K = c.permeance_ref_m_per_sPa * c.permeance_ref_thickness_m / thickness_m
    return np.asarray(2.0 / (1.0 + np.sqrt(1.0 + 4.0 * K * F0 / Q)), dtype=np.float64)


def porous_factor(pressure_kpa: float, thickness_m: float, porous: bool,
                  c: PneumaticConstants, h_m: float = 0.0) -> float:
    """lambda of law 5 for a sheet parallel to the face at gap h (default: on the grid); 1 for
    non-porous materials."""
    if not porous or pressure_kpa <= 0.0:
        return 1.0
    F0 = suction_force_N(h_m, pressure_kpa, c)
    return float(leak_factor(F0, pressure_kpa, thickness_m, c))


def rim_momentum_flux_N(pressure_kpa: float, c: PneumaticConstants) -> float:
    """mdot V_R of law 6, N: the momentum the outflow carries out of the rim, the flow leaving
    at V_R = Q / (2 pi R h_e)."""
    Q = supply_flow_m3_per_s(pressure_kpa, c)
    V_R = Q / (2.0 * np.pi * c.face_radius_m * c.exit_gap_m)
    return float(c.rho_air_kg_per_m3 * Q * V_R)


def jet_force_bound_N(pressure_kpa: float, c: PneumaticConstants) -> float:
    """Law 6's momentum bound, N: the half of the rim jet heading towards the strip, turned
    right back, 2 mdot V_R / pi."""
    return 2.0 * rim_momentum_flux_N(pressure_kpa, c) / np.pi


def face_weight_table(c: PneumaticConstants, width_m: float, n: int = 401,
                      ) -> tuple[FloatArray, FloatArray]:
    """G(s) of law 3 on a grid of s in [-R, R] (1/m), integral over the face = 1."""
    R, r0 = c.face_radius_m, c.inner_radius_m
    s = np.linspace(-R, R, n)
    y = np.linspace(-R, R, 801)
    S, Y = np.meshgrid(s, y, indexing="ij")
    r2 = np.maximum(S * S + Y * Y, r0 * r0)
    annulus = (S * S + Y * Y <= R * R) & (r0 * r0 <= S * S + Y * Y)
    p = np.where(annulus & (np.abs(Y) <= 0.5 * width_m), 1.0 / r2 - 1.0 / R**2, 0.0)
    G = np.asarray(np.trapezoid(p, y, axis=1), dtype=np.float64)
    # normalise by the full face's integral (a sheet covering all of it gets weight 1)
    p_full = np.where(annulus, 1.0 / r2 - 1.0 / R**2, 0.0)
    total = np.trapezoid(np.trapezoid(p_full, y, axis=1), s)
    return np.asarray(s, dtype=np.float64), np.maximum(G / total, 0.0)


def face_weight_integrals(c: PneumaticConstants, width_m: float, n: int = 401,
                          ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Law 3's weight integrated along x_T: (s on ``face_weight_table``'s grid, the weight
    W(s) = integral of G from -R to s (dimensionless: 0 at -R, at most 1 at R), its first
    moment M(s) = integral of s' G(s') from -R to s (m)), both by the trapezoidal rule on the
    grid's knots (0.125 mm apart on the 50 mm face) and read between them linearly. A link
    spanning [s_lo, s_hi] along x_T receives the weight W(s_hi) - W(s_lo), centred at
    s = (M(s_hi) - M(s_lo)) / that weight, wherever its nodes fall. Within one knot interval
    the linear reading puts the centroid at the interval's own, so for a link nearly end-on to
    the face (a span of a few knot intervals: |e . x_T| below about 0.05 for a 10 mm link) the
    centroid, and the gap read there, can be off by up to the link's half length; its suction,
    proportional to its span, is then micro-newtons (a known limitation, not corrected)."""
    s, G = face_weight_table(c, width_m, n)
    ds = np.diff(s)
    W = np.concatenate([[0.0], np.cumsum(0.5 * (G[1:] + G[:-1]) * ds)])
    sG = s * G
    M = np.concatenate([[0.0], np.cumsum(0.5 * (sG[1:] + sG[:-1]) * ds)])
    return s, np.asarray(W, dtype=np.float64), np.asarray(M, dtype=np.float64)


__all__ = [
    "CALIBRATION",
    "Calibration",
    "PneumaticConstants",
    "calibrated_constants",
    "face_weight_integrals",
    "face_weight_table",
    "flow_gap_force_N",
    "gap_law",
    "jet_force_bound_N",
    "leak_factor",
    "porous_factor",
    "rim_momentum_flux_N",
    "suction_force_N",
    "supply_flow_m3_per_s",
]
