"""josephineConvergence: the error against the run time.

Runs a case whose system/particleDict sets `resolution` (particles over the depth, as the
tutorials do) at each of `-resolutions`, in <case>/convergence/<resolution>/ (a fresh copy
of system/ and constant/), and measures each run against the case's reference:

| case        | errors                                                                 |
|-------------|------------------------------------------------------------------------|
| wave channel (a piston) | wavelength against linear and Stokes third-order dispersion  |
|             | (with the measured height), height against Biesel                          |
| plate (immersed bodies) | reflection coefficient against the paper's 0.13             |
| dam break (probes of p) | P1 arrival (in t sqrt(g/H)) and plateau against `-reference` |

Writes convergence/errors.dat (one row per resolution: dx, particles, the solver's wall time,
the errors) and convergence/errors.png (each error against the wall time, log-log), and
prints the orders observed: the fitted slopes of log(error) against log(dx) and against
log(wall time).

`-schemes '(sphSchemes sphSchemes.paper)'` runs the resolutions once for each of the named
files of the case's system/ folder, each in turn as system/sphSchemes (in
convergence/<file>/<resolution>/), so that schemes can be compared at equal cost: errors.dat
then holds one block of rows for each file (headed `# schemes <file>`, blank lines between
blocks, as gnuplot's `index` reads them) and errors.png draws each error of each file against
its wall time.
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from josephine.analysis.cases import channel_of_case, dambreak_of_case
from josephine.analysis.plots import figure, save_png
from josephine.case.settings import read_case
from josephine.cli.args import ProgramArguments, run_program, whole_number
from josephine.cli.log import Progress, banner, end_banner
from josephine.errors import JosephineError
from josephine.io.atomic import atomic_write_text
from josephine.io.particlefields import read_particles

# The paper's reflection coefficient of the plate (section 4.3).
PAPER_PLATE_REFLECTION = 0.13
RESOLUTION = re.compile(r"^(resolution\s+)[^;]*;", re.M)
BOOKKEEPING = ("resolution", "dx", "particles", "wall")


def set_resolution(particle_dict: Path, resolution: int) -> None:
    text = particle_dict.read_text()
    new, n = RESOLUTION.subn(rf"\g<1>{resolution};", text)
    if n != 1:
        raise JosephineError(
            "the case must set 'resolution N;' once at the top level of its particleDict "
            "(dx derived from it, as in the tutorials) to be run at several resolutions",
            file=str(particle_dict),
            keyword="resolution",
        )
    particle_dict.write_text(new)


def run(program: str, case: Path) -> float:
    """Run an installed program on a case (log in case/log.<program>); its wall time (s)."""
    code = (
        f"import sys; sys.argv[0] = {program!r}; "
        f"import josephine.utilities.{program} as m; m.entry()"
    )
    start = time.perf_counter()
    with open(case / f"log.{program}", "w") as log:
        done = subprocess.run(
            [sys.executable, "-c", code, "-case", str(case)], stdout=log, stderr=subprocess.PIPE
        )
    if done.returncode != 0:
        raise JosephineError(f"{program} failed on '{case}':\n{done.stderr.decode()[-2000:]}")
    return time.perf_counter() - start


def errors_of(case: Path, reference: Path | None, periods: int) -> dict[str, float]:
    """The run's errors against the case's reference (see the module docstring)."""
    settings = read_case(case)
    if settings.particles.bodies:
        result = channel_of_case(case, settings, periods)
        return {"|K_R - 0.13|": abs(result.reflection - PAPER_PLATE_REFLECTION)}
    if settings.particles.piston is not None:
        result = channel_of_case(case, settings, periods)
        return {
            "|L_s/L_t - 1|": abs(result.error_linear),
            "|L_s/L_t3 - 1|": abs(result.error_stokes3),
            "|H/H_Biesel - 1|": abs(result.height / result.biesel - 1.0),
        }
    if reference is None:
        raise JosephineError("a dam break needs -reference FILE (t*, p* of Buchner's P1)")
    _, run_score, ref = dambreak_of_case(case, settings, reference)
    return {
        "|arrival - ref| (t*)": abs(run_score.arrival - ref.arrival),
        "|plateau/ref - 1|": abs(run_score.plateau / ref.plateau - 1.0),
        "rms (p*)": run_score.rms,
    }


def order(x: list[float], e: list[float]) -> float:
    """Slope of log(e) against log(x) (nan with fewer than two positive errors)."""
    ok = [(a, b) for a, b in zip(x, e, strict=True) if a > 0 and b > 0]
    if len(ok) < 2:
        return math.nan
    return float(np.polyfit(np.log([a for a, _ in ok]), np.log([b for _, b in ok]), 1)[0])


def plot(path: Path, sets: dict[str, list[dict]], names: list[str], title: str) -> None:
    """Each error against the wall time, one colour for each error and one line style for
    each set of schemes (`sets`: rows by label; a single unlabelled set is "")."""
    fig, (ax,) = figure(1, 4.5)
    styles = ("o-", "s--", "^:", "D-.")
    for k, (label, rows) in enumerate(sets.items()):
        wall = [r["wall"] for r in rows]
        for c, name in enumerate(names):
            ax.loglog(
                wall,
                [max(r[name], 1e-16) for r in rows],
                styles[k % len(styles)],
                color=f"C{c}",
                label=f"{name}, {label}" if label else name,
            )
        for r in rows:
            ax.annotate(f"{r['resolution']}", (r["wall"], max(r[names[0]], 1e-16)), fontsize=8)
    ax.set_xlabel("solver wall time (s)")
    ax.set_ylabel("error")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    save_png(fig, path)


def list_option(text: str | None) -> list[str]:
    """The words of a list option such as '(15 20 30)' (parentheses, spaces or commas)."""
    return [w for w in re.split(r"[\s,()]+", text or "") if w]


def prepare_run(case: Path, run_dir: Path, resolution: int, schemes: str | None) -> None:
    """A fresh copy of the case's system/ and constant/ in `run_dir` at `resolution`, with
    system/<schemes> as its system/sphSchemes (None: the case's own); its settings checked
    (an error in the schemes file names that file, at its own line)."""
    shutil.rmtree(run_dir, ignore_errors=True)
    for folder in ("system", "constant"):
        shutil.copytree(case / folder, run_dir / folder)
    set_resolution(run_dir / "system/particleDict", resolution)
    if schemes is None:
        return
    shutil.copyfile(case / "system" / schemes, run_dir / "system/sphSchemes")
    try:
        read_case(run_dir)
    except JosephineError as err:
        if not str(err.file or "").endswith("sphSchemes"):
            raise
        raise JosephineError(
            f"{err.message} (option '-schemes': this file runs as system/sphSchemes)",
            file=str(case / "system" / schemes),
            line=err.line,
            column=err.column,
            keyword=err.keyword,
        ) from None


def run_resolution(run_dir: Path, reference: Path | None, periods: int) -> dict:
    """Particles and solver in a prepared run folder; its row (bookkeeping and errors)."""
    run("josephineParticles", run_dir)
    wall = run("josephineSolver", run_dir)
    settings = read_case(run_dir)
    n = len(read_particles(run_dir / "0"))
    row = {
        "resolution": int(run_dir.name),
        "dx": settings.particles.dx,
        "particles": n,
        "wall": wall,
    }
    row.update(errors_of(run_dir, reference, periods))
    return row


def table(rows: list[dict], names: list[str]) -> list[str]:
    """The lines of errors.dat for one set of runs: a row each, then the orders observed."""
    lines = []
    for r in rows:
        lines.append(
            f"{r['resolution']:10d}  {r['dx']:.6g}  {r['particles']:9d}  {r['wall']:9.1f}  "
            + "  ".join(f"{r[name]:.6g}" for name in names)
        )
    dx = [r["dx"] for r in rows]
    wall = [r["wall"] for r in rows]
    for name in names:
        e = [r[name] for r in rows]
        lines.append(
            f"# {name}: order {order(dx, e):+.2f} in dx, {order(wall, e):+.2f} in wall time"
        )
    return lines


def main() -> int:
    args = ProgramArguments(
        "josephineConvergence", "Run a case at several resolutions: error against run time."
    )
    args.add_option(
        "-resolutions", metavar="LIST", help="particles over the depth, e.g. '(15 20 30)'"
    )
    args.add_option("-reference", metavar="FILE", help="dam break: the P1 reference (t*, p*)")
    args.add_option("-periods", metavar="N", help="wave periods analysed", default="5")
    args.add_option(
        "-schemes",
        metavar="LIST",
        help="files of system/ run in turn as system/sphSchemes, side by side, "
        "e.g. '(sphSchemes sphSchemes.paper)'",
    )
    opts = args.parse()
    periods = whole_number(opts.periods, "-periods")
    words = list_option(opts.resolutions)
    resolutions = sorted(int(w) for w in words if w.isdigit())
    if len(resolutions) < 2 or len(resolutions) != len(words):
        raise JosephineError(
            f"option '-resolutions' expects two or more whole numbers, e.g. '(15 20 30)', "
            f"found '{opts.resolutions}'"
        )
    schemes: list[str | None] = [None]
    if opts.schemes is not None:
        schemes = list_option(opts.schemes)
        if not schemes or len(set(schemes)) != len(schemes):
            raise JosephineError(
                "option '-schemes' expects the names of different files of the case's system/ "
                f"folder, e.g. '(sphSchemes sphSchemes.paper)', found '{opts.schemes}'"
            )
        for name in schemes:
            if not (opts.case / "system" / name).is_file():
                raise JosephineError(
                    f"option '-schemes': no file '{name}' in the case's system/ folder",
                    file=str(opts.case / "system" / name),
                )
    reference = Path(opts.reference) if opts.reference else None
    if reference is not None and not reference.is_file():
        raise JosephineError("reference file not found", file=str(reference))
    print(banner("josephineConvergence", str(opts.case)))
    read_case(opts.case)  # the base case must be valid before anything runs
    out = opts.case / "convergence"

    def run_dir(name: str | None, resolution: int) -> Path:
        return out / str(resolution) if name is None else out / name / str(resolution)

    for name in schemes:  # every schemes file checked before anything runs
        prepare_run(opts.case, run_dir(name, resolutions[0]), resolutions[0], name)
    sets: dict[str, list[dict]] = {}
    progress = Progress(len(resolutions) * len(schemes), 0, label="Runs")
    done = 0
    for name in schemes:
        rows = sets.setdefault(name or "", [])
        for resolution in resolutions:
            folder = run_dir(name, resolution)
            prepare_run(opts.case, folder, resolution, name)
            row = run_resolution(folder, reference, periods)
            rows.append(row)
            print(
                (f"{name}, " if name else "")
                + f"resolution {resolution}: {row['particles']} particles, "
                f"{row['wall']:.1f} s; "
                + ", ".join(f"{e} {row[e]:.4g}" for e in row if e not in BOOKKEEPING)
            )
            done += 1
            progress.update(done)
    progress.close()
    first = next(iter(sets.values()))
    names = [name for name in first[0] if name not in BOOKKEEPING]
    header = ["resolution", "dx (m)", "particles", "wall (s)", *names]
    lines = ["# " + "  ".join(header)]
    for label, rows in sets.items():
        if label:
            lines += ["", "", f"# schemes {label}"] if len(lines) > 1 else [f"# schemes {label}"]
        lines += table(rows, names)
    atomic_write_text(out / "errors.dat", "\n".join(lines) + "\n")
    plot(out / "errors.png", sets, names, f"{opts.case.resolve().name}: error against run time")
    print("\n".join(lines))
    print(f"-> {out / 'errors.dat'}, {out / 'errors.png'}")
    print(end_banner())
    return 0


def entry() -> None:
    run_program(main, "josephineConvergence")
