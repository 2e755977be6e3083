"""Wall time of the whole minimum-pressure study (4 materials x 4 methods, ``bisect``, 10
confirmations, planar-carrier trials, 20 links) with 1 and with 2 local worker processes,
measured one after the other in this run; the speed-up is their ratio. Goals: <= 10 min with
2 workers on this 2-core machine, and >= 1.7 x from 1 to 2 workers. Both runs must give the
same table (same seeds, same results whatever the executor).

Usage: python scripts/bench_pressure.py [--quick] [--workers 1 2] [--model planar|cell]
  --quick: materials 1 and 2, methods A and D (4 searches) instead of 16.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from dexlift.cell.cli.common import BadFlagError, material_method_lists
from dexlift.cell.cli.progress import bar
from dexlift.cell.executors import make_executor
from dexlift.cell.pressure_study import run_study, study_specs
from dexlift.cell.scenario import load_scenario


def write_outputs(results, materials, out: Path, model: str, trials: int) -> None:
    from dexlift.cell.cli.pressure_cmd import write_study
    from dexlift.cell.quasi_static import estimates
    from dexlift.planning.materials import table1

    out.mkdir(parents=True, exist_ok=True)
    write_study(out / "results.csv", results, estimates({n: table1()[n] for n in materials}),
                protocol="bisect", confirm=trials, model=model)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--model", default="planar", choices=["planar", "cell"])
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--out", type=Path, default=None,
                    help="also write the first run's results.csv, results_trials.csv and chart "
                         "(as `dexlift pressure` does) into this directory")
    ap.add_argument("--compare-reruns", action="store_true",
                    help="instead: the study with bisect's failing confirmations rerun one "
                         "after another and then batched, on the most of --workers, side by "
                         "side (the same searches)")
    ap.add_argument("--materials", default=None, help="e.g. 3,4 (default: all, or --quick's)")
    ap.add_argument("--methods", default=None, help="e.g. CD (default: all, or --quick's)")
    args = ap.parse_args()
    materials, methods = ([1, 2], ["A", "D"]) if args.quick else ([1, 2, 3, 4], list("ABCD"))
    try:
        if args.materials or args.methods:
            materials, methods = material_method_lists(
                args.materials or ",".join(map(str, materials)), args.methods or "".join(methods))
        if any(w < 1 for w in args.workers) or args.trials < 1:
            raise BadFlagError(f"--workers and --trials: expected 1 or more, got "
                               f"{args.workers} and {args.trials}")
    except BadFlagError as err:
        print(err, file=sys.stderr)
        sys.exit(2)
    scenario = load_scenario(name="study")
    if args.compare_reruns:
        compare_reruns(scenario, materials, methods, args)
        return
    print(f"pressure study: materials {materials}, methods {''.join(methods)}, bisect, "
          f"{args.trials} confirmations, {args.model} trials, 20 links; goal <= 600 s with 2 "
          f"workers, speed-up >= 1.7 x", flush=True)
    walls, tables, last = {}, {}, None
    for workers in args.workers:
        t0 = time.perf_counter()
        with make_executor(workers=workers, scheduler=None) as executor:
            specs = study_specs(materials=materials, methods=methods, protocol="bisect",
                                confirm=args.trials, base_seed=0)
            with bar(total=len(specs), desc=f"{workers} worker(s)", unit="search") as done:
                results = run_study(scenario=scenario, specs=specs, model=args.model,
                                    executor=executor, progress=lambda *_: done.update(1))
        walls[workers] = time.perf_counter() - t0
        if args.out is not None and last is None:
            write_outputs(results, materials, args.out, args.model, args.trials)
        last = results
        tables[workers] = [(r.material, r.method, r.p_min_kpa, r.runs) for r in results]
        runs = sum(r.runs for r in results)
        busy = sum(r.wall_s for r in results)
        print(f"  {workers} worker(s): {walls[workers]:7.1f} s wall, {runs} runs, "
              f"{busy:7.1f} s of search time ({busy / walls[workers]:.2f} searches busy "
              f"on average)", flush=True)
    base = min(args.workers)
    for workers in sorted(args.workers):
        if workers != base:
            same = tables[workers] == tables[base]
            print(f"  speed-up {base} -> {workers} workers: {walls[base] / walls[workers]:.2f} x; "
                  f"same results: {same}")
    if 2 in walls:
        print(f"  goal <= 600 s with 2 workers: {'met' if walls[2] <= 600 else 'NOT met'} "
              f"({walls[2]:.0f} s)")
    if 1 in walls and 2 in walls:
        ratio = walls[1] / walls[2]
        print(f"  goal speed-up >= 1.7 x: {'met' if ratio >= 1.7 else 'NOT met'} ({ratio:.2f} x)")
    print("  results (material, method, p_min kPa, runs):")
    for row in tables[args.workers[-1]]:
        print(f"    {row[0]} {row[1]} {row[2]:g} {row[3]}")


def compare_reruns(scenario, materials, methods, args) -> None:
    """The same searches with ``reruns="sequential"`` and then ``"batched"``, each timed."""
    workers = max(args.workers)
    print(f"bisect's reruns: materials {materials}, methods {''.join(methods)}, "
          f"{args.trials} confirmations, {args.model} trials, {workers} worker(s)", flush=True)
    walls, tables = {}, {}
    for reruns in ("sequential", "batched"):
        t0 = time.perf_counter()
        with make_executor(workers=workers, scheduler=None) as executor:
            specs = study_specs(materials=materials, methods=methods, protocol="bisect",
                                confirm=args.trials, base_seed=0, reruns=reruns)
            with bar(total=len(specs), desc=reruns, unit="search") as done:
                results = run_study(scenario=scenario, specs=specs, model=args.model,
                                    executor=executor, progress=lambda *_: done.update(1))
        walls[reruns] = time.perf_counter() - t0
        tables[reruns] = [(r.material, r.method, r.p_min_kpa, r.runs) for r in results]
        print(f"  {reruns:10s}: {walls[reruns]:7.1f} s wall, {sum(r.runs for r in results)} "
              f"runs, {sum(r.wall_s for r in results):7.1f} s of search time", flush=True)
    print(f"  batched / sequential wall time: {walls['batched'] / walls['sequential']:.2f}")
    for a, b in zip(tables["sequential"], tables["batched"], strict=True):
        print(f"    {a[0]} {a[1]}: sequential {a[2]:g} kPa ({a[3]} runs), batched {b[2]:g} kPa "
              f"({b[3]} runs)")


if __name__ == "__main__":
    main()
