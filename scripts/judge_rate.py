"""How much the study's verdicts depend on the rate at which "held" is judged.

    python scripts/judge_rate.py [--results docs/pressure_study_results.csv]
                                 [--materials 1,2,3,4] [--methods ABCD] [--trials 10]
                                 [--rate-hz 500] [--workers 2] [-o judge_rate.csv]

The pressure study judges "held" (``cell.judge``: the strip seals at least half of the face)
on the state sampled at the ``study`` scenario's 50 Hz, and a lift is lost at its first
unsealed sample after the lift began; the cell judges at the sensor's 500 Hz. This script
reruns, for each material and method of a study's results, the study's trials (seeds 0 to
``--trials``) at P_min and at P_min - 5 kPa on planar carriers (one batch per pressure, the
study's scenario, the whole schedule: no early stop), samples the state at ``--rate-hz``, and
judges every trial twice from the same run: at ``--rate-hz`` and at the study's 50 Hz (every
n-th sample). It prints, per pressure, how many verdicts the faster judge flips, and for each
trial the longest spell (s) with the face unsealed after the lift began: a strip that unseals
for a few milliseconds and seals again is lost by the rule, however briefly.

Nothing here changes the study; it measures one of its assumptions (docs/pressure-study.md).
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from functools import partial
from pathlib import Path

import numpy as np
import pandas as pd

from dexlift.cell.cli.common import BadFlagError, material_method_lists
from dexlift.cell.io import write_with
from dexlift.cell.judge import lost_stage, summarise
from dexlift.cell.lift_batch import simulate_lift_batch
from dexlift.cell.scenario import load_scenario
from dexlift.cell.scenario_settings import FIELD_RANGES
from dexlift.cell.schedule import TcpSchedule
from dexlift.cell.study_trials import STEP_KPA, nominal_path, placement_noise

STUDY_RATE_HZ = load_scenario(name="study").simulation.sensor_rate_hz
"""The rate the ``study`` scenario judges at (models/cell/scenarios.yaml: 50 Hz)."""


def longest_unsealed_s(t: np.ndarray, held: np.ndarray, *, t_from_s: float,
                       period_s: float) -> float:
    """The longest run of consecutive unsealed samples at or after ``t_from_s``, in s (a run
    of n samples counts n periods)."""
    best = run = 0
    for h in held[t >= t_from_s]:
        run = 0 if h else run + 1
        best = max(best, run)
    return best * period_s


def judged_at(df: pd.DataFrame, schedule: TcpSchedule, every: int) -> tuple[bool, str]:
    """(held, stage lost in) from every ``every``-th sample (those at multiples of the slower
    period, t = 0 included)."""
    sub = df.iloc[::every].reset_index(drop=True)
    s = summarise(sub, schedule)
    return bool(s["held"]), lost_stage(s, schedule)


def one_pressure(job: tuple[int, str, float], *, seeds: list[int], rate_hz: float) -> list[dict]:
    """The trials ``seeds`` of one material and method at one pressure, judged at both rates."""
    material_number, method, pressure = job
    sc = load_scenario(name="study")
    sc = sc.with_simulation(sensor_rate_hz=rate_hz)
    paths = [nominal_path(sc, material_number, method, placement_noise(sc, s)[0]) for s in seeds]
    outs = simulate_lift_batch(material=sc.material_of(material_number), method=method,
                               pressure_kpa=pressure, seeds=seeds, paths=paths, scenario=sc,
                               stop_when_dropped=False)
    every = round(rate_hz / STUDY_RATE_HZ)
    rows = []
    for seed, out in zip(seeds, outs, strict=True):
        df, schedule = out.samples, out.schedule
        if df is None or schedule is None:
            raise RuntimeError("the batch returned no samples")
        slow_held, slow_lost = judged_at(df, schedule, every)
        rows.append({
            "material": material_number, "method": method, "pressure_kpa": pressure,
            "seed": seed, "held_fast": out.held, "lost_in_fast": out.lost_in,
            "held_50hz": slow_held, "lost_in_50hz": slow_lost,
            "longest_unsealed_s": longest_unsealed_s(
                df["t_s"].to_numpy(), df["held"].to_numpy(), t_from_s=schedule.t_lift_start_s,
                period_s=1.0 / rate_hz),
            "min_sealed_after_lift": float(df["sealed_fraction"][
                df["t_s"] >= schedule.t_lift_start_s].min())})
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", type=Path, default=Path("docs/pressure_study_results.csv"),
                    help="a study's results.csv (`dexlift pressure -o`)")
    ap.add_argument("--materials", default="1,2,3,4")
    ap.add_argument("--methods", default="ABCD")
    ap.add_argument("--trials", type=int, default=10, help="confirmations (seeds 0..N)")
    ap.add_argument("--rate-hz", type=float, default=500.0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("-o", "--output", type=Path)
    args = ap.parse_args()
    try:
        jobs, p_min = _jobs(args)
    except BadFlagError as err:
        print(err, file=sys.stderr)
        return 2
    seeds = list(range(args.trials + 1))
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        parts = list(pool.map(partial(one_pressure, seeds=seeds, rate_hz=args.rate_hz), jobs))
    table = pd.DataFrame([row for part in parts for row in part])
    table["at"] = np.where(table.pressure_kpa == table.apply(
        lambda r: p_min[(r.material, r.method)], axis=1), "P_min", "P_min - 5")
    print(summary(table, args.rate_hz).to_string(index=False))
    if args.output is not None:
        write_with(args.output, partial(table.to_csv, index=False, float_format="%.6g"))
        print(f"wrote {args.output}", file=sys.stderr)
    return 0


def _jobs(args) -> tuple[list[tuple[int, str, float]], dict[tuple[int, str], float]]:
    """The (material, method, pressure) batches to run, and the study's P_min, from the
    flags (``BadFlagError`` on bad input)."""
    materials, methods = material_method_lists(args.materials, args.methods)
    every = args.rate_hz / STUDY_RATE_HZ
    top = FIELD_RANGES["simulation.sensor_rate_hz"][1]
    if not (STUDY_RATE_HZ < args.rate_hz <= top and abs(every - round(every)) < 1e-9):
        raise BadFlagError(f"--rate-hz: expected a whole multiple of {STUDY_RATE_HZ:g} Hz above "
                             f"it, up to {top:g} Hz, got {args.rate_hz:g}")
    if args.workers < 1:
        raise BadFlagError(f"--workers: expected 1 or more, got {args.workers}")
    if not 0 <= args.trials <= 50:
        raise BadFlagError(f"--trials: expected 0-50, got {args.trials}")
    try:
        results = pd.read_csv(args.results)
        p_min = {(int(r.material), str(r.method)): float(r.p_min_kpa)
                 for r in results.itertuples()}
    except (OSError, ValueError, AttributeError, pd.errors.ParserError) as err:
        raise BadFlagError(f"--results: cannot read a study's results from {args.results}: "
                        f"{err}") from None
    jobs = []
    for n in materials:
        for m in methods:
            if (n, m) not in p_min or not np.isfinite(p_min[(n, m)]):
                raise BadFlagError(f"--results: no finite P_min for material {n}, method {m} in "
                                f"{args.results}")
            jobs += [(n, m, p_min[(n, m)]), (n, m, p_min[(n, m)] - STEP_KPA)]
    return jobs, p_min


def summary(table: pd.DataFrame, rate_hz: float) -> pd.DataFrame:
    """Per pressure (P_min, P_min - 5): trials held at 50 Hz and at ``rate_hz``, verdicts
    flipped each way, and the median longest unsealed spell of the flipped ones."""
    rows = []
    for at, g in table.groupby("at"):
        lost_fast_only = g[g.held_50hz & ~g.held_fast]
        rows.append({"at": at, "trials": len(g), "held_50hz": int(g.held_50hz.sum()),
                     f"held_{rate_hz:g}hz": int(g.held_fast.sum()),
                     "lost_only_fast": len(lost_fast_only),
                     "held_only_fast": int((~g.held_50hz & g.held_fast).sum()),
                     "median_spell_of_those_s": (float(lost_fast_only.longest_unsealed_s.median())
                                                 if len(lost_fast_only) else float("nan"))})
    return pd.DataFrame(rows)


if __name__ == "__main__":
    sys.exit(main())
