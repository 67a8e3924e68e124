"""josephineSolver: run the weakly compressible SPH solver (eq. 4 of the paper) on a case,
from its start time (startFrom latestTime restarts) to endTime; the particles of the start
time are checked first (`josephine.simulation.checks.check_start`)."""

from __future__ import annotations

import sys

from josephine.cli.args import ProgramArguments, run_program
from josephine.cli.log import banner, end_banner
from josephine.simulation.run import run_case


def main() -> int:
    args = ProgramArguments(
        "josephineSolver", "Run the SPH solver on a case from its start time to endTime."
    )
    opts = args.parse()
    print(banner("josephineSolver", str(opts.case)), flush=True)
    summary = run_case(opts.case, log=print, progress_stream=sys.stderr)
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
