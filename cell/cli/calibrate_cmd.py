"""``dexlift calibrate``: re-derives the air-force laws' two calibrated constants."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from dexlift.cell.cli.common import EXIT_OK, ranged
from dexlift.cell.cli.scenario_args import add_scenario_arguments, scenario_from_args
from dexlift.cell.io import write_text
from dexlift.cell.scenario import save_resolved
from dexlift.planning.errors import InputError


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "calibrate", help="re-derive the two constants: D lifts material 2 at 105 kPa, A at 125",
        description="Finds, by bisection on material 2 alone, the flow scale (the smallest at "
                    "which method D lifts it at 105 kPa) and then the rim-opening weight (the "
                    "largest at which method A still lifts it at 125 kPa), and compares them "
                    "with the stored constants (dexlift.cell.air_laws.CALIBRATION). Nothing is "
                    "written into the code: the constants are changed by hand, in that one "
                    "place.")
    p.add_argument("--lo", type=ranged("scale"), default=1.0,
                   help="flow scale bracket's low end (D fails; default 1)")
    p.add_argument("--hi", type=ranged("scale"), default=8.0,
                   help="flow scale bracket's high end (D lifts; default 8)")
    p.add_argument("--rel-tol", type=ranged("rel_tol"), default=0.02,
                   help="flow scale: stop when hi / lo <= 1 + this (default 0.02)")
    p.add_argument("--beta-lo", type=ranged("weight"), default=0.0,
                   help="rim-opening weight bracket's low end (A lifts; default 0)")
    p.add_argument("--beta-hi", type=ranged("weight"), default=1.0,
                   help="rim-opening weight bracket's high end (default 1)")
    p.add_argument("--abs-tol", type=ranged("abs_tol"), default=0.005,
                   help="rim-opening weight: stop when hi - lo <= this (default 0.005)")
    p.add_argument("--beta-start", type=ranged("weight"), default=1.0,
                   help="rim-opening weight of the first flow-scale fit (default 1)")
    p.add_argument("--rounds", type=ranged("rounds"), default=3,
                   help="refit the two in turn at most this many rounds (default 3)")
    add_scenario_arguments(p, default_name="study")
    p.add_argument("-o", "--output", type=Path, metavar="FILE",
                   help="also write the result and every trial as JSON")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from dexlift.cell.air_laws import CALIBRATION
    from dexlift.cell.calibration import calibrate

    if not args.lo < args.hi:
        raise InputError("--lo", f"a number below --hi ({args.hi:g})", args.lo)
    if not args.beta_lo < args.beta_hi:
        raise InputError("--beta-lo", f"a number below --beta-hi ({args.beta_hi:g})",
                         args.beta_lo)
    scenario = scenario_from_args(args)
    cal = calibrate(scenario=scenario, flow_bracket=(args.lo, args.hi), rel_tol=args.rel_tol,
                    rim_bracket=(args.beta_lo, args.beta_hi), abs_tol=args.abs_tol,
                    rounds=args.rounds, beta_start=args.beta_start)
    for kappa, ok in cal.flow_trials:
        print(f"flow scale {kappa:.4f}: D {'lifts' if ok else 'fails'}", file=sys.stderr)
    for beta, ok in cal.rim_trials:
        print(f"rim-opening weight {beta:.4f}: A {'lifts' if ok else 'fails'}", file=sys.stderr)
    print(f"flow scale {cal.flow_scale:.4f} (stored {CALIBRATION.flow_scale:.4f}); "
          f"rim-opening weight {cal.rim_opening_weight:.4f} "
          f"(stored {CALIBRATION.rim_opening_weight:.4f})")
    if args.output is not None:
        write_text(args.output, json.dumps({
            "flow_scale": cal.flow_scale, "rim_opening_weight": cal.rim_opening_weight,
            "stored": {"flow_scale": CALIBRATION.flow_scale,
                       "rim_opening_weight": CALIBRATION.rim_opening_weight},
            "rel_tol": args.rel_tol, "abs_tol": args.abs_tol,
            "flow_trials": cal.flow_trials, "rim_trials": cal.rim_trials}, indent=1) + "\n")
        save_resolved(scenario, args.output)
    return EXIT_OK
