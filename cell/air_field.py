"""The air-force field of K grippers on K strips: the laws of ``cell.air_laws`` applied to
every link, in the strip frame S's x-z plane, as one set of array operations per step.

``AirField`` holds the per-step constants hoisted out of the step (the face weight table, the
jet's momentum flux, the vibration draws) and evaluates, from the links' tangents and centres
and each gripper's classic-TCP axes, the suction on the links inside the face's footprint and
the rim jet's drag and vibration on those outside (laws 2-9). ``cell.pneumatic`` wraps it in a
Drake system.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from dexlift.cell.air_forces import LinkForces, StepForces, same_forces
from dexlift.cell.air_kernel import KernelGeometry, KernelLaw, air_step
from dexlift.cell.air_laws import (
    PneumaticConstants,
    face_weight_integrals,
    gap_law,
    jet_force_bound_N,
    leak_factor,
    rim_momentum_flux_N,
    supply_flow_m3_per_s,
)
from dexlift.cell.face_heights import heights_along_face
from dexlift.cell.numpy_rules import NUMPY_CABS_MODE, NUMPY_FUSES_CMUL, NUMPY_RULES_EXACT
from dexlift.cell.strip import Strip

FloatArray = NDArray[np.float64]

RIM_SAMPLES = 24
"""Rim angles over the half circle at which law 4 reads the strip's exit gap."""
MAX_LINKS = 64
"""The most links ``AirField.step`` runs compiled (the kernel's row sums are numpy's pairwise
sums of up to 64 complex items); longer strips run the numpy reference."""


_kernel_trusted = True
"""False once a field's first compiled step differed from the reference in this process (a
stale numba cache, or numpy loops the probe did not see): every later step runs the
reference."""


class AirField:
    """The air forces' laws for K identical strips (see the module docstring)."""

    def __init__(self, *, constants: PneumaticConstants, strip: Strip, pressure_kpa: float,
                 porous: bool, redirect: bool, t_air_on_s: float, duration_s: float,
                 seeds: Sequence[int], release: tuple[float, float] | None = None) -> None:
        """
        Args:
            constants: the laws' constants.
            strip: one of the K strips (all have its links and thickness).
            pressure_kpa: gauge supply pressure P (kPa).
            porous: the material's porous flag (law 5).
            redirect: True for G2 (law 6's redirected fraction).
            t_air_on_s: when the valve opens (s).
            duration_s: length of the random vibration sequence (s); beyond it, it repeats.
            seeds: the K strips' vibration seeds.
            release: (t_start_s, tau_s) of an exponential pressure release, or None.
        """
        self._c = constants
        self._strip = strip
        self._P = float(pressure_kpa)
        self._release = None if release is None else (float(release[0]), float(release[1]))
        self._t_on = float(t_air_on_s)
        self._is_porous = bool(porous)
        self._kernel_checked = False  # the first compiled step is checked (``_checked``)
        self._jet_scale = (1.0 - constants.g2_redirected_fraction) if redirect else 1.0
        self._init_laws(pressure_kpa, duration_s, list(seeds))

    @property
    def constants(self) -> PneumaticConstants:
        """The laws' constants."""
        return self._c

    def _init_laws(self, pressure_kpa: float, duration_s: float, seeds: list[int]) -> None:
        """The laws' per-step constants (hoisted out of the step) and the vibration draws."""
        c, s0 = self._c, self._strip
        self._s_tab, self._W_tab, self._M_tab = face_weight_integrals(c, s0.width_m)
        n_vib = int(np.ceil(duration_s * c.vibration_rate_hz)) + 1
        # (n_vib, K, N): strip k's draws are those of a single lift with its seed
        self._xi = np.stack([np.random.default_rng(sd).standard_normal((n_vib, s0.num_links))
                             for sd in seeds], axis=1)
        self._ell = np.asarray(s0.lengths_m, dtype=np.float64)
        self._half_t = 0.5 * s0.thickness_m
        self._half_ell = 0.5 * self._ell
        self._thickness = s0.thickness_m
        self._Rf = c.face_radius_m
        self._standoff = c.grid_standoff_m
        self._exit_gap = c.exit_gap_m
        self._spread = c.jet_spread_tan
        self._vib_rate = c.vibration_rate_hz
        self._i_turbulence = 1j * c.turbulence_intensity
        # law 6's drag = J0(P) x drag_per_J0 x overlap / (b (R + d))
        self._drag_per_J0 = self._jet_scale * c.face_radius_m * 0.5 * c.drag_coefficient \
            * s0.width_m
        self._uncovered = c.uncovered_gap_m
        # law 4's rim: M angles phi_j = (j + 1/2) pi / M over the half circle (the strip is
        # uniform across its width, so the other half repeats them), at s_j = R cos phi_j
        self._s_rim = c.face_radius_m * np.cos((np.arange(RIM_SAMPLES) + 0.5) * np.pi
                                                / RIM_SAMPLES)
        self._rim_weight = c.rim_opening_weight
        # law 5's permeance K of this thickness, and its supply flow memoised (``_leak``)
        self._permeance = c.permeance_ref_m_per_sPa * c.permeance_ref_thickness_m \
            / s0.thickness_m
        # the kernel's geometry (``cell.air_kernel.air_step``'s ``geo``)
        self._geo = np.array(KernelGeometry(
            thickness_m=s0.thickness_m, face_radius_m=c.face_radius_m,
            grid_standoff_m=c.grid_standoff_m, exit_gap_m=c.exit_gap_m,
            jet_spread_tan=c.jet_spread_tan, uncovered_gap_m=c.uncovered_gap_m,
            rim_opening_weight=c.rim_opening_weight, permeance_m_per_sPa=self._permeance,
            jet_scale=self._jet_scale))
        self._tables = (self._ell, self._half_ell, self._s_tab, self._W_tab, self._M_tab,
                        self._s_rim)
        self._rules = (self._is_porous, NUMPY_FUSES_CMUL, NUMPY_CABS_MODE)
        self._leak_P = float("nan")
        self._leak_Q = 0.0
        # laws 2 and 6 at one pressure, memoised (``_laws_at``)
        self._law_P = float("nan")
        self._law = (0.0, 0.0, 0.0, 0.0)

    def pressure_at(self, t: float) -> float:
        """Supply pressure (kPa, gauge) at time t (law 9, and the optional release)."""
        if t < self._t_on:
            return 0.0
        P = self._P * min(1.0, (t - self._t_on) / max(self._c.valve_ramp_s, 1e-9))
        if self._release is not None and t > self._release[0]:
            P *= float(np.exp(-(t - self._release[0]) / self._release[1]))
        return P

    def _laws_at(self, P: float) -> tuple[float, float, float, float]:
        """(A, g*, the jet's momentum bound, its drag factor) of laws 2 and 6 at pressure P
        (kPa, the supply's at this moment: the valve ramp and the release included), memoised.
        The jet's momentum flux per unit rim length is J0 = rho Q V_R / (2 pi R), Q = Q(P)."""
        if self._law_P != P:
            c = self._c
            A, g_star = gap_law(P, c)
            flux = rim_momentum_flux_N(P, c)
            J0 = flux / (2.0 * np.pi * c.face_radius_m)
            self._law = (A, g_star, jet_force_bound_N(P, c), J0 * self._drag_per_J0)
            self._law_P = P
        return self._law

    def step_reference(self, Q: FloatArray, x_T: NDArray[np.complex128],
                       z_T: NDArray[np.complex128], p_STc: NDArray[np.complex128],
                       p_SG: NDArray[np.complex128], y_SG: FloatArray, t: float,
                       ) -> StepForces | None:
        """One plant step's air forces on the K strips, with numpy: the reference form of
        ``step`` (None while the air is off).

        ``Q`` (K, nq): the strips' positions; ``x_T``, ``z_T``, ``p_STc`` (K,): each gripper's
        classic TCP axes and origin in S's x-z plane; ``p_SG`` (K,) and ``y_SG`` (K,): its body
        origin there and its y_S."""
        e, nodes, centres = self._strip.planar_kinematics(Q)
        forces = self.link_forces(e, nodes, centres, x_T, z_T, p_STc, t)
        if forces is None:
            return None
        suction, jet, tau = forces
        f = suction + jet
        # J^T F of each planar chain: the root's (x_S, z_S) take the sum of the forces, the
        # root angle and joint j (about -y_S at node j, positive lifting) the moment of the
        # forces on links j ... N-1 about node j, sum Im(conj(c - n_j) f) + tau (the
        # suction's moment about each link's centre: it acts at the link's weight centroid).
        F = np.add.accumulate(f[:, ::-1], axis=1)[:, ::-1]
        M_n = np.add.accumulate(((centres.conjugate() * f).imag + tau)[:, ::-1],
                                axis=1)[:, ::-1]
        gen = np.empty(Q.shape)
        gen[:, 0] = F[:, 0].real
        gen[:, 1] = F[:, 0].imag
        np.subtract(M_n, (nodes[:, :-1].conjugate() * F).imag, out=gen[:, 2:])
        # The reaction -suction at the links' weight centroids (y_S = 0), about each gripper's
        # origin (at y_S = y_G), in S: rows (K, 6) [tau; f], None where no gripper has suction.
        F_G = -suction.sum(axis=1)
        w_S = None
        if F_G.any():
            m_y = ((suction * (centres - p_SG[:, None]).conjugate()).imag + tau).sum(axis=1)
            ry = -y_SG
            w_S = np.zeros((Q.shape[0], 6))
            w_S[:, 0] = ry * F_G.imag
            w_S[:, 1] = m_y
            w_S[:, 2] = -ry * F_G.real
            w_S[:, 3] = F_G.real
            w_S[:, 5] = F_G.imag
        return StepForces(f, gen, w_S, tau)

    def step(self, Q: FloatArray, x_T: NDArray[np.complex128], z_T: NDArray[np.complex128],
             p_STc: NDArray[np.complex128], p_SG: NDArray[np.complex128], y_SG: FloatArray,
             t: float) -> StepForces | None:
        """``step_reference``'s result, bit for bit, from the compiled kernel
        (``cell.air_kernel.air_step``); the reference itself for more than ``MAX_LINKS`` links,
        a porous leak at no supply flow, a state that is not finite (NaN and inf propagate as
        numpy's do), or where ``cell.numpy_rules`` does not reproduce numpy
        (``NUMPY_RULES_EXACT``). Each field's first compiled step is checked against the
        reference (0.6 ms); if they differ, a warning, and the reference for the rest of the
        process.

        Raises:
            ValueError: Q is not (K, N + 2) for this field's N-link strips, or a frame array
                not (K,), K the vibration draws' strips.
        """
        K, N = self._xi.shape[1], self._ell.shape[0]
        if Q.shape != (K, N + 2) or x_T.shape != (K,) or z_T.shape != (K,) \
                or p_STc.shape != (K,) or p_SG.shape != (K,) or y_SG.shape != (K,):
            raise ValueError(f"air step: expected Q of shape {(K, N + 2)} and frames of "
                             f"shape {(K,)}, got {Q.shape} and "
                             f"{[np.shape(v) for v in (x_T, z_T, p_STc, p_SG, y_SG)]}")
        P = self.pressure_at(t)
        if P <= 0.0:
            return None
        A, g_star, jet_bound, drag = self._laws_at(P)
        flow = self._supply_flow(P) if self._is_porous else 1.0
        if N > MAX_LINKS or flow <= 0.0 or not NUMPY_RULES_EXACT or not _kernel_trusted:
            return self.step_reference(Q, x_T, z_T, p_STc, p_SG, y_SG, t)
        k = int(t * self._vib_rate) % self._xi.shape[0]
        law = np.array(KernelLaw(A, g_star, jet_bound, drag, flow))
        c = np.ascontiguousarray
        frames = tuple(c(v, np.complex128) for v in (x_T, z_T, p_STc, p_SG))
        f, gen, w_S, tau, any_reaction, finite = air_step(
            c(Q, np.float64), frames, c(y_SG, np.float64), self._xi[k], self._tables,
            self._geo, law, drag * self._i_turbulence, self._rules)
        if not finite:
            return self.step_reference(Q, x_T, z_T, p_STc, p_SG, y_SG, t)
        out = StepForces(f, gen, w_S if any_reaction else None, tau)
        if not self._kernel_checked:
            return self._checked(out, self.step_reference(Q, x_T, z_T, p_STc, p_SG, y_SG, t))
        return out

    def _checked(self, out: StepForces, ref: StepForces | None) -> StepForces | None:
        """The field's first compiled step against the reference: the reference's result,
        and if they differ a warning and the reference from then on, in this process."""
        global _kernel_trusted
        self._kernel_checked = True
        if not same_forces(out, ref):
            _kernel_trusted = False
            warnings.warn("the compiled air step differs from its numpy reference here (a "
                          "stale numba cache? delete cell/__pycache__/air_kernel.*.nb[ic]): "
                          "running the reference", RuntimeWarning, stacklevel=3)
        return ref

    def link_forces(self, e: NDArray[np.complex128], nodes: NDArray[np.complex128],
                    centres: NDArray[np.complex128], x_T: NDArray[np.complex128],
                    z_T: NDArray[np.complex128], p_STc: NDArray[np.complex128], t: float,
                    ) -> LinkForces | None:
        """The suction (and its moment about each link's centre), and the jet + vibration,
        on every link of the K strips, complex x + i z in S (laws 2-9); None while the air
        is off.

        ``nodes`` (K, N + 1): the strips' centre-line nodes (free end first); ``x_T``, ``z_T``
        (K,): each gripper's classic TCP axes x_T and z_T (out of the face) in S's x-z plane;
        ``p_STc`` (K,): its origin. The hot path: every array operation here runs once per
        plant step for the whole batch.

        Returns:
            ``LinkForces``: the suction (K, N), zero on links whose span along x_T misses the
            footprints, its moment about each link centre (K, N), and the jet + vibration
            (K, N), zero on links whose centre is over a face.
        """
        P = self.pressure_at(t)
        if P <= 0.0:
            return None
        A, g_star, jet_bound, drag = self._laws_at(P)
        xTc, zTc = x_T.conjugate()[:, None], z_T.conjugate()[:, None]
        # (s, z): the link centres along x_T and z_T; Re(a conj(b)) = a . b for x + i z
        rel = centres - p_STc[:, None]
        s = (rel * xTc).real
        z = (rel * zTc).real
        abs_s = np.abs(s)
        # each link's span along x_T: its centre +- half its length projected on x_T
        along = e.real * x_T.real[:, None] + e.imag * x_T.imag[:, None]
        reach = np.abs(along) * self._half_ell
        inside = (s - reach < self._Rf) & (s + reach > -self._Rf) & (z > -self._thickness)
        suction = np.zeros(s.shape, dtype=np.complex128)
        tau = np.zeros(s.shape)
        if inside.any():
            suction, tau = self._suction(e, nodes, (s, z, along, reach), inside, x_T, z_T,
                                         p_STc, P, A, g_star)
        if self._jet_scale <= 0.0:
            return LinkForces(suction, np.zeros(s.shape, dtype=np.complex128), tau)
        return LinkForces(suction, self._jet(e, s, z, abs_s, zTc, x_T, t, drag, jet_bound),
                          tau)

    def _supply_flow(self, P: float) -> float:
        """Law 1's supply flow Q(P) (m^3/s), memoised per pressure."""
        if self._leak_P != P:
            self._leak_Q = supply_flow_m3_per_s(P, self._c)
            self._leak_P = P
        return self._leak_Q

    def _leak(self, F0_N: FloatArray, P: float) -> FloatArray:
        """``air_laws.leak_factor`` of the leak-free suctions F0 (K,) at pressure P, with the
        supply flow memoised per pressure (the same values)."""
        if self._supply_flow(P) <= 0.0:
            return leak_factor(F0_N, P, self._thickness, self._c)
        F0 = np.maximum(F0_N, 0.0)
        return 2.0 / (1.0 + np.sqrt(1.0 + 4.0 * self._permeance * F0 / self._leak_Q))

    def mean_exit_gap(self, nodes: NDArray[np.complex128], x_T: NDArray[np.complex128],
                      z_T: NDArray[np.complex128], p_STc: NDArray[np.complex128]) -> FloatArray:
        """g_e (K,) of law 4: the strips' mean flow gap around the rim, g_s + beta x the mean
        opening (m)."""
        g_rim = heights_along_face(nodes, x_T, z_T, p_STc, self._s_rim,
                                   half_thickness_m=self._half_t, cap_m=self._uncovered)
        # np.add.reduce / M is np.mean without its Python wrapper (the same values)
        return self._rim_weight * (np.add.reduce(g_rim, axis=1) / RIM_SAMPLES) + self._standoff

    def _suction(self, e: NDArray[np.complex128], nodes: NDArray[np.complex128],
                 span: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
                 inside: NDArray[np.bool_], x_T: NDArray[np.complex128],
                 z_T: NDArray[np.complex128], p_STc: NDArray[np.complex128], P: float,
                 A: float, g_star: float) -> tuple[NDArray[np.complex128], FloatArray]:
        """Laws 2-5 on the links over the footprints: F(g) w lambda along -z_T, w the face
        weight over the link's span [s - reach, s + reach] along x_T, at the span's weight
        centroid (sigma along the link from its centre; g there); and the moment about each
        link's centre, sigma Im(conj(e) f). ``span``: the links' (s, z) of their centres along
        x_T and z_T, a = e . x_T and reach = |a| l / 2 (K, N) each."""
        s, z, along, reach = span
        kk, ii = inside.nonzero()
        s_i, r_i = s[kk, ii], reach[kk, ii]
        lo, hi = s_i - r_i, s_i + r_i
        w = np.interp(hi, self._s_tab, self._W_tab) - np.interp(lo, self._s_tab, self._W_tab)
        m1 = np.interp(hi, self._s_tab, self._M_tab) - np.interp(lo, self._s_tab, self._M_tab)
        # the centroid's offset along x_T, then along the link (a = e . x_T, |a| > 0 where
        # w > 0), kept on the link against rounding where w is tiny
        a = along[kk, ii]
        ok = (w > 0.0) & (a != 0.0)
        ds = np.divide(m1, w, out=np.zeros(w.shape), where=ok) - s_i
        sig = np.divide(ds, a, out=np.zeros(w.shape), where=ok)
        half = self._half_ell[ii]
        sig = np.minimum(np.maximum(sig, -half), half)
        e_i, zT_i = e[kk, ii], z_T[kk]
        b = e_i.real * zT_i.real + e_i.imag * zT_i.imag
        g = np.maximum(z[kk, ii] + sig * b - self._half_t, 0.0) + self._standoff
        # law 4: each link sees the flow gap max(its own, the strip's mean exit gap)
        g_e = self.mean_exit_gap(nodes, x_T, z_T, p_STc)
        g = np.maximum(g, g_e[kk])
        F = np.zeros(s.shape)
        F[kk, ii] = np.maximum(w, 0.0) * (A / (g * g)) * (1.0 - g_star / g)
        if self._is_porous:
            F *= self._leak(F.sum(axis=1), P)[:, None]
        suction = -F * z_T[:, None]
        tau = np.zeros(s.shape)
        tau[kk, ii] = sig * (e_i.real * suction[kk, ii].imag - e_i.imag * suction[kk, ii].real)
        return suction, tau

    def _jet(self, e: NDArray[np.complex128], s: FloatArray, z: FloatArray, abs_s: FloatArray,
             zTc: NDArray[np.complex128], x_T: NDArray[np.complex128], t: float, C: float,
             jet_bound: float) -> NDArray[np.complex128]:
        """Laws 6 and 8 on the links outside the footprints (C: the drag factor at this
        moment's pressure); the mean load on each strip from each rim's jet clipped to the
        jet's momentum bound, the vibration scaled with it."""
        # the band at d = |s| - R past the rim spans z_T in [-spread d, h_e + spread d] (width
        # b, centred h_e / 2) and a link covers z +- half of z_T; links inside get none.
        d = abs_s - self._Rf
        half = self._half_ell * np.abs((e * zTc).real)
        spread_d = self._spread * d
        top = self._exit_gap + spread_d
        # min(z + half, top) - max(z - half, -spread d)
        overlap = np.maximum(np.minimum(z + half, top) + np.minimum(half - z, spread_d), 0.0)
        # drag = C overlap / (b (R + d)), R + d = |s|, b = top + spread d
        drag_C = np.divide(overlap, (top + spread_d) * abs_s, out=np.zeros(s.shape),
                           where=d >= 0.0)
        mean = drag_C * np.sign(s) * (C * x_T[:, None])
        bound = self._jet_scale * jet_bound
        clip = np.ones(s.shape)
        for side in (s > 0.0, s < 0.0):  # each rim's jet on its own
            total = np.abs(np.where(side, mean, 0.0).sum(axis=1))
            scale = np.where(total > bound, bound / np.maximum(total, 1e-300), 1.0)
            clip = np.where(side, scale[:, None], clip)
        k = int(t * self._vib_rate) % self._xi.shape[0]
        # along the jet (+-x_T) and, the vibration, normal to the link (i e = (-sin, cos))
        return clip * (mean + drag_C * (C * self._i_turbulence) * self._xi[k] * e)
