"""josephineWaves: wavelength, height and reflection of a wave-channel case from its
waveGauges records, against linear and Stokes third-order dispersion and Biesel's piston
transfer function (josephine.analysis.channel)."""

from __future__ import annotations

from josephine.analysis.channel import ChannelResult, analyse_channel
from josephine.case.settings import read_case
from josephine.cli.args import ProgramArguments, run_program
from josephine.errors import JosephineError
from josephine.io.functionobjectfiles import collect_series
from josephine.simulation.functionobjects import function_objects_of_type
from josephine.simulation.scene import Scene


def main() -> int:
    args = ProgramArguments("josephineWaves", "Analyse the wave gauges of a wave-channel case.")
    args.add_option("-periods", metavar="N", help="analyse the last N wave periods", default="5")
    args.add_flag("-row", help="print the table row only (for sweeps)")
    opts = args.parse()
    settings = read_case(opts.case)
    piston = settings.particles.piston
    if piston is None:
        raise JosephineError(
            "the case has no piston wall", file=str(opts.case / "system/particleDict")
        )
    gauge = function_objects_of_type(settings, "waveGauges")[0]
    t, eta = collect_series(opts.case, gauge.name, "eta")
    scene = Scene.from_settings(settings)
    zone_start = scene.absorbing_zone.x_start if scene.absorbing_zone else max(gauge.x)
    try:
        result = analyse_channel(
            t,
            eta,
            gauge.x,
            frequency=piston.frequency,
            amplitude=piston.amplitude,
            depth=settings.particles.still_water_level,
            zone_start=zone_start,
            periods=int(opts.periods),
            g=abs(settings.physical.gravity[1]),
        )
    except ValueError as err:
        raise JosephineError(f"cannot analyse the gauges: {err}") from None
    if opts.row:
        print(result.row())
        return 0
    print(ChannelResult.HEADER)
    print(result.row())
    print(
        f"H = {result.height:.4f} m at x = {result.height_x:g} m; Biesel {result.biesel:.4f} m;"
        f" reflection from gauges at x = {result.reflection_gauges[0]:g} and "
        f"{result.reflection_gauges[1]:g} m"
    )
    return 0


def entry() -> None:
    run_program(main, "josephineWaves")
