"""Cost of K planar trials simulated side by side in one plant (``cell.lift_batch``) against K
single lifts, measured in this run: the ratio behind ``bisect`` batching its confirmations, and
behind ``planar_trials`` splitting more than ``MAX_BATCH_COPIES`` of them over several plants.

    python scripts/bench_batch.py [--quick] [--sizes 1 2 4 10] [--repeats 1] [--material 4]
                                  [--method D] [--pressure 135]
    python scripts/bench_batch.py --compare-parking [--repeats 3] [--material 2] [--method A]
                                  [--pressure 125]

For each K, the wall time of one batch of trials (seeds 1..K) and of K = 1 (seed 1), median of
``--repeats``; prints each batch's cost in single lifts and the fit a + b K of that cost
(least squares). For each K above ``cell.study_trials.MAX_BATCH_COPIES`` (5) it also times
``planar_trials``, which splits them (``batch_chunks``: 10 as 5 + 5). The study scenario (20
links, 2 ms, 50 Hz judging).

``--compare-parking``: one batch of 10 (seeds 1..10) with its lost strips parked
(``cell.parking``, the default) and kept in the run (``park_lost=False``), alternately
``--repeats`` times (medians; defaults: material 2, method A, 125 kPa, where most copies are
lost in the lift and some hold), and whether both gave the same verdicts.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np

from dexlift.cell.lift_batch import simulate_lift_batch
from dexlift.cell.scenario import load_scenario
from dexlift.cell.study_trials import (
    MAX_BATCH_COPIES,
    batch_chunks,
    nominal_path,
    placement_noise,
    planar_trial,
    planar_trials,
)


def timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def compare_parking(material: int, method: str, pressure: float, repeats: int) -> None:
    """Prints the median wall times of one batch of 10 parked and unparked, their ratio and
    whether the verdicts agree."""
    sc = load_scenario(name="study")
    seeds = list(range(1, 11))
    paths = [nominal_path(sc, material, method, placement_noise(sc, s)[0]) for s in seeds]
    times: dict[bool, list[float]] = {True: [], False: []}
    verdicts: dict[bool, list] = {}
    for _ in range(repeats):
        for park in (True, False):
            t0 = time.perf_counter()
            outs = simulate_lift_batch(material=sc.material_of(material), method=method,
                                       pressure_kpa=pressure, seeds=seeds, paths=paths,
                                       scenario=sc, park_lost=park)
            times[park].append(time.perf_counter() - t0)
            verdicts[park] = [(o.held, o.lost_in) for o in outs]
    parked, kept = statistics.median(times[True]), statistics.median(times[False])
    lost = sum(not h for h, _ in verdicts[True])
    print(f"material {material}, method {method}, {pressure:g} kPa, 10 copies ({lost} lost): "
          f"parked {parked:.1f} s, kept {kept:.1f} s (medians of {repeats}), "
          f"{kept / parked:.2f} x; same verdicts: {verdicts[True] == verdicts[False]}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 2, 4, 10])
    ap.add_argument("--quick", action="store_true", help="sizes 1 and 4 only")
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--material", type=int, default=None, help="default 4 (--compare-parking: 2)")
    ap.add_argument("--method", default=None, help="default D (--compare-parking: A)")
    ap.add_argument("--pressure", type=float, default=None,
                    help="kPa (default 135; with --compare-parking 125)")
    ap.add_argument("--compare-parking", action="store_true",
                    help="instead: a batch of 10 with its lost strips parked and kept")
    args = ap.parse_args()
    if args.compare_parking:
        if args.repeats < 1:
            print("--repeats: expected 1 or more", file=sys.stderr)
            return 2
        compare_parking(2 if args.material is None else args.material,
                        args.method or "A",
                        125.0 if args.pressure is None else args.pressure, args.repeats)
        return 0
    args.material = 4 if args.material is None else args.material
    args.method = args.method or "D"
    args.pressure = 135.0 if args.pressure is None else args.pressure
    if args.quick:
        args.sizes = [1, 4]
    if min(args.sizes) < 1 or args.repeats < 1 or len(set(args.sizes) | {1}) < 2:
        print("--sizes: expected two or more batch sizes >= 1; --repeats: >= 1",
              file=sys.stderr)
        return 2
    sc = load_scenario(name="study")
    n, m, p = args.material, args.method, args.pressure
    planar_trial(sc, n, m, 5.0, 1)  # imports and first-build costs out of the timings
    cost, chunked = {}, {}
    for K in sorted(set(args.sizes) | {1}):
        seeds = list(range(1, K + 1))

        def run(seeds=seeds) -> None:
            if len(seeds) == 1:
                planar_trial(sc, n, m, p, 1)
            else:
                simulate_lift_batch(material=sc.material_of(n), method=m, pressure_kpa=p,
                                    seeds=seeds, scenario=sc,
                                    paths=[nominal_path(sc, n, m, placement_noise(sc, s)[0])
                                           for s in seeds])
        cost[K] = statistics.median(timed(run) for _ in range(args.repeats))
        if K > MAX_BATCH_COPIES:
            chunked[K] = statistics.median(
                timed(lambda seeds=seeds: planar_trials(sc, n, m, p, seeds))
                for _ in range(args.repeats))
    single = cost[1]
    print(f"material {n}, method {m}, {p:g} kPa; one lift {single:.2f} s")
    for K, t in cost.items():
        print(f"  K = {K:2d}: {t:7.2f} s = {t / single:5.2f} single lifts "
              f"({t / (K * single):.2f} of K singles)")
    Ks = np.array(list(cost), dtype=float)
    y = np.array([cost[K] / single for K in cost])
    b, a = np.polyfit(Ks, y, 1)
    print(f"  fit: a batch of K costs {a:.2f} + {b:.2f} K single lifts")
    for K, t in chunked.items():
        sizes = " + ".join(str(len(c)) for c in batch_chunks(list(range(K))))
        print(f"  K = {K:2d} in plants of {sizes} (planar_trials): {t:7.2f} s = "
              f"{t / single:5.2f} single lifts; one plant's time / this: {cost[K] / t:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
