"""josephineToVTK: the particles of written times as ParaView files under VTK/: one .vtp per
time and a .pvd collection (and .vtp.series) that ParaView opens as one time series."""

from __future__ import annotations

import json

from josephine.case.settings import read_physical
from josephine.cli.args import ProgramArguments, run_program
from josephine.cli.log import Progress, banner, end_banner
from josephine.errors import JosephineError
from josephine.io.particlefields import read_particles
from josephine.io.timedirs import list_times, select_times
from josephine.io.vtk import write_collection, write_vtp
from josephine.physics.eos import pressure_of, tait_eos


def main() -> int:
    args = ProgramArguments("josephineToVTK", "Write the written times as ParaView files in VTK/.")
    args.add_time_selection()
    opts = args.parse()
    print(banner("josephineToVTK", str(opts.case)))
    physical = read_physical(opts.case)
    eos = tait_eos(physical.rho0, physical.c0)
    times = select_times(
        list_times(opts.case), time=opts.time, latest=opts.latestTime, no_zero=opts.noZero
    )
    if not times:
        raise JosephineError(f"case '{opts.case}' has no written time to convert")
    name = opts.case.resolve().name
    folder = opts.case / "VTK"
    progress = Progress(len(times), 0, label="Times")
    written = []
    for k, (t, time_dir) in enumerate(times):
        particles = read_particles(time_dir)
        file_name = f"{name}_{time_dir.name}.vtp"
        write_vtp(folder / file_name, particles, pressure_of(eos, particles.y), t)
        written.append((t, file_name))
        print(f"Time = {time_dir.name}: {len(particles)} particles -> VTK/{file_name}")
        progress.update(k + 1)
    progress.close()
    existing = {f: t for t, f in _collection(folder, name)}
    existing.update({f: t for t, f in written})
    write_collection(folder, name, [(t, f) for f, t in existing.items()])
    print(f"ParaView: open VTK/{name}.pvd")
    print(end_banner())
    return 0


def _collection(folder, name) -> list[tuple[float, str]]:
    """The entries of an existing .vtp.series whose files are still there."""
    path = folder / f"{name}.vtp.series"
    if not path.is_file():
        return []
    files = json.loads(path.read_text()).get("files", [])
    return [(float(e["time"]), e["name"]) for e in files if (folder / e["name"]).is_file()]


def entry() -> None:
    run_program(main, "josephineToVTK")
