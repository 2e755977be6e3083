"""Sensitivity of the A-over-D predictions to the air laws' a-priori estimates (issue 13, 8).

    python scripts/sensitivity.py --workers 2 -o sensitivity.csv [--confirm 2] [--only NAME ...]

Each estimate at -50 % and +50 %, the calibration redone, A and D searched on materials 1, 3, 4
(``dexlift.cell.sensitivity``). About 3-4 minutes per row on 2 workers; 15 rows.

    python scripts/sensitivity.py --only --no-nominal --static-friction 1.25 1.5 -o sf.csv

adds (here: only) a row per ratio mu_s / mu_k of the lying strip on the covering
(``dexlift.cell.breakaway``), recalibrated the same way.

    python scripts/sensitivity.py --only grid_standoff_m --flow-bracket 1 4 -o gs.csv

gives kappa's bisection another first bracket (default 1 8): D's success on material 2 is not
monotone in kappa everywhere (with g_s x 0.5 it lifts at 2 and 16 but loses the strip at the
lift's start at 8), and a bracket whose high end fails is an error row.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from dexlift.cell.cli.common import BadFlagError, checked_static_friction_ratio
from dexlift.cell.executors import make_executor
from dexlift.cell.io import write_with
from dexlift.cell.sensitivity import ESTIMATES, sensitivity_table


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--confirm", type=int, default=2, help="confirmations per search")
    ap.add_argument("--only", nargs="*", choices=ESTIMATES, default=list(ESTIMATES))
    ap.add_argument("--no-nominal", action="store_true", help="leave out the nominal row")
    ap.add_argument("--static-friction", type=float, nargs="*", default=[], metavar="R",
                    help="also a row for each mu_s / mu_k ratio R of the lying strip on the "
                         "covering (cell.breakaway; each in [1, 1.9]), recalibrated like the "
                         "others")
    ap.add_argument("--flow-bracket", type=float, nargs=2, default=[1.0, 8.0],
                    metavar=("LO", "HI"),
                    help="kappa's first bracket (default 1 8): D must fail on material 2 at "
                         "105 kPa at LO and lift at HI")
    ap.add_argument("-o", "--output", type=Path, required=True)
    args = ap.parse_args()
    try:
        for r in args.static_friction:
            checked_static_friction_ratio("--static-friction", r)
        lo, hi = args.flow_bracket
        if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo < hi <= 100.0):
            raise BadFlagError(f"--flow-bracket: expected 0 < LO < HI <= 100, got {lo:g} {hi:g}")
    except BadFlagError as err:
        print(f"sensitivity.py: error: {err}", file=sys.stderr)
        return 2

    def show(table) -> None:
        # the table so far, written after every row (a long run keeps what it has done)
        write_with(args.output, lambda tmp: table.to_csv(tmp, index=False, float_format="%.6g"))
        row = table.iloc[-1].to_dict()
        if isinstance(row.get("error"), str):
            print(f"{row['estimate']} x{row['factor']:g}: {row['error']}", file=sys.stderr)
            return
        cells = ", ".join(f"{k} {row[k]:.0f}" for k in row if k.startswith("A_over_D"))
        print(f"{row['estimate']} x{row['factor']:g}: kappa {row['flow_scale']:.3f}, beta "
              f"{row['rim_opening_weight']:.3f}; {cells}; rank {row['rank_1_3_4']} "
              f"({row['wall_s']:.0f} s)", file=sys.stderr, flush=True)

    with make_executor(workers=args.workers, scheduler=None) as ex:
        table = sensitivity_table(executor=ex, confirm=args.confirm,
                                  estimates=tuple(args.only), nominal=not args.no_nominal,
                                  static_friction_ratios=tuple(args.static_friction),
                                  progress=show, flow_bracket=(lo, hi))
    write_with(args.output, lambda tmp: table.to_csv(tmp, index=False, float_format="%.6g"))
    print(f"wrote {args.output}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
