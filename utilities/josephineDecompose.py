"""josephineDecompose: cut the particles of a case into the subdomains of
system/decomposeParDict for a parallel run, as OpenFOAM's decomposePar cuts a mesh: each
subdomain's particles of every selected time in processorN/<time>/, and the cuts in
processorN/constant/subdomainDict (`josephine.io.processordirs`).

The cuts are placed on the particles of the latest selected time (the one a run with
`startFrom latestTime` starts from). The log gives, as decomposePar's, each subdomain's
particles and neighbours, the imbalance, and the halo the subdomains would exchange before
each right-hand side (`josephine.parallel.halo`): its rows, bytes and messages. A case
already decomposed is refused unless `-force`, which removes its processor directories.
"""

from __future__ import annotations

import shutil

from josephine.case.settings import read_case, read_decomposition
from josephine.cli.args import ProgramArguments, run_program
from josephine.cli.log import banner, end_banner
from josephine.errors import JosephineError
from josephine.integrators.runge_kutta import TABLEAUX
from josephine.io.particlefields import read_particles
from josephine.io.processordirs import (
    decompose_time,
    existing_processor_dirs,
    processor_dir,
    write_subdomain,
)
from josephine.io.timedirs import list_times, select_times
from josephine.kernels.gaussian import gaussian_kernel
from josephine.parallel.decomposition import decompose
from josephine.parallel.halo import HALO_COLUMNS, halo_reach, halo_sizes
from josephine.particles.state import DIM, POSITION


def main() -> int:
    args = ProgramArguments(
        "josephineDecompose",
        "Cut the particles into the subdomains of system/decomposeParDict: processorN/<time>/.",
    )
    args.add_time_selection()
    args.add_flag("-force", help="Remove the processor directories of an earlier decomposition")
    opts = args.parse()
    case = opts.case
    print(banner("josephineDecompose", str(case)))
    settings = read_case(case)
    wanted = read_decomposition(case)
    times = select_times(
        list_times(case), time=opts.time, latest=opts.latestTime, no_zero=opts.noZero
    )
    if not times:
        raise JosephineError(
            f"case '{case}' has no time directory to decompose: run josephineParticles first",
            file=str(case),
        )
    earlier = existing_processor_dirs(case)
    if earlier and not opts.force:
        raise JosephineError(
            f"case '{case}' is already decomposed into {len(earlier)} processor directories: "
            "use -force to replace them, or remove them first",
            file=str(earlier[0]),
        )
    for folder in earlier:
        shutil.rmtree(folder)
    cut_folder = times[-1][1]
    xy = read_particles(cut_folder).y[:, POSITION]
    decomposition = decompose(wanted, xy)
    print(
        f"Decomposing {len(times)} time(s) into {decomposition.size} subdomains by method "
        f"{decomposition.method} (boxes {decomposition.shape[0]} x {decomposition.shape[1]}), "
        f"cut on the particles of time {cut_folder.name}"
    )
    print(f"    x cuts: {' '.join(f'{c:g}' for c in decomposition.x_cuts) or 'none'}")
    print(f"    y cuts: {' '.join(f'{c:g}' for c in decomposition.y_cuts) or 'none'}")
    processors = [processor_dir(case, rank) for rank in range(decomposition.size)]
    for rank, folder in enumerate(processors):
        write_subdomain(folder, decomposition, rank)
    for _, folder in times:
        counts = decompose_time(folder, decomposition, processors)
        print(f"Time = {folder.name}: {sum(counts)} particles -> {' '.join(map(str, counts))}")
    report(settings, decomposition, xy, cut_folder.name)
    print(end_banner())
    return 0


def report(settings, decomposition, xy, time_name: str) -> None:
    """Each subdomain's particles, neighbours and halo at the time the cuts were placed on,
    and the totals of one exchange and of a step."""
    cutoff = gaussian_kernel(settings.schemes.eps_over_dx * settings.particles.dx, DIM).cutoff
    corrected = settings.schemes.gradient_correction != "none"
    reach = halo_reach(cutoff, corrected)
    halos = halo_sizes(decomposition, xy, reach)
    counts = [int((decomposition.owner(xy) == r).sum()) for r in range(decomposition.size)]
    within = "two cut-offs (gradientCorrection)" if corrected else "the cut-off"
    print(f"\nAt time {time_name} (halo: the particles within {within}, {reach:g} m)")
    for rank, (count, halo) in enumerate(zip(counts, halos, strict=True)):
        sent = " ".join(f"{rows} to {other}" for other, rows in halo.items()) or "none"
        print(
            f"Processor {rank}: {count} particles, {len(halo)} neighbour(s), halo rows sent: {sent}"
        )
    mean = len(xy) / decomposition.size
    print(
        f"Max number of particles = {max(counts)} ({100 * (max(counts) / mean - 1):.1f}% above "
        f"average {mean:g})"
    )
    rows = sum(sum(h.values()) for h in halos)
    messages = sum(len(h) for h in halos)
    row_bytes = 8 * HALO_COLUMNS
    stages = len(TABLEAUX[settings.solution.integrator].b)
    print(
        f"Halo of one exchange: {rows} rows of {row_bytes} bytes = {rows * row_bytes} bytes in "
        f"{messages} messages; a {settings.solution.integrator} step exchanges it {stages} "
        f"times: {stages * rows * row_bytes} bytes in {stages * messages} messages"
    )


def entry() -> None:
    run_program(main, "josephineDecompose")
