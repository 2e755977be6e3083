"""``dexlift``: the command line. Each subcommand lives in its own module.

Exit status: 0 on success, 1 when a run found no feasible result (e.g. no plan), 2 on bad
input (one line on stderr naming the field and what is accepted, no output file).
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from dexlift.cell.cli import (
    calibrate_cmd,
    feasibility_cmd,
    figures_cmd,
    path_cmd,
    plan_cmd,
    pressure_cmd,
    replay_cmd,
    show_cmd,
    simulate_cmd,
)
from dexlift.cell.cli.common import (
    EXIT_BAD_INPUT,
    EXIT_FAILED,
    OneLineParser,
    check_outputs,
    fail,
)
from dexlift.cell.scenario_settings import air_kernel_choice
from dexlift.planning.errors import InputError, NoResultError

COMMANDS = (path_cmd, figures_cmd, show_cmd, plan_cmd, feasibility_cmd, simulate_cmd,
            replay_cmd, pressure_cmd, calibrate_cmd)


def build_parser() -> OneLineParser:
    parser = OneLineParser(
        prog="dexlift",
        description="Lift a textile strip by one end with a pneumatic gripper: the paper's "
                    "catenary model, lift paths T1/T2, planning and simulation in Drake.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND",
                                parser_class=OneLineParser)
    for command in COMMANDS:
        command.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    prog = f"dexlift {args.command}"
    try:
        air_kernel_choice()  # DEXLIFT_AIR_KERNEL, before any worker meets it
        check_outputs(args)
        return int(args.run(args))
    except InputError as err:
        return fail(prog, str(err), EXIT_BAD_INPUT)
    except NoResultError as err:
        # A solve or simulation that cannot give a trustworthy result: one line, nothing written.
        return fail(prog, str(err), EXIT_FAILED)
    except KeyboardInterrupt:
        return fail(prog, "interrupted", 130)


if __name__ == "__main__":
    sys.exit(main())
