"""The air field's step compiled with numba: the numpy reference's arithmetic, in one call per
plant step.

``air_step`` computes what ``cell.air_field.AirField.step_reference`` computes (the strips'
planar kinematics, laws 2-8 on every link, the chains' generalized forces J^T F and the
suction's reactions on the grippers) from the same inputs, operation for operation in the
reference's order and with numpy's own rules for complex products, absolute values, row sums
and interpolation (``cell.numpy_rules``), so its results are the reference's **bit for bit**
(equal values, a zero's sign aside; tested: ``tests/test_air_kernel.py``), where every rule
reproduces numpy (``cell.numpy_rules.NUMPY_RULES_EXACT``) and the state is finite:
``AirField.step`` runs the reference otherwise. The numpy reference stays the readable
statement of the laws (``cell.air_field``) and this kernel's oracle; the pneumatic system runs
this one (``cell.scenario_settings.AIR_KERNELS``). Compiled on first use and cached on disk (numba's
``cache=True``: about 15 s once per machine; dropped when ``cell.numpy_rules`` changes,
``drop_stale_cache``).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import NamedTuple

import numpy as np
from numba import njit

from dexlift.cell import numpy_rules
from dexlift.cell.numpy_rules import (
    cabs,
    cmul,
    drop_stale_cache,
    interp,
    pairwise_sum,
    pairwise_sum_complex,
    unit,
)

__all__ = ["KernelGeometry", "KernelLaw", "air_step"]

# this module's cached functions inline the rules: recompile them after the rules change
drop_stale_cache(Path(__file__), [Path(numpy_rules.__file__)])


class KernelGeometry(NamedTuple):
    """The field's constants as ``air_step`` reads them (the strip's thickness,
    ``cell.air_laws.PneumaticConstants``' fields of the same names, and two derived ones),
    passed as ``np.array(KernelGeometry(...))``: numba dispatches an array several times
    faster than a named tuple, and the kernel reads it by the indices below."""

    thickness_m: float
    face_radius_m: float
    grid_standoff_m: float
    exit_gap_m: float
    jet_spread_tan: float
    uncovered_gap_m: float
    rim_opening_weight: float
    permeance_m_per_sPa: float
    """Law 5's permeance K of this strip's thickness (m/(s Pa))."""
    jet_scale: float
    """The share of the rim jet's momentum that meets the strip (0 where G2 sends it all
    away)."""


class KernelLaw(NamedTuple):
    """Laws 2 and 6 and the supply at this moment's pressure (``AirField._laws_at``), passed
    as ``np.array(KernelLaw(...))``."""

    A_Nm2: float
    """Law 2's scale: F(g) = A / g^2 (1 - g* / g) (N m^2)."""
    g_star_m: float
    jet_bound_N: float
    """The rim jet's momentum flux (N): no jet force on a side exceeds it x ``jet_scale``."""
    drag_factor: float
    """Law 6's drag per unit overlap: J0(P) x its drag per J0."""
    supply_flow_m3_per_s: float
    """Law 1's supply flow Q (m^3/s; 1 where no leak applies)."""


# indices of the kernel's geo and law arrays (compile-time constants)
(THICKNESS, FACE_RADIUS, STANDOFF, EXIT_GAP, SPREAD, UNCOVERED_GAP, RIM_WEIGHT, PERMEANCE,
 JET_SCALE) = range(len(KernelGeometry._fields))
A_SCALE, G_STAR, JET_BOUND, DRAG, FLOW = range(len(KernelLaw._fields))


@njit(cache=True)
def _mean_exit_gap(nodes: np.ndarray, xT: complex, zT: complex, pT: complex,
                   s_rim: np.ndarray, half_t: float, cap: float, rim_weight: float,
                   standoff: float, fused: bool) -> float:
    """``AirField.mean_exit_gap`` of one strip (its nodes, free end first)."""
    n = nodes.shape[0]
    s_n = np.empty(n)
    h_n = np.empty(n)
    for m in range(n):  # from the gripped edge towards A
        rel = nodes[n - 1 - m] - pT
        s = cmul(rel.real, rel.imag, xT.real, -xT.imag, fused).real
        s_n[m] = s if m == 0 or s > s_n[m - 1] else s_n[m - 1]
        h = cmul(rel.real, rel.imag, zT.real, -zT.imag, fused).real - half_t
        h_n[m] = min(max(h, 0.0), cap)
    g = np.empty(s_rim.shape[0])
    for j in range(s_rim.shape[0]):
        g[j] = interp(s_rim[j], s_n, h_n, cap, cap)
    return rim_weight * (pairwise_sum(g) / s_rim.shape[0]) + standoff


@njit(cache=True)
def _chain(q: np.ndarray, ell: np.ndarray, thick: float, e: np.ndarray, nodes: np.ndarray,
           centres: np.ndarray) -> None:
    """``Strip.planar_kinematics`` of one strip (positions q) into e, nodes and centres."""
    N = ell.shape[0]
    d = np.empty(N, dtype=np.complex128)
    phi = 0.0
    for j in range(N):
        phi = q[2] if j == 0 else phi + q[2 + j]
        e[j] = unit(phi)
        d[j] = complex(ell[j] * e[j].real, ell[j] * e[j].imag)
    base = complex(q[0], q[1] + 0.5 * thick)
    nodes[0] = base
    acc = d[0]
    for j in range(N):
        if j > 0:
            acc = acc + d[j]
        nodes[j + 1] = acc + base
        centres[j] = nodes[j + 1] - complex(0.5 * d[j].real, 0.5 * d[j].imag)


@njit(cache=True)
def _over_face(s: float, reach: float, z: float, Rf: float, thick: float) -> bool:
    """A link's span along x_T, s +- reach, overlaps the face, its centre not behind it."""
    return s - reach < Rf and s + reach > -Rf and z > -thick


@njit(cache=True)
def _suction_row(e: np.ndarray, nodes: np.ndarray, span: tuple,
                 axes: tuple[complex, complex, complex], tables: tuple, geo: np.ndarray,
                 law: np.ndarray, rules: tuple[bool, bool, int], out: np.ndarray,
                 tau: np.ndarray) -> None:
    """Laws 2-5 on one strip's links over the footprint (``AirField._suction``) into out,
    their moments about the link centres into tau; ``span``: the links' (s, z, a = e . x_T,
    reach = |a| l / 2)."""
    s, z, along, reach = span
    xT, zT, pT = axes
    _, half_ell, s_tab, W_tab, M_tab, s_rim = tables
    thick, Rf, standoff = geo[THICKNESS], geo[FACE_RADIUS], geo[STANDOFF]
    porous, fused, _ = rules
    half_t = 0.5 * thick
    N = s.shape[0]
    n_tab = s_tab.shape[0]
    F = np.zeros(N)
    sig = np.zeros(N)
    g_e = _mean_exit_gap(nodes, xT, zT, pT, s_rim, half_t, geo[UNCOVERED_GAP],
                         geo[RIM_WEIGHT], standoff, fused)
    for j in range(N):
        if _over_face(s[j], reach[j], z[j], Rf, thick):
            lo, hi = s[j] - reach[j], s[j] + reach[j]
            w = interp(hi, s_tab, W_tab, W_tab[0], W_tab[n_tab - 1]) \
                - interp(lo, s_tab, W_tab, W_tab[0], W_tab[n_tab - 1])
            m1 = interp(hi, s_tab, M_tab, M_tab[0], M_tab[n_tab - 1]) \
                - interp(lo, s_tab, M_tab, M_tab[0], M_tab[n_tab - 1])
            a = along[j]
            ok = w > 0.0 and a != 0.0
            ds = (m1 / w if ok else 0.0) - s[j]
            sg = ds / a if ok else 0.0
            sg = min(max(sg, -half_ell[j]), half_ell[j])
            sig[j] = sg
            b = e[j].real * zT.real + e[j].imag * zT.imag
            g = max(z[j] + sg * b - half_t, 0.0) + standoff
            g = max(g, g_e)
            F[j] = max(w, 0.0) * (law[A_SCALE] / (g * g)) * (1.0 - law[G_STAR] / g)
    if porous:
        F0 = max(pairwise_sum(F), 0.0)
        lam = 2.0 / (1.0 + math.sqrt(1.0 + 4.0 * geo[PERMEANCE] * F0
                                      / law[FLOW]))
        for j in range(N):
            F[j] = F[j] * lam
    for j in range(N):  # sig is 0 off the face, where out is a zero too
        out[j] = cmul(-F[j], 0.0, zT.real, zT.imag, fused)
        tau[j] = sig[j] * (e[j].real * out[j].imag - e[j].imag * out[j].real)


@njit(cache=True)
def _jet_row(e: np.ndarray, s: np.ndarray, z: np.ndarray, axes: tuple[complex, complex, complex],
             xi_k: np.ndarray, tables: tuple, geo: np.ndarray, law: np.ndarray,
             turbulence: complex, rules: tuple[bool, bool, int], out: np.ndarray) -> None:
    """Laws 6 and 8 on one strip's links outside the footprint (``AirField._jet``) into out."""
    xT, zT, _ = axes
    half_ell = tables[1]
    Rf, exit_gap, spread = geo[FACE_RADIUS], geo[EXIT_GAP], geo[SPREAD]
    _, fused, cabs_mode = rules
    N = s.shape[0]
    mean = np.empty(N, dtype=np.complex128)
    drag_C = np.empty(N)
    Cx = cmul(law[DRAG], 0.0, xT.real, xT.imag, fused)
    for j in range(N):
        abs_s = abs(s[j])
        dd = abs_s - Rf
        half = half_ell[j] * abs(cmul(e[j].real, e[j].imag, zT.real, -zT.imag, fused).real)
        spread_d = spread * dd
        top = exit_gap + spread_d
        overlap = max(min(z[j] + half, top) + min(half - z[j], spread_d), 0.0)
        drag_C[j] = overlap / ((top + spread_d) * abs_s) if dd >= 0.0 else 0.0
        sg = 1.0 if s[j] > 0.0 else (-1.0 if s[j] < 0.0 else 0.0 * s[j])
        mean[j] = cmul(drag_C[j] * sg, 0.0, Cx.real, Cx.imag, fused)
    bound = geo[JET_SCALE] * law[JET_BOUND]
    clips = np.ones(2)  # the rim at +x_T, the one at -x_T: each jet clipped on its own
    side = np.empty(N, dtype=np.complex128)
    for m, sign in enumerate((1.0, -1.0)):
        for j in range(N):
            side[j] = mean[j] if s[j] * sign > 0.0 else 0.0
        tot = pairwise_sum_complex(side)
        total = cabs(tot.real, tot.imag, cabs_mode)
        if total > bound:
            clips[m] = bound / max(total, 1e-300)
    for j in range(N):
        clip = clips[0] if s[j] > 0.0 else (clips[1] if s[j] < 0.0 else 1.0)
        v = cmul(drag_C[j], 0.0, turbulence.real, turbulence.imag, fused)
        v = cmul(v.real, v.imag, xi_k[j], 0.0, fused)
        v = cmul(v.real, v.imag, e[j].real, e[j].imag, fused)
        jet = mean[j] + v
        out[j] = cmul(clip, 0.0, jet.real, jet.imag, fused)


@njit(cache=True)
def _generalized_row(f: np.ndarray, tau: np.ndarray, nodes: np.ndarray, centres: np.ndarray,
                     fused: bool, gen: np.ndarray) -> None:
    """J^T F of one chain into gen: the root's (x_S, z_S) take the sum of the forces, joint j
    the moment about node j of the forces on links j ... N-1 and of the suction's moments
    tau about their centres (``AirField.step_reference``)."""
    N = f.shape[0]
    F_acc = f[N - 1]
    M_acc = cmul(centres[N - 1].real, -centres[N - 1].imag, F_acc.real, F_acc.imag,
                  fused).imag + tau[N - 1]
    for j in range(N - 1, -1, -1):
        if j < N - 1:
            F_acc = F_acc + f[j]
            M_acc = M_acc + (cmul(centres[j].real, -centres[j].imag, f[j].real, f[j].imag,
                                  fused).imag + tau[j])
        gen[2 + j] = M_acc - cmul(nodes[j].real, -nodes[j].imag, F_acc.real, F_acc.imag,
                                   fused).imag
    gen[0] = F_acc.real
    gen[1] = F_acc.imag


@njit(cache=True)
def _reaction_row(suction: np.ndarray, tau: np.ndarray, centres: np.ndarray, p_SG: complex,
                  fused: bool) -> tuple[complex, float]:
    """(the suction's reaction force on the gripper, its moment about y_S at the gripper's
    origin), from one strip's suction and its moments tau about the link centres."""
    tot = pairwise_sum_complex(suction)
    m = np.empty(suction.shape[0])
    for j in range(suction.shape[0]):
        r = centres[j] - p_SG
        m[j] = cmul(suction[j].real, suction[j].imag, r.real, -r.imag, fused).imag + tau[j]
    return complex(-tot.real, -tot.imag), pairwise_sum(m)


@njit(cache=True)
def _spans(centres: np.ndarray, e: np.ndarray, axes: tuple[complex, complex, complex],
           half_ell: np.ndarray, span: tuple, Rf: float, thick: float, fused: bool) -> bool:
    """Each link's centre along x_T and z_T, a = e . x_T and its reach |a| l / 2 along x_T
    into ``span`` (s, z, along, reach); whether any link is over the face."""
    s, z, along, reach = span
    xT, zT, pT = axes
    any_inside = False
    for j in range(centres.shape[0]):
        rel = centres[j] - pT
        s[j] = cmul(rel.real, rel.imag, xT.real, -xT.imag, fused).real
        z[j] = cmul(rel.real, rel.imag, zT.real, -zT.imag, fused).real
        along[j] = e[j].real * xT.real + e[j].imag * xT.imag
        reach[j] = abs(along[j]) * half_ell[j]
        any_inside = any_inside or _over_face(s[j], reach[j], z[j], Rf, thick)
    return any_inside


@njit(cache=True)
def _finite(Q: np.ndarray, frames: tuple, y_SG: np.ndarray) -> bool:
    """Every position, frame and offset finite (no NaN, no inf)."""
    for k in range(Q.shape[0]):
        for i in range(Q.shape[1]):
            if not math.isfinite(Q[k, i]):
                return False
        for v in frames:
            if not (math.isfinite(v[k].real) and math.isfinite(v[k].imag)):
                return False
        if not math.isfinite(y_SG[k]):
            return False
    return True


@njit(cache=True)
def air_step(Q: np.ndarray, frames: tuple, y_SG: np.ndarray, xi: np.ndarray, tables: tuple,
             geo: np.ndarray, law: np.ndarray, turbulence: complex,
             rules: tuple[bool, bool, int],
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool, bool]:
    """One step's air forces of K strips (``AirField.step_reference``'s, bit for bit), if
    the state is finite.

    Args:
        Q: the strips' positions (K, nq) (planar joint x, z, theta, then the joint angles).
        frames: (x_T, z_T, p_STc, p_SG), each (K,) complex: each gripper's classic TCP axes
            and origin, and its body's origin, in S's x-z plane.
        y_SG: each gripper body origin's y_S (K,).
        xi: this step's vibration draws (K, N).
        tables: (link lengths, their halves, the face weight integrals' s, W and M, law 4's
            rim positions), 1-D arrays.
        geo: the field's constants (``KernelGeometry``'s fields, an array).
        law: laws 2 and 6 and the supply flow at this moment (``KernelLaw``'s, an array).
        turbulence: C x i x turbulence intensity (the reference's Python complex).
        rules: (porous: law 5 applies, ``NUMPY_FUSES_CMUL``, ``NUMPY_CABS_MODE``).

    Returns:
        (the total link forces f (K, N) complex, the generalized forces (K, nq), the reaction
        rows [tau; f] in S (K, 6), the suction's moments about the link centres (K, N),
        whether any gripper has a reaction, whether the state is finite: if not, nothing is
        computed, and the caller runs the reference, whose NaN and inf propagate as numpy's
        do).
    """
    x_T, z_T, p_STc, p_SG = frames
    K, nq = Q.shape
    N = nq - 2
    thick, Rf = geo[THICKNESS], geo[FACE_RADIUS]
    fused = rules[1]
    f = np.zeros((K, N), dtype=np.complex128)
    gen = np.empty((K, nq))
    w_S = np.zeros((K, 6))
    moments = np.zeros((K, N))
    if not _finite(Q, frames, y_SG):
        return f, gen, w_S, moments, False, False
    e = np.empty(N, dtype=np.complex128)
    nodes = np.empty(N + 1, dtype=np.complex128)
    centres = np.empty(N, dtype=np.complex128)
    suction = np.zeros(N, dtype=np.complex128)
    jet = np.zeros(N, dtype=np.complex128)
    s = np.empty(N)
    z = np.empty(N)
    along = np.empty(N)
    reach = np.empty(N)
    half_ell = tables[1]
    any_reaction = False
    for k in range(K):
        _chain(Q[k], tables[0], thick, e, nodes, centres)
        axes = (x_T[k], z_T[k], p_STc[k])
        any_inside = _spans(centres, e, axes, half_ell, (s, z, along, reach), Rf, thick, fused)
        suction[:] = 0.0
        tau = moments[k]  # zero until the suction writes it
        if any_inside:
            _suction_row(e, nodes, (s, z, along, reach), axes, tables, geo, law, rules,
                         suction, tau)
        jet[:] = 0.0
        if geo[JET_SCALE] > 0.0:
            _jet_row(e, s, z, axes, xi[k], tables, geo, law, turbulence, rules, jet)
        for j in range(N):
            f[k, j] = suction[j] + jet[j]
        _generalized_row(f[k], tau, nodes, centres, fused, gen[k])
        F_G, m_y = _reaction_row(suction, tau, centres, p_SG[k], fused)
        any_reaction = any_reaction or F_G.real != 0.0 or F_G.imag != 0.0
        ry = -y_SG[k]
        w_S[k, 0] = ry * F_G.imag
        w_S[k, 1] = m_y
        w_S[k, 2] = -ry * F_G.real
        w_S[k, 3] = F_G.real
        w_S[k, 5] = F_G.imag
    return f, gen, w_S, moments, any_reaction, True
