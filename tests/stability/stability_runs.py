"""Helpers of the stability suite: small cases run in this process with the state watched after
every step, and a one-line report of each case's outcome and wall time (shown with -s)."""

from __future__ import annotations

import io
import math
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from casebuilder import run_program, tank_walls, write_case

from josephine.case.settings import read_case
from josephine.particles.state import RHO, U, V, X, Y
from josephine.simulation.run import RunSummary, Solver

G = 9.81
RHO0 = 1000.0
ONE_THREAD = {"NUMBA_NUM_THREADS": "1"}


@dataclass
class Watch:
    """What the suite records after every step: time, time step, the largest relative
    density departure |rho/rho0 - 1|, the largest speed, the front (largest x) and the
    mechanical energy sum m (|u|^2/2 + g y) (J per metre of depth)."""

    t: list[float] = field(default_factory=list)
    dt: list[float] = field(default_factory=list)
    density: list[float] = field(default_factory=list)
    speed: list[float] = field(default_factory=list)
    front: list[float] = field(default_factory=list)
    energy: list[float] = field(default_factory=list)

    def __call__(self, solver: Solver) -> None:
        y = solver.particles.y
        speed2 = y[:, U] ** 2 + y[:, V] ** 2
        self.t.append(solver.t)
        self.dt.append(solver.dt)
        self.density.append(float(np.abs(y[:, RHO] / RHO0 - 1.0).max()))
        self.speed.append(float(np.sqrt(speed2.max())))
        self.front.append(float(y[:, X].max()))
        self.energy.append(float((solver.particles.m * (0.5 * speed2 + G * y[:, Y])).sum()))

    def array(self, name: str) -> np.ndarray:
        return np.asarray(getattr(self, name))


def run_watched(case: Path, watch=None, log_lines=None) -> tuple[Solver, RunSummary]:
    """Run the case here (not in a subprocess), calling `watch(solver)` after every step and
    appending the log's messages to `log_lines`."""
    solver: Solver | None = None

    def log(message: str) -> None:
        if log_lines is not None:
            log_lines.append(message)
        if watch is not None and solver is not None and message.startswith("Time ="):
            watch(solver)

    solver = Solver(read_case(case), log=log, progress_stream=io.StringIO())
    return solver, solver.run()


def fresh(case: Path) -> Path:
    """Remove a case's written times and output, then write its 0/ with josephineParticles."""
    for path in Path(case).iterdir():
        if path.name[0].isdigit() or path.name in ("postProcessing", "VTK"):
            shutil.rmtree(path)
    run_program("josephineParticles", case, env=ONE_THREAD)
    return case


def tank_case(
    root: Path,
    *,
    width: float,
    depth: float,
    dx: float,
    end_time: float,
    c0: float,
    fluid: dict | None = None,
    mu: float = 0.0,
    control: dict | None = None,
) -> Path:
    """A tank (left, right and bottom walls) of the given width; by default still water of
    the given depth filling it. Written times only at the end unless `control` says."""
    box = {"type": "box", "min": [0, 0, 0], "max": [width, depth, 0]}
    return write_case(
        root,
        control={
            "endTime": end_time,
            "deltaT": 1e-5,
            "maxCo": 0.4,
            "writeInterval": end_time,
            **(control or {}),
        },
        particles={"dx": dx, "walls": tank_walls(width), "fluid": fluid or {"water": box}},
        physical={"rho0": RHO0, "c0": c0, "mu": mu},
    )


def long_wave_speed(depth: float) -> float:
    return math.sqrt(G * depth)


class Stopwatch:
    """`with Stopwatch("name") as sw: ...; sw.outcome = "..."`: prints the case's line."""

    def __init__(self, name: str):
        self.name = name
        self.outcome = "?"

    def __enter__(self) -> Stopwatch:
        self.start = time.perf_counter()
        return self

    def __exit__(self, kind, err, tb) -> None:
        seconds = time.perf_counter() - self.start
        outcome = self.outcome if kind is None else f"FAILED ({kind.__name__})"
        print(f"\n[stability] {self.name}: {outcome} ({seconds:.1f} s)")
