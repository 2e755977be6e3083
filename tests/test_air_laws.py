"""The air-force laws against independent oracles: the gap law against the radial-flow
integrals done numerically, its zero, peak and tail against a root finder and a minimiser, the
self-consistent leak against a root finder, the depressurisation and the jet's momentum bound
on the AirField itself, the sealed fraction against the circular segment's area."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq, minimize_scalar

from dexlift.cell.air_field import AirField
from dexlift.cell.air_laws import (
    PneumaticConstants,
    calibrated_constants,
    flow_gap_force_N,
    gap_law,
    jet_force_bound_N,
    leak_factor,
    porous_factor,
    suction_force_N,
    supply_flow_m3_per_s,
)
from dexlift.cell.judge import sealed_fraction

C = calibrated_constants()


def test_gap_law_is_the_radial_flow_integrated():
    """A / g^2 - V / g^3 equals the inviscid radial pressure (Bernoulli, u = Q / (2 pi r g),
    atmospheric at R) minus the lubrication pressure (dp/dr = -6 mu Q / (pi r g^3)),
    integrated numerically over the annulus r0 ... R (inside r0 the nozzle's jet meets the
    sheet: that region is the supply's and carries no suction in the law)."""
    P, g = 105.0, 1.3e-3
    Q = supply_flow_m3_per_s(P, C)
    rho, mu, R, r0 = C.rho_air_kg_per_m3, C.mu_air_Pa_s, C.face_radius_m, C.inner_radius_m

    def suction(r: float) -> float:
        return rho * Q * Q / (8 * np.pi**2 * g * g) * (1 / r**2 - 1 / R**2)

    def repulsion(r: float) -> float:
        return 6 * mu * Q / (np.pi * g**3) * np.log(R / r)

    F = quad(lambda r: (suction(r) - repulsion(r)) * 2 * np.pi * r, r0, R)[0]
    assert float(flow_gap_force_N(g, P, C)) == pytest.approx(F, rel=1e-9)


def test_gap_law_has_a_stable_gap_a_peak_and_a_decaying_tail():
    """F = 0 at g* (root finder), the peak at 1.5 g* (minimiser), F ~ 1/g^2 far out; g* inside
    the 0.1-0.3 mm commercial grippers are quoted at, and shrinking as the pressure (flow)
    grows; a strip on the grid (g = g_s) is in the tail."""
    stars = []
    for P in (60.0, 105.0, 185.0):
        _, g_star = gap_law(P, C)
        root = brentq(lambda g, P=P: float(flow_gap_force_N(g, P, C)), 0.5 * g_star,
                      1.2 * g_star)
        peak = minimize_scalar(lambda g, P=P: -float(flow_gap_force_N(g, P, C)),
                               bounds=(g_star, 5 * g_star), method="bounded",
                               options={"xatol": 1e-12}).x
        assert root == pytest.approx(g_star, rel=1e-9)
        assert peak == pytest.approx(1.5 * g_star, rel=1e-4)
        assert float(flow_gap_force_N(0.9 * g_star, P, C)) < 0.0  # repulsion inside g*
        tail = flow_gap_force_N(np.array([20e-3, 40e-3]), P, C)
        assert tail[0] / tail[1] == pytest.approx(4.0, rel=0.02)
        assert C.grid_standoff_m > 1.5 * g_star
        stars.append(g_star)
    assert 0.1e-3 < stars[1] < 0.3e-3
    assert stars[0] > stars[1] > stars[2]


def test_suction_on_the_grid_and_across_the_grasp_gap():
    """F(h) is the gap law at g = h + g_s: F(0) / F(5 mm) is set by g_s (about 36 at 1 mm,
    a little less with the repulsion)."""
    F = suction_force_N(np.array([0.0, 5e-3]), 105.0, C)
    assert F[0] == pytest.approx(float(flow_gap_force_N(C.grid_standoff_m, 105.0, C)))
    assert 30.0 < F[0] / F[1] < 36.0


def test_leak_is_self_consistent_and_local():
    """lambda solves lambda = 1 / (1 + K lambda F0 / Q) (root finder), and a porous strip 5 mm
    off the face leaks far less than one on the grid (the leak scales with the local deficit)."""
    P, t = 105.0, 0.3e-3
    Q = supply_flow_m3_per_s(P, C)
    K = C.permeance_ref_m_per_sPa * C.permeance_ref_thickness_m / t
    F0 = float(suction_force_N(0.0, P, C))
    lam = brentq(lambda x: x - 1.0 / (1.0 + K * x * F0 / Q), 1e-6, 1.0)
    assert float(leak_factor(F0, P, t, C)) == pytest.approx(lam, rel=1e-9)
    on_grid = porous_factor(P, t, True, C)
    at_5mm = porous_factor(P, t, True, C, h_m=5e-3)
    assert on_grid < 0.9
    assert 0.97 < at_5mm < 1.0
    assert porous_factor(P, t, False, C) == 1.0


class _Flat:
    """A strip's handles as the AirField reads them: N links of 5 mm, thickness, width."""

    def __init__(self, n: int = 40, ell: float = 5e-3, thickness: float = 0.5e-3) -> None:
        self.num_links, self.thickness_m, self.width_m = n, thickness, 0.05
        self.lengths_m = np.full(n, ell)


def _field(strip: object, c: PneumaticConstants, redirect: bool = False) -> AirField:
    return AirField(constants=c, strip=strip, pressure_kpa=105.0, porous=False,  # type: ignore
                    redirect=redirect, t_air_on_s=0.0, duration_s=1.0, seeds=[0])


def _shape(strip: _Flat, *, edge_s: float, peel_deg: float = 0.0, peel_from: float = 0.02,
           h_m: float = 0.0) -> tuple[np.ndarray, ...]:
    """Nodes (free end first) of a strip whose gripped edge is at s = edge_s on a face pointing
    down (x_T = +x, z_T = -z, the face at z = 0): parallel to the face h_m below it (on the
    grid by default) up to s = peel_from, then peeling away from the face (downwards) at
    peel_deg; link tangents and centres."""
    n = strip.num_links
    z_c = -h_m - 0.5 * strip.thickness_m  # the centre line half a thickness below h
    pts = [complex(edge_s, z_c)]
    ang = np.deg2rad(peel_deg)
    for _ in range(n):
        p = pts[-1]
        d = np.exp(-1j * ang) if p.real >= peel_from else 1.0
        pts.append(p + strip.lengths_m[0] * d)
    nodes = np.array(pts[::-1])[None, :]  # free end first
    d = np.diff(nodes, axis=1)
    return d / np.abs(d), nodes, nodes[:, :-1] + 0.5 * d


def _suction_total(c: PneumaticConstants, **shape: float) -> float:
    strip = _Flat()
    e, nodes, centres = _shape(strip, **shape)
    field = _field(strip, c)
    out = field.link_forces(e, nodes, centres, np.array([1.0 + 0j]), np.array([-1j]),
                            np.array([0j]), 0.5)
    assert out is not None
    return float(np.abs(out[0].sum()))


def _face_share(c: PneumaticConstants, s_from: float, moment: int) -> float:
    """The integral of s^moment x law 3's pressure (1/r^2 - 1/R^2 on the annulus r0 ... R)
    over the part of the face where s > s_from, over its integral on the whole face, for a
    strip at least as wide as the face: over the angle in closed form (the arc where
    r cos phi > s_from), over r with scipy's quad (an oracle independent of the field's
    tables)."""
    R, r0 = c.face_radius_m, c.inner_radius_m

    def ring(r: float) -> float:
        u = float(np.clip(s_from / r, -1.0, 1.0))
        arc = 2.0 * np.arccos(u) if moment == 0 else 2.0 * r * np.sqrt(1.0 - u * u)
        return (1.0 / r**2 - 1.0 / R**2) * r * arc

    kink = [abs(s_from)] if r0 < abs(s_from) < R else None
    part = quad(ring, r0, R, points=kink, epsabs=0.0, epsrel=1e-10, limit=200)[0]
    full = quad(lambda r: (1.0 / r**2 - 1.0 / R**2) * r * 2.0 * np.pi, r0, R,
                epsrel=1e-12)[0]
    return part / full


def test_suction_on_a_parallel_strip_is_the_face_integral_wherever_its_nodes_fall():
    """Law 3 over each link's span: a strip of 10 mm links parallel to the face 4 mm off it
    gets, in total, the gap law F(h) x the share of the face it covers, and the moment of the
    face's pressure distribution about the face's centre, however its nodes fall against the
    face (the strip shifted 0 ... 9 mm; the oracle: the pressure integrated over the face
    with scipy: the whole face's weight to 1e-9, a part to 0.5 %). A link's centre sample of
    the weight, the form before, gave totals from 0.83 to 1.40 x F(h) across these
    placements."""
    strip = _Flat(n=12, ell=10e-3)  # 50 mm wide: it spans the face
    assert strip.width_m >= 2.0 * C.face_radius_m
    h, P = 4e-3, 105.0
    F_h = float(suction_force_N(h, P, C))
    field = _field(strip, C)
    axes = (np.array([1.0 + 0j]), np.array([-1j]), np.array([0j]))
    R = C.face_radius_m
    cases = [(-R - 0.03 + dx, 1.0, 0.0) for dx in np.arange(0.0, 10e-3, 1e-3)]
    for edge in (-0.6 * R, 0.1 * R, 0.7 * R):  # the gripped edge over the face
        cases.append((edge, _face_share(C, edge, 0),
                      _face_share(C, edge, 1)))
    for edge, share, first_moment in cases:
        e, nodes, centres = _shape(strip, edge_s=edge, h_m=h)
        out = field.link_forces(e, nodes, centres, *axes, 0.5)
        assert out is not None
        total = out.suction.sum()
        assert total.real == pytest.approx(0.0, abs=1e-15)
        # pulled up, towards the face: the whole face's weight exactly wherever the nodes
        # fall; a part of it to the law-3 table's accuracy (its 0.125 mm knots)
        assert total.imag == pytest.approx(F_h * share, rel=1e-9 if share == 1.0 else 5e-3)
        # the moment about the face centre, about -y_S: Im(conj(c) f) + each link's own
        moment = float(((centres.conjugate() * out.suction).imag + out.suction_moment).sum())
        assert moment == pytest.approx(F_h * first_moment, rel=5e-3, abs=1e-4 * F_h * R)


def test_depressurisation_peel_and_slide():
    """A flat strip covering the face gets the local-gap law whatever the rim weight; a peel
    at A, or the gripped edge slid inside the far rim, loses suction over the whole face, more
    with the whole rim opening (beta = 1: a slide 10 mm in loses over a quarter) than with the
    calibrated share, none at beta = 0."""
    R = C.face_radius_m
    full, local, none = (C, PneumaticConstants(**{**C.__dict__, "rim_opening_weight": 1.0}),
                         PneumaticConstants(**{**C.__dict__, "rim_opening_weight": 0.0}))
    # (names: ``full`` the calibrated share, ``local`` the whole mean opening, ``none`` the
    # local-gap law)
    flat = {c.rim_opening_weight: _suction_total(c, edge_s=-R - 5e-3)
            for c in (full, local, none)}
    assert len({round(v, 12) for v in flat.values()}) == 1
    peel = {c.rim_opening_weight: _suction_total(c, edge_s=-R - 5e-3, peel_deg=20.0,
                                                 peel_from=0.015) for c in (full, local, none)}
    assert peel[0.0] > peel[C.rim_opening_weight] > peel[1.0]
    # the gripped edge 10 mm inside the far rim: less suction the more of the opening counts
    slid = {c.rim_opening_weight: _suction_total(c, edge_s=-R + 10e-3)
            for c in (full, local, none)}
    assert slid[1.0] < 0.75 * slid[0.0]
    assert slid[0.0] > slid[C.rim_opening_weight] > slid[1.0]


def test_jet_load_never_exceeds_the_momentum_the_jet_carries():
    """With a drag coefficient 1000 x too large the rim jet's total load on the strip is
    clipped to 2 mdot V_R / pi exactly; with the estimate it stays below it."""
    R = C.face_radius_m
    strip = _Flat()
    # a plate across the jet 2 mm past the A rim: a strip hanging from the rim (the face
    # points down, so z_T's "in front" is -z_S), links normal to the jet
    nodes = np.array([[complex(R + 2e-3, -i * 1e-3) for i in range(strip.num_links + 1)]])
    d = np.diff(nodes, axis=1)
    e, centres = d / np.abs(d), nodes[:, :-1] + 0.5 * d
    bound = jet_force_bound_N(105.0, C)
    for cd, clipped in ((C.drag_coefficient, False), (1000 * C.drag_coefficient, True)):
        c = PneumaticConstants(**{**C.__dict__, "drag_coefficient": cd,
                                  "turbulence_intensity": 0.0})
        out = _field(strip, c).link_forces(e, nodes, centres, np.array([1.0 + 0j]),
                                           np.array([-1j]), np.array([0j]), 0.5)
        assert out is not None
        total = abs(out[1].sum())
        assert total > 0.0
        if clipped:
            assert total == pytest.approx(bound, rel=1e-9)
        else:
            assert total < bound


@pytest.mark.parametrize("edge_over_R", [-1.2, -0.5, 0.0, 0.4, 0.9])
def test_sealed_fraction_is_the_covered_segment_of_the_face(edge_over_R):
    """A strip flat on the face from its gripped edge at s = e to beyond the A rim seals the
    circular segment s > e: (acos(u) - u sqrt(1 - u^2)) / pi of the face, u = e / R."""
    R = C.face_radius_m
    strip = _Flat(n=30)
    _, nodes, _ = _shape(strip, edge_s=edge_over_R * R)
    u = float(np.clip(edge_over_R, -1.0, 1.0))
    expected = (np.arccos(u) - u * np.sqrt(1 - u * u)) / np.pi
    got = sealed_fraction(strip, nodes, np.array([1.0 + 0j]), np.array([-1j]),  # type: ignore
                          np.array([0j]), R)
    assert float(got[0]) == pytest.approx(expected, abs=0.02)



@pytest.mark.parametrize("beta", [0.0, 0.4375, 1.0])
def test_mean_exit_gap_of_a_half_uncovered_rim(beta):
    """A strip flat on the grid from the face's centre to past the A rim leaves the far half of
    the rim uncovered: g_e = g_s + beta x (half the rim at the uncovered gap, half at 0)."""
    c = PneumaticConstants(**{**C.__dict__, "rim_opening_weight": beta})
    strip = _Flat()
    _, nodes, _ = _shape(strip, edge_s=0.0)
    g_e = _field(strip, c).mean_exit_gap(nodes, np.array([1.0 + 0j]), np.array([-1j]),
                                         np.array([0j]))
    assert float(g_e[0]) == pytest.approx(c.grid_standoff_m + beta * 0.5 * c.uncovered_gap_m,
                                          rel=1e-12)
