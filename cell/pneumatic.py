"""The pneumatic (Bernoulli-type, radial outflow) gripper's air forces on the strip.

``PneumaticGripper`` is a LeafSystem that turns the strip's state and the gripper's pose into
``ExternallyAppliedSpatialForce`` for the plant. All laws act in the strip frame S's x-z
plane (the strip is a planar chain, ``cell.strip``); ``PneumaticConstants`` holds every
constant, with its units and source.

Laws (SI units; references: cell-facts section 4; Li & Kagawa, J. Eng. Mech. 140(9), 2014
and ASME J. Fluids Eng. 141(10):101201, 2019 for radial-outflow grippers):

1. Supply flow. Isentropic nozzle of radius r_n and discharge coefficient C_n fed at the
   absolute pressure P0 = p_atm + P (P the gauge supply pressure):
   mdot = C_n pi r_n^2 P0 sqrt(2 / (R T0)) psi(max(p_atm / P0, 0.528)),
   psi(x)^2 = gamma/(gamma-1) (x^(2/gamma) - x^((gamma+1)/gamma)); the max() is choking
   (above about 1.9 bar absolute mdot is proportional to P0). Q = mdot / rho (m^3/s, ambient).
2. Suction of the radial outflow between the face (annulus r0 ... R) and a parallel sheet at
   flow gap g: inviscid, F_in(g) = rho Q^2 / (4 pi g^2) * [ln(R/r0) - (1 - r0^2/R^2)/2] (N).
   At tiny gaps the gap inlet, not the nozzle, limits the flow and the suction plateaus at
   F_pl = 2 pi r0^2 P [ln(R/r0) - (1 - r0^2/R^2)/2]; the two are joined smoothly as
   F(g) = F_pl F_in / (F_pl + F_in) = F_pl / (1 + (g / g_c)^2), g_c^2 = rho Q^2/(8 pi^2 r0^2 P).
   The anti-vibration grid holds the material ``grid_standoff_m`` off the flow channel, so the
   flow gap is g = h + grid_standoff with h the gap from the strip's surface to the grid face:
   the force is bounded (F(standoff) at contact), smooth in h, and decays as 1/h^2 beyond a
   few mm. Repulsion (viscous, total pressure) is not an explicit force: the grid's contact
   (implicit in SAP) carries the normal load. No stiff explicit force acts on the tiny links.
3. Distribution over the face: the local suction pressure of the radial flow is proportional
   to (1/r^2 - 1/R^2) (Bernoulli with u = Q / (2 pi r g)), held at its r0 value inside r0.
   Integrated across the strip's width it gives a weight G(s) along the face axis x_T
   (normalised: its integral over the whole face is 1); a link whose centre is at s (|s| < R)
   and whose length projects to l_p on x_T receives F(h_link) G(s) l_p along -z_T (towards
   the face), at its centre. Local-gap approximation: each link uses its own gap h.
   Links behind the face plane get no suction. The reaction (the same force, reversed) acts
   on the gripper body, so the sensor sees the suction only through the strip's weight and
   contact, as on the real device.
4. Porous leak (``porous`` materials): air drawn through the fabric (Darcy, permeance
   K = K_ref t_ref / t in m/(s Pa), thinner is leakier) refills the suction region. To first
   order the pressure deficit falls by 1 / (1 + Lambda), Lambda = K * F(0) / Q: the leak flow
   through the face area A at the calibrated mean deficit of a sheet resting on the grid,
   F(0) / A, over the supply flow Q. Thin, porous material 1 leaks most.
5. Outflow on the strip outside the footprint: the radial outflow leaves the rim at
   V_R = Q / (2 pi R h_e) as a plane wall jet along +-x_T, of momentum flux per unit rim
   length J0 = rho Q V_R / (2 pi R), decaying as J0 R / (R + d) with the distance d past the
   rim, spreading to the width b = h_e + 2 d tan(theta_j) centred h_e/2 in front of the face.
   A link outside the footprint intercepts the part of the jet its projection on z_T covers
   (overlap o, m); the drag on it is C_d (J / b) / 2 * width * o along the jet (top-hat jet
   dynamic pressure rho V^2 / 2 = J / (2 b); C_d = 1.2, a plate normal to a flow). No reaction
   on the gripper (the outflow's momentum is balanced by the air, not by the device).
   G1 sends all of its outflow along the face plane; G2's rounded rim turns the fraction
   ``g2_redirected_fraction`` to the side away from the material, so its jet is scaled by
   1 - that fraction.
6. Vibration: turbulent, flapping outflow loads each link in the jet with a random force
   normal to the link of standard deviation ``turbulence_intensity`` x its mean drag,
   piecewise constant over 1 / ``vibration_rate_hz``; the sequence is drawn once from
   ``numpy.random.default_rng(seed)`` (same seed, same forces).
7. Valve: the supply pressure ramps linearly from 0 to P over ``valve_ramp_s`` after the air
   is switched on (line filling; an estimate).

Calibration: exactly ONE number, ``PneumaticConstants.suction_scale`` (s_cal, dimensionless),
multiplies the suction law (2-4; the leak's Lambda is evaluated with the calibrated deficit).
It is the smallest scale at which method D (T2 + G2) lifts material 2 at 105 kPa (the
paper's minimum pressure for it), found by bisection with ``cell.lift_sim.calibrate_suction_
scale`` (see there for the resolution and the strip discretisation it used). Everything else
(jet, vibration, geometry, nozzle) is an a-priori estimate, named below, and not tuned.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import cast

import numpy as np
from numpy.typing import NDArray
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.multibody.tree import RigidBody
from pydrake.systems.framework import Context, LeafSystem

from cell.strip import Strip

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PneumaticConstants:
    """Every constant of the air-force laws (SI units; sources and status in the comments).

    ``suction_scale`` is the ONE calibrated number; all others are physical constants or
    a-priori estimates.
    """

    rho_air_kg_per_m3: float = 1.204  # air at 20 C, 1 atm
    p_atm_Pa: float = 101_325.0
    T0_K: float = 293.15
    R_air_J_per_kgK: float = 287.05
    gamma: float = 1.4
    nozzle_radius_m: float = 0.75e-3  # ESTIMATE: 1.5 mm supply nozzle (no public drawing)
    nozzle_cd: float = 0.8  # ESTIMATE: discharge coefficient of a short nozzle
    inner_radius_m: float = 2.0e-3  # ESTIMATE: r0, where the radial outflow starts
    face_radius_m: float = 0.025  # D / 2, models/gripper/gripper.yaml (estimate there)
    grid_standoff_m: float = 1.0e-3  # ESTIMATE: grid face to flow channel
    exit_gap_m: float = 0.3e-3  # ESTIMATE: h_e, jet thickness at the rim (V_R tens of m/s)
    jet_spread_tan: float = 0.11  # plane-jet half-width growth rate (about 6 deg)
    drag_coefficient: float = 1.2  # plate normal to a flow (cell-facts 4)
    g2_redirected_fraction: float = 0.9  # ESTIMATE: share of G2's outflow sent away
    turbulence_intensity: float = 0.3  # ESTIMATE: rms/mean of the jet load on a flapping sheet
    vibration_rate_hz: float = 50.0  # ESTIMATE: flutter band of a 0.1-0.5 m strip
    permeance_ref_m_per_sPa: float = 1.0e-3  # ESTIMATE: 10 cm^3/(cm^2 s) at 100 Pa (denim) ...
    permeance_ref_thickness_m: float = 0.5e-3  # ... for a 0.5 mm fabric; K ~ 1 / thickness
    valve_ramp_s: float = 0.05  # ESTIMATE: valve opening and line filling
    suction_scale: float = 1.0  # CALIBRATED (see module docstring); 1.0 = uncalibrated law

    def with_scale(self, suction_scale: float) -> PneumaticConstants:
        return replace(self, suction_scale=suction_scale)


CALIBRATED_SUCTION_SCALE: float | None = 4.8724
"""Result of ``cell.lift_sim.calibrate_suction_scale()`` (num_links=20, rel_tol=0.05, bracket
[0.5, 20]; trials 20 ok, 0.5 fail, 3.16 fail, 7.95 ok, 5.01 ok, 3.98 fail, 4.47 fail, 4.73 fail,
4.87 ok): the smallest scale, to 5 %, at which method D lifts material 2 at 105 kPa."""


def supply_flow_m3_per_s(pressure_kpa: float, c: PneumaticConstants) -> float:
    """Volumetric supply flow Q at ambient density (law 1), m^3/s; 0 for P <= 0."""
    P = pressure_kpa * 1e3
    if P <= 0.0:
        return 0.0
    P0 = c.p_atm_Pa + P
    g = c.gamma
    x = max(c.p_atm_Pa / P0, (2.0 / (g + 1.0)) ** (g / (g - 1.0)))
    psi = np.sqrt(g / (g - 1.0) * (x ** (2.0 / g) - x ** ((g + 1.0) / g)))
    mdot = (c.nozzle_cd * np.pi * c.nozzle_radius_m**2 * P0
            * np.sqrt(2.0 / (c.R_air_J_per_kgK * c.T0_K)) * psi)
    return float(mdot / c.rho_air_kg_per_m3)


def _bracket(c: PneumaticConstants) -> float:
    r = c.inner_radius_m / c.face_radius_m
    return float(np.log(1.0 / r) - 0.5 * (1.0 - r * r))


def plateau_force_N(pressure_kpa: float, c: PneumaticConstants) -> float:
    """F_pl (law 2), unscaled, N."""
    return 2.0 * np.pi * c.inner_radius_m**2 * max(pressure_kpa, 0.0) * 1e3 * _bracket(c)


def suction_force_N(h_m: FloatArray | float, pressure_kpa: float, c: PneumaticConstants,
                    ) -> FloatArray:
    """Total suction F(h) on a sheet covering the face at gap h to the grid (law 2), scaled by
    ``suction_scale``, N. Not including the porous leak."""
    P = max(pressure_kpa, 0.0) * 1e3
    h = np.maximum(np.asarray(h_m, dtype=np.float64), 0.0)
    if P <= 0.0:
        return np.zeros_like(h)
    Q = supply_flow_m3_per_s(pressure_kpa, c)
    F_pl = plateau_force_N(pressure_kpa, c)
    gc2 = c.rho_air_kg_per_m3 * Q * Q / (8.0 * np.pi**2 * c.inner_radius_m**2 * P)
    g = h + c.grid_standoff_m
    return c.suction_scale * F_pl / (1.0 + g * g / gc2)


def porous_factor(pressure_kpa: float, thickness_m: float, porous: bool,
                  c: PneumaticConstants) -> float:
    """1 / (1 + Lambda) of law 4 (1 for non-porous materials)."""
    if not porous or pressure_kpa <= 0.0:
        return 1.0
    K = c.permeance_ref_m_per_sPa * c.permeance_ref_thickness_m / thickness_m
    lam = K * float(suction_force_N(0.0, pressure_kpa, c)) / supply_flow_m3_per_s(pressure_kpa, c)
    return float(1.0 / (1.0 + lam))


def face_weight_table(c: PneumaticConstants, width_m: float, n: int = 401,
                      ) -> tuple[FloatArray, FloatArray]:
    """G(s) of law 3 on a grid of s in [-R, R] (1/m), integral over the face = 1."""
    R, r0 = c.face_radius_m, c.inner_radius_m
    s = np.linspace(-R, R, n)
    y = np.linspace(-R, R, 801)
    S, Y = np.meshgrid(s, y, indexing="ij")
    r2 = np.maximum(S * S + Y * Y, r0 * r0)
    p = np.where((S * S + Y * Y <= R * R) & (np.abs(Y) <= 0.5 * width_m), 1.0 / r2 - 1.0 / R**2,
                 0.0)
    G = np.asarray(np.trapezoid(p, y, axis=1), dtype=np.float64)
    # normalise by the full face's integral (a sheet covering all of it gets weight 1)
    p_full = np.where(S * S + Y * Y <= R * R, 1.0 / r2 - 1.0 / R**2, 0.0)
    total = np.trapezoid(np.trapezoid(p_full, y, axis=1), s)
    return np.asarray(s, dtype=np.float64), np.maximum(G / total, 0.0)


class PneumaticGripper(LeafSystem):
    """Air forces of the gripper on the strip (and the suction's reaction on the gripper).

    Input ports:
        strip_state: the strip model instance's state (plant.get_state_output_port(instance)).
        body_poses: plant.get_body_poses_output_port() (only the gripper body is read).
    Output ports:
        forces: list of ExternallyAppliedSpatialForce (to the plant's applied spatial force
            input).

    The air is on for t >= ``t_air_on_s`` (with the valve ramp), at gauge ``pressure_kpa``.
    """

    def __init__(
        self, *, strip: Strip, gripper_body: RigidBody, X_GTc: RigidTransform,
        pressure_kpa: float, porous: bool, redirect: bool, t_air_on_s: float, duration_s: float,
        seed: int, constants: PneumaticConstants | None = None,
    ) -> None:
        """
        Args:
            strip: the strip's handles.
            gripper_body: the gripper's body.
            X_GTc: pose of the classic TCP (face centre; z out of the face, x towards A) in the
                gripper body frame.
            pressure_kpa: gauge supply pressure P (kPa).
            porous: the material's porous flag (law 4).
            redirect: True for G2 (law 5's redirected fraction).
            t_air_on_s: when the valve opens (s).
            duration_s: length of the random vibration sequence (s); beyond it, it repeats.
            seed: vibration sequence seed.
            constants: the law's constants (default ``PneumaticConstants()``).
        """
        super().__init__()
        c = constants or PneumaticConstants()
        self._c = c
        self._strip = strip
        self._gripper_ordinal = int(gripper_body.index())
        self._templates = []
        for body, ell in zip(strip.bodies, strip.lengths_m, strict=True):
            ef = ExternallyAppliedSpatialForce()
            ef.body_index = body.index()
            ef.p_BoBq_B = np.array([0.5 * ell, 0.0, 0.0])  # type: ignore[assignment]
            self._templates.append(ef)
        self._gripper_template = ExternallyAppliedSpatialForce()
        self._gripper_template.body_index = gripper_body.index()
        self._gripper_template.p_BoBq_B = np.zeros(3)  # type: ignore[assignment]
        self._X_GTc = X_GTc
        self._X_SW = strip.X_WS.inverse()
        self._R_WS = strip.X_WS.rotation().matrix()
        self._p_WS = strip.X_WS.translation()
        self._P = float(pressure_kpa)
        self._t_on = float(t_air_on_s)
        self._porous = porous_factor(pressure_kpa, strip.thickness_m, porous, c)
        self._jet_scale = (1.0 - c.g2_redirected_fraction) if redirect else 1.0
        self._s_tab, self._G_tab = face_weight_table(c, strip.width_m)
        Q = supply_flow_m3_per_s(pressure_kpa, c)
        V_R = Q / (2.0 * np.pi * c.face_radius_m * c.exit_gap_m)
        self._J0 = c.rho_air_kg_per_m3 * Q * V_R / (2.0 * np.pi * c.face_radius_m)
        n_vib = int(np.ceil(duration_s * c.vibration_rate_hz)) + 1
        self._xi = np.random.default_rng(seed).standard_normal((n_vib, strip.num_links))
        nq = strip.planar_joint.num_positions() + strip.num_actuators
        self.strip_state = self.DeclareVectorInputPort("strip_state", 2 * nq)
        self.body_poses = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()]))
        self.forces = self.DeclareAbstractOutputPort(
            "forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc_forces)

    def pressure_at(self, t: float) -> float:
        """Supply pressure (kPa, gauge) at time t (law 7)."""
        if t < self._t_on:
            return 0.0
        return self._P * min(1.0, (t - self._t_on) / max(self._c.valve_ramp_s, 1e-9))

    def link_forces_S(self, q: FloatArray, X_SG: RigidTransform, t: float,
                      ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Air forces on the links in S's x-z plane.

        Returns:
            (suction (N, 2), jet + vibration (N, 2), link centres (N, 2)), N, m.
        """
        c, strip = self._c, self._strip
        n_links = strip.num_links
        suction = np.zeros((n_links, 2))
        jet = np.zeros((n_links, 2))
        P = self.pressure_at(t)
        phi = np.cumsum(np.concatenate(([q[2]], q[3:])))
        cos, sin = np.cos(phi), np.sin(phi)
        ell = strip.lengths_m
        nx = q[0] + np.concatenate(([0.0], np.cumsum(ell * cos)))
        nz = q[1] + 0.5 * strip.thickness_m + np.concatenate(([0.0], np.cumsum(ell * sin)))
        cx, cz = 0.5 * (nx[:-1] + nx[1:]), 0.5 * (nz[:-1] + nz[1:])
        centres = np.column_stack((cx, cz))
        if P <= 0.0:
            return suction, jet, centres
        X_STc = X_SG @ self._X_GTc
        R = X_STc.rotation().matrix()
        p = X_STc.translation()
        xT0, xT1, nT0, nT1 = R[0, 0], R[2, 0], R[0, 2], R[2, 2]
        rx, rz = cx - p[0], cz - p[2]
        s = rx * xT0 + rz * xT1
        z = rx * nT0 + rz * nT1
        Rf = c.face_radius_m
        abs_s = np.abs(s)
        inside = (abs_s < Rf) & (z > -strip.thickness_m)
        ii = np.flatnonzero(inside)
        if ii.size:
            h = z[ii] - 0.5 * strip.thickness_m
            F = suction_force_N(h, P, c) * self._porous
            G = np.interp(s[ii], self._s_tab, self._G_tab)
            mag = F * G * np.abs(cos[ii] * xT0 + sin[ii] * xT1) * ell[ii]
            suction[ii, 0] = -mag * nT0
            suction[ii, 1] = -mag * nT1
        if self._jet_scale > 0.0:
            d = abs_s - Rf
            half = 0.5 * ell * np.abs(cos * nT0 + sin * nT1)
            b = c.exit_gap_m + 2.0 * c.jet_spread_tan * np.maximum(d, 0.0)
            zc = 0.5 * c.exit_gap_m
            overlap = np.minimum(z + half, zc + 0.5 * b) - np.maximum(z - half, zc - 0.5 * b)
            hh = np.flatnonzero((d >= 0.0) & (overlap > 0.0))
            if hh.size:
                ramp = P / self._P  # momentum flux ~ Q^2 ~ P^2 while the valve opens (choked)
                J = self._jet_scale * self._J0 * ramp * ramp * Rf / (Rf + d[hh])
                drag = 0.5 * c.drag_coefficient * J / b[hh] * strip.width_m * overlap[hh]
                sign = np.sign(s[hh])
                k = int(t * c.vibration_rate_hz) % self._xi.shape[0]
                fluct = c.turbulence_intensity * drag * self._xi[k, hh]
                jet[hh, 0] = drag * sign * xT0 - fluct * sin[hh]
                jet[hh, 1] = drag * sign * xT1 + fluct * cos[hh]
        return suction, jet, centres

    def _calc_forces(self, context: Context, output: AbstractValue) -> None:
        t = context.get_time()
        if t < self._t_on:
            output.set_value([])
            return
        x = np.asarray(self.strip_state.Eval(context))
        q = x[: len(x) // 2]
        X_WG = cast(list, self.body_poses.Eval(context))[self._gripper_ordinal]
        suction, jet, centres = self.link_forces_S(q, self._X_SW @ X_WG, t)
        total = suction + jet
        active = np.flatnonzero(np.abs(total).sum(axis=1) > 0.0)
        if active.size == 0:
            output.set_value([])
            return
        ex, ez = self._R_WS[:, 0], self._R_WS[:, 2]
        f_W = total[active, 0:1] * ex + total[active, 1:2] * ez
        forces = []
        for k, i in enumerate(active):
            ef = self._templates[i]
            ef.F_Bq_W = SpatialForce(_ZERO3, f_W[k])
            forces.append(ef)
        # Reaction of the suction on the gripper, at the gripper's origin.
        fs = -suction[active]
        if np.any(fs):
            f_G_W = ex * fs[:, 0].sum() + ez * fs[:, 1].sum()
            p_W = self._p_WS + centres[active, 0:1] * ex + centres[active, 1:2] * ez
            fs_W = fs[:, 0:1] * ex + fs[:, 1:2] * ez
            r = p_W - X_WG.translation()[None, :]
            tau = np.array([
                (r[:, 1] * fs_W[:, 2] - r[:, 2] * fs_W[:, 1]).sum(),
                (r[:, 2] * fs_W[:, 0] - r[:, 0] * fs_W[:, 2]).sum(),
                (r[:, 0] * fs_W[:, 1] - r[:, 1] * fs_W[:, 0]).sum(),
            ])
            ef = self._gripper_template
            ef.F_Bq_W = SpatialForce(tau, f_G_W)
            forces.append(ef)
        output.set_value(forces)


_ZERO3 = np.zeros(3)


__all__ = [
    "CALIBRATED_SUCTION_SCALE",
    "PneumaticConstants",
    "PneumaticGripper",
    "face_weight_table",
    "plateau_force_N",
    "porous_factor",
    "suction_force_N",
    "supply_flow_m3_per_s",
]
