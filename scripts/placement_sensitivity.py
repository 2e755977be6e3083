"""How each method's threshold pressure depends on where the strip lies along its length.

    python scripts/placement_sensitivity.py [--materials 3,4] [--methods AD]
                                            [--dx-mm=-4,-3,-2,-1,0,2,4,6,8] [--seed 0]
                                            [--start results.csv] [--workers 2]
                                            [--scenario-text YAML] [-o DIR]

The pressure study's trials differ by a seeded placement noise (``cell.study_trials``: the
strip lies dx further along x_S than the planned path assumes, dx ~ N(0, 2 mm), an ESTIMATE);
a search's P_min is the largest of its 11 trials' thresholds, so the trials with the largest
|dx| can set it. This script isolates that: for each material, method and dx it finds the
least pressure on the 5 kPa grid at which one planar trial (the study's scenario with
``--scenario-text``'s overrides, vibration seed ``--seed``, the strip shifted by dx and
nothing else) holds the strip, assuming, as the
study's bisect does, that holding is monotone in the pressure. A strip shifted by dx < 0
(towards -x_S, its free end's side) has its gripped edge |dx| nearer the face: C, the edge's
overhang beyond the face (5 mm), becomes C + dx, and the lifted length L grows by |dx|; dx > 0
the reverse.

Writes ``placement_thresholds.csv`` (material, method, dx_mm, C_mm, threshold_kpa, probes),
its resolved scenario (``placement_thresholds.csv.scenario.yaml``) and
``placement_thresholds.png`` (threshold against dx, a panel per material) into ``-o``.
"""

from __future__ import annotations

import argparse
import math
import sys
from concurrent.futures import ProcessPoolExecutor
from functools import partial
from pathlib import Path

import pandas as pd

from dexlift.cell.cli.common import BadFlagError, material_method_lists, study_p_min_kpa
from dexlift.cell.io import write_with
from dexlift.cell.lift_sim import LiftOptions, simulate_lift
from dexlift.cell.pressure_study import grid_threshold_kpa
from dexlift.cell.scenario import Scenario, load_scenario, save_resolved
from dexlift.cell.scenario_settings import SEED_RANGE
from dexlift.cell.study_trials import nominal_path, outcome
from dexlift.planning.errors import InputError
from dexlift.planning.paths import LiftPath

DEFAULT_START_KPA = 100.0
"""Where a search starts when ``--start`` gives no P_min for its material and method."""


def trial_held(pressure_kpa: float, *, scenario: Scenario, material_number: int, method: str,
               path: LiftPath, seed: int) -> bool:
    """One planar trial of ``scenario`` along ``path`` (the nominal one, shifted)."""
    r = simulate_lift(material=scenario.material_of(material_number), method=method,
                      pressure_kpa=pressure_kpa, seed=seed, scenario=scenario, path=path,
                      options=LiftOptions(stop_when_dropped=True, visuals=False))
    return outcome(r)[0]


def one_search(job: tuple[int, str, float, float], *, seed: int, scenario: Scenario) -> dict:
    """The threshold of one (material, method, dx m, start kPa) in ``scenario`` (the study's,
    with ``--scenario-text``'s overrides; the shifted path made once per search)."""
    n, method, dx_m, start = job
    sc = scenario
    path = nominal_path(sc, n, method, dx_m)
    probes: list[float] = []

    def held(p: float) -> bool:
        probes.append(p)
        return trial_held(p, scenario=sc, material_number=n, method=method, path=path, seed=seed)

    edge_mm = sc.edge_offset_m * 1e3
    return {"material": n, "method": method, "dx_mm": dx_m * 1e3, "C_mm": edge_mm + dx_m * 1e3,
            "threshold_kpa": grid_threshold_kpa(held, start), "probes": len(probes)}


def figure(table: pd.DataFrame):
    """Threshold against dx, one panel per material, one line per method."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    mats = sorted(table.material.unique())
    cols = min(2, len(mats))
    rows = -(-len(mats) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.4 * rows), squeeze=False)
    for ax in axes.flat[len(mats):]:
        ax.set_visible(False)
    for ax, n in zip(axes.flat, mats, strict=False):
        for method, g in table[table.material == n].groupby("method"):
            g = g.sort_values("dx_mm")
            ax.plot(g.dx_mm, g.threshold_kpa, "o-", label=f"method {method}")
        ax.set_title(f"material {n}")
        ax.set_xlabel("dx (mm): strip shifted along x_S\n(C = 5 mm + dx)")
        ax.grid(alpha=0.3)
    for row in axes:
        row[0].set_ylabel("least holding pressure (kPa)")
    axes.flat[0].legend()
    fig.suptitle("One planar trial's threshold against the strip's placement (simulated)")
    fig.tight_layout()
    return fig


def _parse(args) -> tuple[list[int], list[str], list[float], dict]:
    materials, methods = material_method_lists(args.materials, args.methods)
    try:
        dxs = [float(v) * 1e-3 for v in args.dx_mm.split(",")]
        if not dxs or any(not math.isfinite(d) or abs(d) > 0.01 for d in dxs):
            raise ValueError
    except ValueError:
        raise BadFlagError(f"--dx-mm: expected shifts in [-10, 10] mm, comma-separated, got "
                             f"{args.dx_mm!r}") from None
    if args.workers < 1:
        raise BadFlagError(f"--workers: expected 1 or more, got {args.workers}")
    if not 0 <= args.seed <= SEED_RANGE[1]:
        raise BadFlagError(f"--seed: expected 0-{SEED_RANGE[1]}, got {args.seed}")
    # a search without an answer in --start starts at the default
    start = {} if args.start is None else study_p_min_kpa(args.start)
    return materials, methods, dxs, start


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--materials", default="3,4")
    ap.add_argument("--methods", default="AD")
    ap.add_argument("--dx-mm", default="-4,-3,-2,-1,0,2,4,6,8",
                    help="the shifts (mm), comma-separated; write --dx-mm=-4,0,4 (a leading "
                         "minus needs the =)")
    ap.add_argument("--seed", type=int, default=0, help="the trials' vibration seed")
    ap.add_argument("--start", type=Path, default=None,
                    help="a study's results.csv: start each search at its P_min")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--scenario-text", metavar="YAML",
                    help="YAML overriding fields of the study scenario, e.g. "
                         "'{simulation: {num_links: 30, fine_link_m: 0.005}}'")
    ap.add_argument("-o", "--output-dir", type=Path)
    args = ap.parse_args()
    try:
        materials, methods, dxs, start = _parse(args)
        scenario = load_scenario(name="study", text=args.scenario_text)  # checked before work
    except (BadFlagError, InputError) as err:
        print(err, file=sys.stderr)
        return 2
    jobs = [(n, m, dx, start.get((n, m), DEFAULT_START_KPA))
            for n in materials for m in methods for dx in dxs]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = list(pool.map(partial(one_search, seed=args.seed, scenario=scenario), jobs))
    table = pd.DataFrame(rows)
    print(table.pivot_table(index=["material", "dx_mm", "C_mm"], columns="method",
                            values="threshold_kpa").to_string())
    if args.output_dir is not None:
        out = args.output_dir
        write_with(out / "placement_thresholds.csv",
                   partial(table.to_csv, index=False, float_format="%.6g"))
        save_resolved(scenario, out / "placement_thresholds.csv")
        fig = figure(table)
        write_with(out / "placement_thresholds.png", partial(fig.savefig, dpi=120, format="png"))
        print(f"wrote {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
