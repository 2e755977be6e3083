"""One study trial's threshold pressure at several plant time steps, with and without the grip's
stiction.

    python scripts/step_convergence.py [--materials 3] [--methods AD] [--seeds 8]
                                       [--steps 0.002,0.001] [--stiction both|on|off]
                                       [--start 150] [--workers 2] [-o table.csv]

For each method, trial seed, time step and stiction setting: the least pressure on the 5 kPa
grid at which that planar trial of the pressure study (the ``study`` scenario, the trial's own
placement noise and vibration seed) holds the strip, by ``grid_threshold_kpa`` from
``--start`` (monotone in the pressure, as the study's bisect assumes). With the stiction off
the scenario is the model before it (``simulation.grip_stiction: false`` with its calibration,
``air_constants: {rim_opening_weight: 0.203125}``; that beta was fitted with law 3 sampled at
the link centres and kappa 1.992, and is not refitted for the integrated law 3 and this
kappa, so the stiction-off rows are a comparison, not a calibrated model). A threshold that
moves with the step is not converged; the grip's creep, which the stiction removes, is
proportional to the step (docs/results.md, stiction on the grid).
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import math
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pandas as pd

from dexlift.cell.cli.common import BadFlagError, material_method_lists, report_table
from dexlift.cell.pressure_study import grid_threshold_kpa
from dexlift.cell.scenario import Scenario, load_scenario
from dexlift.cell.scenario_settings import MAX_TIME_STEP_S, SEED_RANGE
from dexlift.cell.study_trials import planar_trial

BETA_WITHOUT_STICTION = 0.203125
"""The rim-opening weight the calibration gave the model without the grip's stiction (with law
3 sampled at the link centres; not refitted since)."""


def trial_scenario(*, time_step_s: float, stiction: bool) -> Scenario:
    """The study's scenario at this step, with or without the grip's stiction (and then the
    calibration that model had)."""
    base = load_scenario(name="study")
    config = copy.deepcopy(base.plant_config)
    config.time_step = time_step_s
    air = dict(base.air_constants)
    if not stiction:
        air["rim_opening_weight"] = BETA_WITHOUT_STICTION
    return dataclasses.replace(
        base, plant_config=config, air_constants=air,
        simulation=dataclasses.replace(base.simulation, grip_stiction=stiction))


def one_threshold(job: tuple[int, str, int, float, bool, float]) -> dict:
    """The threshold of one (material, method, seed, step s, stiction, start kPa)."""
    n, method, seed, dt, stiction, start = job
    sc = trial_scenario(time_step_s=dt, stiction=stiction)
    probes: list[float] = []

    def held(p: float) -> bool:
        probes.append(p)
        return planar_trial(sc, n, method, p, seed)[0]

    return {"material": n, "method": method, "seed": seed, "time_step_s": dt,
            "grip_stiction": stiction, "threshold_kpa": grid_threshold_kpa(held, start),
            "probes": len(probes)}


def _parse(args) -> tuple[list[int], list[str], list[int], list[float], list[bool]]:
    materials, methods = material_method_lists(args.materials, args.methods)
    try:
        seeds = [int(v) for v in args.seeds.split(",")]
        if not seeds or any(not 0 <= s <= SEED_RANGE[1] for s in seeds):
            raise ValueError
    except ValueError:
        raise BadFlagError(f"--seeds: expected trial seeds 0-{SEED_RANGE[1]}, comma-separated, "
                           f"got {args.seeds!r}") from None
    try:
        steps = [float(v) for v in args.steps.split(",")]
        if not steps or any(not (math.isfinite(d) and 0 < d <= MAX_TIME_STEP_S) for d in steps):
            raise ValueError
    except ValueError:
        raise BadFlagError(f"--steps: expected time steps in (0, {MAX_TIME_STEP_S:g}] s, "
                           f"comma-separated, got {args.steps!r}") from None
    if not (math.isfinite(args.start) and 0 < args.start <= 600):
        raise BadFlagError(f"--start: expected a pressure in (0, 600] kPa, got {args.start}")
    if args.workers < 1:
        raise BadFlagError(f"--workers: expected 1 or more, got {args.workers}")
    stiction = {"both": [True, False], "on": [True], "off": [False]}[args.stiction]
    return materials, methods, seeds, steps, stiction


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--materials", default="3", help="Table 1's numbers, comma-separated")
    ap.add_argument("--methods", default="AD")
    ap.add_argument("--seeds", default="8", help="the trials' seeds, comma-separated")
    ap.add_argument("--steps", default="0.002,0.001", help="plant time steps (s)")
    ap.add_argument("--stiction", choices=("both", "on", "off"), default="both")
    ap.add_argument("--start", type=float, default=150.0, help="where each search starts (kPa)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("-o", "--output", type=Path)
    args = ap.parse_args()
    try:
        materials, methods, seeds, steps, stiction = _parse(args)
    except BadFlagError as err:
        print(err, file=sys.stderr)
        return 2
    jobs = [(n, m, s, dt, st, args.start) for n in materials for m in methods for s in seeds
            for st in stiction for dt in steps]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = list(pool.map(one_threshold, jobs))
    report_table(pd.DataFrame(rows), output=args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
