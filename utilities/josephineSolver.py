"""josephineSolver: run the weakly compressible SPH solver (eq. 4 of the paper) on a case,
from its start time (startFrom latestTime restarts) to endTime; the particles of the start
time are checked first (`josephine.simulation.checks.check_start`). `-device cuda` runs the
step on one NVIDIA GPU (`josephine.backends`), over the `device` of system/sphSolution."""

from __future__ import annotations

import sys

from josephine.backends import DEVICES
from josephine.cli.args import ProgramArguments, run_program
from josephine.cli.log import banner, end_banner
from josephine.errors import JosephineError
from josephine.simulation.run import run_case


def main() -> int:
    args = ProgramArguments(
        "josephineSolver", "Run the SPH solver on a case from its start time to endTime."
    )
    args.add_option(
        "-device",
        metavar="NAME",
        help=f"Where the step runs: {' or '.join(DEVICES)} (default: the device of "
        "system/sphSolution, cpu if it names none)",
    )
    opts = args.parse()
    if opts.device is not None and opts.device not in DEVICES:
        raise JosephineError(
            f"option '-device' expects one of {', '.join(DEVICES)}, found '{opts.device}'"
        )
    print(banner("josephineSolver", str(opts.case)), flush=True)
    summary = run_case(opts.case, log=print, progress_stream=sys.stderr, device=opts.device)
    print(
        f"{summary.steps} steps to t = {summary.end_time:.6g} s in {summary.wall_time:.1f} s "
        f"({summary.interactions / max(summary.wall_time, 1e-12):.3g} interactions/s); "
        f"written times: {' '.join(summary.written) or 'none'}"
    )
    print(f"wall reflections (particles put back across a wall): {summary.wall_reflections}")
    print(end_banner())
    return 0


def entry() -> None:
    run_program(main, "josephineSolver")
