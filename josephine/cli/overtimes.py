"""The skeleton of the post-processing programs that run function objects over written times
(josephineProbes, josephineForces): OpenFOAM's time selection, the function objects of
controlDict of the program's types opened at the first selected time, a progress bar, one
call per time, the summary."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from josephine.case.settings import read_case
from josephine.cli.args import ProgramArguments
from josephine.cli.log import Progress, banner, end_banner
from josephine.errors import JosephineError
from josephine.io.timedirs import list_times, select_times
from josephine.simulation.functionobjects import function_objects_of_type
from josephine.simulation.scene import Scene

# sample(function_objects, t, time_folder, scene): run them on one written time.
Sample = Callable[[list, float, Path, Scene], None]


def over_written_times(program: str, description: str, types: tuple[str, ...], sample: Sample):
    """Parse the program's options and run `sample` on each selected time; returns 0."""
    args = ProgramArguments(program, description)
    args.add_time_selection()
    opts = args.parse()
    print(banner(program, str(opts.case)))
    settings = read_case(opts.case)
    times = select_times(
        list_times(opts.case), time=opts.time, latest=opts.latestTime, no_zero=opts.noZero
    )
    if not times:
        raise JosephineError(f"case '{opts.case}' has no written time to sample")
    objects = function_objects_of_type(settings, *types)
    for fo in objects:
        fo.open(opts.case, times[0][1].name)
    scene = Scene.from_settings(settings)
    progress = Progress(len(times), 0, label="Times")
    for k, (t, folder) in enumerate(times):
        sample(objects, t, folder, scene)
        print(f"Time = {folder.name}")
        progress.update(k + 1)
    progress.close()
    for fo in objects:
        fo.close()
        print(f"{fo.name}: {len(times)} times -> postProcessing/{fo.name}/{times[0][1].name}/")
    print(end_banner())
    return 0
