"""josephineProbes: sample the probes and waveGauges function objects of system/controlDict
over written times, with the same code the solver runs during a run
(`josephine.simulation.functionobjects`).

Writes postProcessing/<name>/<firstSelectedTime>/<field>, as the solver would have.
"""

from __future__ import annotations

from josephine.case.settings import read_case
from josephine.cli.args import ProgramArguments, run_program
from josephine.cli.log import Progress, banner, end_banner
from josephine.errors import JosephineError
from josephine.io.particlefields import read_particles
from josephine.io.timedirs import list_times, select_times
from josephine.simulation.functionobjects import function_objects_of_type
from josephine.simulation.scene import Scene


def main() -> int:
    args = ProgramArguments(
        "josephineProbes",
        "Sample the probes and wave gauges of system/controlDict over written times.",
    )
    args.add_time_selection()
    opts = args.parse()
    print(banner("josephineProbes", str(opts.case)))
    settings = read_case(opts.case)
    times = select_times(
        list_times(opts.case), time=opts.time, latest=opts.latestTime, no_zero=opts.noZero
    )
    if not times:
        raise JosephineError(f"case '{opts.case}' has no written time to sample")
    probes = function_objects_of_type(settings, "probes", "waveGauges")
    for fo in probes:
        fo.open(opts.case, times[0][1].name)
    scene = Scene.from_settings(settings)
    progress = Progress(len(times), 0, label="Times")
    for k, (t, folder) in enumerate(times):
        particles = read_particles(folder)
        nb = scene.neighbourhood(particles.y, particles.m, t)
        for fo in probes:
            fo.execute(t, nb, scene)
        print(f"Time = {folder.name}")
        progress.update(k + 1)
    progress.close()
    for fo in probes:
        fo.close()
        print(f"{fo.name}: {len(times)} times -> postProcessing/{fo.name}/{times[0][1].name}/")
    print(end_banner())
    return 0


def entry() -> None:
    run_program(main, "josephineProbes")
