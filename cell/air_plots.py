"""Pictures of the air-force law and of the grip along a lift.

- ``air_law_figure``: law 2's force against gap (``cell.air_laws``) at three supply pressures,
  the grid standoff (where a strip on the grid sits) and the 5 mm grasp gap marked, beside the
  shape the radial-flow literature describes (repulsion ~ 1/h^3 at small gaps, a stable region,
  a peak, a decaying tail; Li & Kagawa 2014, ASME J. Fluids Eng. 2019), drawn normalised by the
  peak, where the law's curves at every pressure fall on one another.
- ``holding_margin_figure``: per method, along the lift, the friction margin f N_c / T_c from
  the grip's contact forces (``cell.grip_log``: 1 is sliding along the face) and the sealed
  share of the face (``cell.judge``), showing where each method is critical.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from scipy.optimize import brentq

from dexlift.cell.air_laws import PneumaticConstants, flow_gap_force_N, gap_law
from dexlift.cell.force_plots import STAGE_COLOURS
from dexlift.planning.methods import METHODS

GRASP_GAP_M = 5e-3
"""The gap across which the strip's end is drawn up in the grasp (m)."""


def air_law_figure(constants: PneumaticConstants, *,
                   pressures_kpa: Sequence[float] = (60.0, 105.0, 185.0),
                   end_weight_N: float | None = None) -> Figure:
    """Left: F (N) against the flow gap (mm), log-log, at each pressure; a strip on the grid
    is in the tail, the stable region and peak lie inside the grid standoff. With
    ``end_weight_N`` (the weight of the strip's end that must rise, e.g. q (C + D)), the gap
    from which each pressure draws it up (F = that weight): a lower pressure grips it from
    closer, as the paper observes.
    Right: F / F_peak against g / g_peak, the literature's curve shape."""
    fig = Figure(figsize=(11.0, 4.2), layout="constrained")
    ax, ax_n = fig.subplots(1, 2)
    g_s = constants.grid_standoff_m
    for i, P in enumerate(pressures_kpa):
        _, g_star = gap_law(P, constants)
        g = np.geomspace(1.02 * g_star, 25e-3, 400)
        F = flow_gap_force_N(g, P, constants)
        ax.plot(g * 1e3, F, color=f"C{i}", label=f"{P:g} kPa (g* = {g_star * 1e3:.2f} mm)")
        g_pk = 1.5 * g_star
        ax.plot([g_pk * 1e3], [float(flow_gap_force_N(g_pk, P, constants))], "o",
                color=f"C{i}", ms=4)
        ax_n.plot(g / g_pk, F / float(flow_gap_force_N(g_pk, P, constants)), color=f"C{i}",
                  lw=3.0 - i, alpha=0.7, label=f"{P:g} kPa")
    if end_weight_N is not None:
        ax.axhline(end_weight_N, color="0.4", lw=0.8, ls=":")
        ax.text(0.11, end_weight_N * 1.15, "weight of the end that must rise", fontsize=8,
                color="0.3")
        for i, P in enumerate(pressures_kpa):
            _, g_star = gap_law(P, constants)
            g_up = float(brentq(lambda g, P=P: float(flow_gap_force_N(g, P, constants))
                                - end_weight_N, 1.5 * g_star, 1.0))
            ax.plot([g_up * 1e3], [end_weight_N], "v", color=f"C{i}", ms=6)
            ax.annotate(f"h = {(g_up - g_s) * 1e3:.1f} mm", (g_up * 1e3, end_weight_N),
                        xytext=(-8, -14 - 10 * i), textcoords="offset points", fontsize=7,
                        color=f"C{i}")
    for g_mark, text, ls in ((g_s, "strip on the grid (g = g_s)", "-"),
                             (g_s + GRASP_GAP_M, "grasp: 5 mm below the grid", "--")):
        ax.axvline(g_mark * 1e3, color="0.3", ls=ls, lw=1.0)
        ax.text(g_mark * 1e3 * 1.04, 0.45, text, rotation=90, fontsize=8,
                transform=ax.get_xaxis_transform())
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("flow gap g (mm) = gap to the grid h + grid standoff g_s")
    ax.set_ylabel("suction on a sheet covering the face, F (N)")
    ax.set_title("law 2 (dots: the peak at 1.5 g*; the grid keeps g >= g_s)", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    x = np.geomspace(0.6, 30.0, 400)
    shape = (3.0 * x - 2.0) / x**3  # F / F_peak of A/g^2 - V/g^3 in g / g_peak (the law)
    ax_n.axhline(0.0, color="0.5", lw=0.8)
    for text, xy in (("repulsion ~ 1/h^3\n(Li & Kagawa 2014)", (0.62, -1.5)),
                     ("stable region", (0.72, 0.55)), ("peak", (1.05, 1.04)),
                     ("unstable, decaying tail ~ 1/h^2", (3.0, 0.45))):
        ax_n.annotate(text, xy, fontsize=8, color="0.25")
    ax_n.plot(x, shape, color="k", ls=":", lw=1.0, label="A/g^2 - V/g^3 (shape)")
    ax_n.axvline((g_s / (1.5 * gap_law(pressures_kpa[1], constants)[1])), color="0.3", lw=1.0)
    ax_n.set_xscale("log")
    ax_n.set_ylim(-2.0, 1.2)
    ax_n.set_xlabel("g / g_peak (vertical line: a strip on the grid at the middle pressure)")
    ax_n.set_ylabel("F / F_peak")
    ax_n.set_title("normalised: the literature's curve shape", fontsize=9)
    ax_n.legend(fontsize=8, loc="lower right")
    ax_n.grid(alpha=0.3, which="both")
    return fig


def holding_margin_figure(runs: Mapping[str, pd.DataFrame], *, friction: float,
                          title: str) -> Figure:
    """Top: the friction margin f N_c / T_c of each method along its lift (log scale; 1: the
    strip slides along the face). Bottom: the sealed share of the face. Time from each lift's
    start (s); the grasp is left out."""
    fig = Figure(figsize=(10.0, 6.0), layout="constrained")
    ax_m, ax_s = fig.subplots(2, 1, sharex=True)
    for i, (method, df) in enumerate(runs.items()):
        stage = df["stage"].to_numpy()
        keep = stage != "grasp"
        t = df["t_s"].to_numpy()[keep]
        t = t - t[0] if len(t) else t
        T = df["grip_tangential_N"].to_numpy()[keep]
        N = np.abs(df["grip_normal_N"].to_numpy()[keep])
        margin = np.divide(friction * N, T, out=np.full(T.shape, np.nan), where=T > 1e-6)
        label = METHODS[method].label if method in METHODS else method
        ax_m.plot(t, margin, color=f"C{i}", lw=0.9, label=label)
        ax_s.plot(t, df["sealed_fraction"].to_numpy()[keep], color=f"C{i}", lw=1.2)
        lost = ~df["held"].to_numpy()[keep]
        if lost.any():
            ax_s.plot([t[np.argmax(lost)]], [0.5], "x", color=f"C{i}", ms=8)
    ax_m.axhline(1.0, color="C3", lw=1.0, ls="--")
    ax_m.text(0.0, 1.02, "slides along the face", color="C3", fontsize=8)
    ax_m.set_yscale("log")
    ax_m.set_ylim(0.5, 20.0)
    ax_m.set_ylabel("friction margin f N_c / T_c")
    ax_m.legend(fontsize=8, loc="upper right")
    ax_m.grid(alpha=0.3, which="both")
    ax_s.axhline(0.5, color="C3", lw=1.0, ls="--")
    ax_s.text(0.0, 0.52, "lost below (x: where)", color="C3", fontsize=8)
    ax_s.set_ylim(0.0, 1.05)
    ax_s.set_ylabel("sealed share of the face")
    ax_s.set_xlabel("time since the lift began (s)")
    for ax in (ax_m, ax_s):
        ax.set_facecolor(STAGE_COLOURS["lift"])
    fig.suptitle(title)
    return fig
