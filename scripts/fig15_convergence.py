"""Fig. 15 for material 4, each method at its own P_min, and the convergence of its peaks.

    python scripts/fig15_convergence.py --pressures 155,150,135,135 [--links 20]
                                        [--steps 0.001,0.0005] [--workers 2] [-o DIR]
                                        [--cell-pmin] [--static-friction R]

Runs methods A-D in the cell (the robot follows its verified plan) at the given pressures
(kPa, A to D: each method's simulated P_min from the study), at the plant time step ``--steps``'
first (coarse) value and again at its second (fine) one (default 2 ms and 1 ms), and prints per
method the lift stage's peak |F| at the Nano17 at both steps and their ratio (the issue's goal:
within 15 %), the same after a DAQ low-pass filter (``LOWPASS_HZ``), the grasp stage's mean
and the hold's standard deviation. With -o, writes the coarse step's Fig. 15 and
holding-margin pictures and the table there (``dexlift compare`` draws the same pictures for
one time step).

With ``--cell-pmin`` each method runs instead at its own P_min *in the cell*: the least
pressure on the 5 kPa grid at which the cell's lift (the nominal placement, seed 0, no
placement noise) holds the strip at both time steps, searched from ``--pressures`` (doubling
steps down while it holds or up while it fails, then bisection; assuming, as the study's
bisect does, that holding is monotone in the pressure). The planar study's P_min and the
cell's differ by the robot's dynamics and the placement noise (the judge's rate, 50 Hz in the
study against the sensor's 500 Hz in the cell, flips no study trial: ``scripts/judge_rate.py``);
the probes are written to ``cell_pmin_probes.csv``.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from concurrent.futures import ProcessPoolExecutor
from functools import partial
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.signal import butter, lfilter

from dexlift.cell.air_plots import holding_margin_figure
from dexlift.cell.cell_sim import simulate_cell_lift
from dexlift.cell.cli.common import BadFlagError, checked_static_friction_ratio
from dexlift.cell.cli.simulate_cmd import method_pressures
from dexlift.cell.force_plots import fig15_force_profiles
from dexlift.cell.io import write_with
from dexlift.cell.lift_sim import LiftOptions
from dexlift.cell.pressure_study import grid_threshold_kpa
from dexlift.cell.samples import SimulationDivergedError
from dexlift.cell.scenario import load_scenario
from dexlift.planning.materials import material
from dexlift.planning.methods import METHODS

MATERIAL = 4


def one(method: str, pressure_kpa: float, time_step_s: float, links: int,
        static_friction_ratio: float = 1.0) -> pd.DataFrame:
    sc = load_scenario(name="default").with_simulation(
        num_links=links, static_friction_ratio=static_friction_ratio)
    sc = dataclasses.replace(sc, material=MATERIAL).with_plant_config(time_step=time_step_s)
    r = simulate_cell_lift(scenario=sc, material=material(MATERIAL), method=method,
                           pressure_kpa=pressure_kpa, options=LiftOptions(log_grip=True))
    return r.samples.assign(held_at_end=bool(r.summary["held"]))


LOWPASS_HZ = 10.0
"""The DAQ low-pass filter applied to the peaks' second reading: a causal 2nd-order Butterworth
at 10 Hz on each force component at the sample rate (an ESTIMATE of a force/torque logging
pipeline: no filter setting of the paper's Nano17 pipeline is published; 10 Hz keeps the
paper's Fig. 15 time scale, stages of seconds, and removes the step-size-dependent impacts)."""


def lowpass_F(df: pd.DataFrame) -> np.ndarray:
    """|F| after ``LOWPASS_HZ``'s filter on Fx, Fy, Fz (N)."""
    fs = 1.0 / float(np.median(np.diff(df["t_s"].to_numpy())))
    b, a = butter(2, LOWPASS_HZ / (0.5 * fs))
    F = np.column_stack([lfilter(b, a, df[c].to_numpy()) for c in ("Fx_N", "Fy_N", "Fz_N")])
    return np.linalg.norm(F, axis=1)


def stats(df: pd.DataFrame) -> dict:
    lift, hold, grasp = (df[df.stage == s] for s in ("lift", "hold", "grasp"))
    filtered = lowpass_F(df)[(df.stage == "lift").to_numpy()]
    return {"held": bool(df["held_at_end"].iloc[0]), "peak_lift_N": float(lift.F_N.max()),
            "peak_lift_filtered_N": float(filtered.max()),
            "grasp_mean_N": float(grasp.F_N[grasp.t_s > grasp.t_s.max() - 0.5].mean()),
            "hold_std_N": float(hold.F_N.std())}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pressures", required=True, help="A,B,C,D in kPa")
    ap.add_argument("--links", type=int, default=20, help="strip links (default 20, as the study)")
    ap.add_argument("--steps", default="0.002,0.001",
                    help="coarse,fine plant time steps (s), default 0.002,0.001")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("-o", "--output-dir", type=Path)
    ap.add_argument("--static-friction", type=float, default=1.0, metavar="R",
                    help="mu_s / mu_k of the lying strip on the covering (dexlift.cell."
                         "breakaway; default 1: one coefficient, as the study)")
    ap.add_argument("--cell-pmin", action="store_true",
                    help="run each method at its own P_min in the cell, searched from "
                         "--pressures on the 5 kPa grid (module docstring)")
    args = ap.parse_args()
    try:
        pressures = method_pressures(args.pressures)  # as `dexlift compare --method-pressures`
    except argparse.ArgumentTypeError as err:
        print(f"--pressures: {err}", file=sys.stderr)
        return 2
    bad, (coarse, fine) = _checked_steps_and_workers(args)
    if bad:
        print(bad, file=sys.stderr)
        return 2
    if args.cell_pmin:
        runs, pressures, probes = _searched_runs(pressures, (coarse, fine), args)
    else:
        jobs = [(m, dt) for dt in (coarse, fine) for m in METHODS]
        with ProcessPoolExecutor(max_workers=args.workers) as pool:
            runs = dict(zip(jobs, pool.map(partial(_run, pressures=pressures, links=args.links,
                                                   ratio=args.static_friction),
                                           jobs), strict=True))
        probes = []
    failed = {job: r for job, r in runs.items() if isinstance(r, str)}
    for reason in dict.fromkeys(failed.values()):  # once each
        print(reason, file=sys.stderr)
    if failed:
        return 1
    rows = []
    for m in METHODS:
        a, b = stats(runs[(m, coarse)]), stats(runs[(m, fine)])
        rows.append({"method": m, "pressure_kpa": pressures[m], "coarse_step_s": coarse,
                     "fine_step_s": fine, "held_coarse": a["held"], "held_fine": b["held"],
                     "peak_lift_coarse_N": a["peak_lift_N"], "peak_lift_fine_N": b["peak_lift_N"],
                     "peak_ratio_coarse_over_fine": a["peak_lift_N"] / b["peak_lift_N"],
                     "peak_filtered_coarse_N": a["peak_lift_filtered_N"],
                     "peak_filtered_fine_N": b["peak_lift_filtered_N"],
                     "filtered_ratio": a["peak_lift_filtered_N"] / b["peak_lift_filtered_N"],
                     "grasp_mean_coarse_N": a["grasp_mean_N"],
                     "grasp_mean_fine_N": b["grasp_mean_N"],
                     "hold_std_coarse_N": a["hold_std_N"], "hold_std_fine_N": b["hold_std_N"]})
    table = pd.DataFrame(rows)
    print(table.to_string(index=False, float_format="%.4f"))
    if args.output_dir is not None:
        out = args.output_dir
        at = "A-D at " + " / ".join(f"{pressures[m]:g}" for m in METHODS) + " kPa"
        step = f"{coarse * 1e3:g} ms step"
        two = {m: runs[(m, coarse)] for m in METHODS}
        mat = material(MATERIAL)
        for name, fig in (
                ("fig15_forces.png", fig15_force_profiles(
                    two, title=f"|F| at the Nano17, material {MATERIAL}, {at}, {step} "
                               "(simulated; cf. paper Fig. 15)")),
                ("holding_margin_material4.png", holding_margin_figure(
                    two, friction=mat.f_gripper,
                    title=f"Holding margin, material {MATERIAL}, {at}, {step}"))):
            write_with(out / name, partial(fig.savefig, dpi=120, format="png"))
        if probes:
            write_with(out / "cell_pmin_probes.csv",
                       partial(pd.DataFrame(probes).to_csv, index=False))
        write_with(out / "fig15_convergence.csv",
                   lambda tmp: table.to_csv(tmp, index=False, float_format="%.6g"))
        for (m, dt), df in runs.items():
            write_with(out / f"run_{m}_{dt * 1e3:g}ms.csv",
                       partial(df.to_csv, index=False, float_format="%.6g"))
        print(f"wrote {out}", file=sys.stderr)
    return 0


def _run(job: tuple[str, float], *, pressures: dict[str, float], links: int,
         ratio: float = 1.0) -> pd.DataFrame | str:
    """One run, or the one-line reason it stopped (a diverged run is reported, not drawn)."""
    method, dt = job
    try:
        return one(method, pressures[method], dt, links, ratio)
    except SimulationDivergedError as err:
        return f"method {method} at {dt * 1e3:g} ms: {err}"


def _checked_steps_and_workers(args) -> tuple[str, tuple[float, float]]:
    """("", (coarse, fine)) from --steps, or (the one-line error, (nan, nan)) for a bad
    --workers, --steps or --static-friction."""
    if args.workers < 1:
        return f"--workers: expected 1 or more, got {args.workers}", (math.nan, math.nan)
    try:
        coarse, fine = map(float, args.steps.split(","))
        if not 0.0 < fine < coarse <= 0.01:
            raise ValueError
    except ValueError:
        return (f"--steps: expected coarse,fine (s) with 0 < fine < coarse <= 0.01, got "
                f"{args.steps!r}"), (math.nan, math.nan)
    try:
        checked_static_friction_ratio("--static-friction", args.static_friction)
    except BadFlagError as err:
        return str(err), (math.nan, math.nan)
    return "", (coarse, fine)


def _searched_runs(start: dict[str, float], steps: tuple[float, float], args,
                   ) -> tuple[dict, dict[str, float], list[dict]]:
    """``--cell-pmin``: each method's search (one per worker), its runs at its P_min per time
    step, the P_mins and the probes."""
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        found = dict(zip(METHODS, pool.map(
            partial(_cell_pmin, steps=steps, links=args.links, ratio=args.static_friction),
            METHODS, [start[m] for m in METHODS]), strict=True))
    runs, pressures, probes = {}, {}, []
    for m, (p, at_p, log) in found.items():
        if not math.isfinite(p):
            runs[(m, steps[0])] = (f"method {m}: no pressure up to the rated one holds the strip "
                                   "in the cell at both steps")
            runs[(m, steps[1])] = runs[(m, steps[0])]
            continue
        pressures[m] = p
        runs.update({(m, dt): df for dt, df in at_p.items()})
        probes += [{"method": m, **row} for row in log]
    print(pd.DataFrame(probes).to_string(index=False), file=sys.stderr)
    return runs, pressures, probes


def _cell_pmin(method: str, start_kpa: float, *, steps: tuple[float, float], links: int,
               ratio: float = 1.0) -> tuple[float, dict[float, pd.DataFrame | str], list[dict]]:
    """``--cell-pmin``'s search for one method: (its P_min in the cell, the runs at P_min per
    time step, the probes), by ``cell.pressure_study.grid_threshold_kpa`` from ``start_kpa``.
    A probe holds if the lift holds at the coarse step and then at the fine one (a probe that
    fails at the coarse step is not run at the fine one); a diverged run is a failed probe. If
    none holds up to the rated pressure: (inf, no runs, the probes)."""
    log: list[dict] = []
    cache: dict[float, dict[float, pd.DataFrame | str]] = {}

    def holds(p: float) -> bool:
        runs: dict[float, pd.DataFrame | str] = {}
        ok = True
        for dt in steps:
            r = _run((method, dt), pressures={method: p}, links=links, ratio=ratio)
            runs[dt] = r
            ok = not isinstance(r, str) and bool(r["held_at_end"].iloc[0])
            if not ok:
                break
        cache[p] = runs
        log.append({"pressure_kpa": p, **{f"held_{dt * 1e3:g}ms": (
            not isinstance(r, str) and bool(r["held_at_end"].iloc[0])) for dt, r in runs.items()}})
        return ok

    best = grid_threshold_kpa(holds, start_kpa)
    if not math.isfinite(best):
        return best, {}, log
    return best, cache[best], log


if __name__ == "__main__":
    sys.exit(main())
