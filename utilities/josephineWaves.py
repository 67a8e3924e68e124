"""josephineWaves: wavelength, height and reflection of a wave-channel case from its
waveGauges records, against linear and Stokes third-order dispersion and Biesel's piston
transfer function (josephine.analysis.channel); with immersed bodies, the reflection is taken
upstream of them, and the loads of a forces function object are set against the elevation
at the gauge above the first body's centre (josephine.analysis.plate)."""

from __future__ import annotations

from josephine.analysis.cases import channel_of_case, loads_of_case
from josephine.analysis.channel import ChannelResult
from josephine.case.settings import read_case
from josephine.cli.args import ProgramArguments, real_number, run_program, whole_number


def main() -> int:
    args = ProgramArguments("josephineWaves", "Analyse the wave gauges of a wave-channel case.")
    args.add_option("-periods", metavar="N", help="analyse the last N wave periods", default="5")
    args.add_option(
        "-until",
        metavar="T",
        help="analyse the periods that end at time T (default: the last record), e.g. before "
        "the absorber's reflection or the waves' slow loss reach the gauges",
    )
    args.add_flag("-row", help="print the table row only (for sweeps)")
    opts = args.parse()
    periods = whole_number(opts.periods, "-periods")
    until = None
    if opts.until is not None:
        until = real_number(opts.until, "-until", "a time in seconds")
    settings = read_case(opts.case)
    result = channel_of_case(opts.case, settings, periods, until)
    if opts.row:
        print(result.row())
        return 0
    print(ChannelResult.HEADER)
    print(result.row())
    print(
        f"H = {result.height:.4f} m at x = {result.height_x:g} m; Biesel {result.biesel:.4f} m;"
        f" reflection from the gauges between x = {result.reflection_gauges[0]:g} and "
        f"{result.reflection_gauges[1]:g} m (least squares, at their centre)"
    )
    if settings.particles.bodies:
        name, x, loads = loads_of_case(opts.case, settings, periods, until)
        print(f"loads ({name}) against eta at x = {x:g} m: {loads.report()}")
    return 0


def entry() -> None:
    run_program(main, "josephineWaves")
