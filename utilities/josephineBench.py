"""josephineBench: how fast the solver's own kernels run, measured against the C yardstick
`../shared/bench/rhs_reference.c` compiled and run in the same invocation.

Sections of the report (each measured in this run; the machines are shared, so compare the
ratios, not absolute figures taken on another day):

1. One right-hand-side evaluation of eq. (4) on the yardstick's lattice (NX x NY particles,
   dx = 1/NX, a 5 % perturbation drawn with glibc's rand() as the C does, rho0 1000, c0 20,
   mu 1e-3, g 9.81, no walls): particles, mean neighbours within 3 eps, seconds per
   evaluation (median of the repeats), particle interactions per second (PIPS) and the
   ratio to the C; the two checksums compared.
2. The same evaluation with terms absent (viscosity and density flux None, so compiled out)
   against present, and present with a zero coefficient; and with the schemes beside the
   paper's (artificial viscosity, delta-plus shifting, both, the kernel gradient correction,
   delta-SPH's diffusion, the wall force), the cost of each.
3. One whole rk4 step of a dam-break-like column in a tank with three slip walls, split into
   neighbour search, boundaries, right-hand side and the rest, the cost of one written
   time, and the peak memory per particle (in a fresh process).
4. Compile time on a cold numba cache and start-up time on a warm one (fresh processes).
5. With ``-scaling``: the step at 1e4, 1e5 and 1e6 particles, and the fitted exponent of cost
   against particle count.

| option          | meaning                                          | default              |
|-----------------|--------------------------------------------------|----------------------|
| -size NX NY     | lattice of sections 1 to 3                       | 1000 500             |
| -eps EPS        | eps / dx                                         | 1.33                 |
| -repeats N      | evaluations timed (median); steps timed: up to 3 | 5                    |
| -threads N      | numba threads, and OMP_NUM_THREADS of the C      | NUMBA_NUM_THREADS    |
| -scaling        | add the three-size sweep                         | off                  |
| -noC            | skip the C yardstick                             | off                  |
| -noCompile      | skip the cold and warm start-up runs             | off                  |
| -reference FILE | the C source                                     | (see below)          |

The C source is looked for at `../shared/bench/rhs_reference.c` beside the repository; it is
compiled with `gcc -O3 -march=native -ffast-math -fopenmp`. Without gcc the ratio is skipped.
"""

from __future__ import annotations

import json
import math
import os
import platform
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from josephine.boundaries.ghosts import Ghosts, make_ghosts, reflect_at_walls
from josephine.case.settings import PhysicalSettings, SchemeSettings
from josephine.cli.args import ProgramArguments, real_number, run_program, whole_number
from josephine.errors import JosephineError
from josephine.integrators.runge_kutta import RungeKutta
from josephine.integrators.timestep import TimeStepLimits, state_extremes
from josephine.io.particlefields import write_particles
from josephine.kernels.gaussian import GaussianKernel, gaussian_kernel
from josephine.neighbours.celllist import build_neighbourhood
from josephine.particles.state import N_STATE, RHO, Particles, U, V, X, Y
from josephine.physics.correction import correction_matrices
from josephine.physics.density_gradient import with_density_gradient
from josephine.physics.eos import TaitEOS, pressure_of, tait_eos
from josephine.physics.rhs import evaluate_rhs
from josephine.physics.schemes import SCHEMES, VISCOUS_ETA2
from josephine.physics.terms import MorrisViscosity, RusanovFlux, with_image_owners
from josephine.simulation.checks import check_state
from josephine.simulation.scene import Scene, static_walls

# The yardstick's problem (rhs_reference.c).
RHO0, C0, MU, G = 1000.0, 20.0, 1.0e-3, 9.81
PERTURBATION = 0.05  # of dx, uniform in [-1/2, 1/2]
SEED = 12345  # srand(12345)
RAND_MAX = 2147483647
DEFAULT_SIZE = ("1000", "500")
REFERENCE = Path(__file__).resolve().parents[1].parent / "shared" / "bench" / "rhs_reference.c"
CFLAGS = ("-O3", "-march=native", "-ffast-math", "-fopenmp")

# The dam-break-like case of the whole-step split: the damBreak tutorial's proportions
# (column 1.2 x 0.6 in a tank 3.22 long), terms and time-step numbers.
TANK_OVER_COLUMN = 3.22 / 1.2
MAX_CO, VISCOUS_NUMBER, FORCE_NUMBER = 0.4, 0.125, 0.25
WALL_PENETRATION = 0.5  # dx, as josephine.simulation.run
MAX_STEPS = 3
ROUNDS = 3  # alternations of C and josephine in section 1
SCALING_SIZES = (1.0e4, 1.0e5, 1.0e6)
WARMUP_SIZE = (20, 10)

JSON_PREFIX = "josephineBench-result "


# -- the yardstick's lattice -------------------------------------------------------------------


@njit(cache=True)
def glibc_rand(seed, count):
    """The first `count` values of glibc's rand() after srand(seed): its TYPE_3 additive
    feedback generator, r_i = r_(i-3) + r_(i-31) mod 2^32, output r_i >> 1 after 310 discarded
    values. The lattice then carries the C yardstick's own perturbation, and the two checksums
    can be compared."""
    r = np.empty(344 + count, np.int64)
    r[0] = seed if seed != 0 else 1
    for i in range(1, 31):
        r[i] = (16807 * r[i - 1]) % 2147483647
    for i in range(31, 34):
        r[i] = r[i - 31]
    for i in range(34, 344 + count):
        r[i] = (r[i - 31] + r[i - 3]) & 0xFFFFFFFF
    return r[344:] >> 1


@dataclass
class Problem:
    """Fluid state, masses and the records evaluate_rhs takes."""

    y: np.ndarray  # (N, 5): x, y, u, v, rho
    m: np.ndarray
    ghosts: Ghosts
    kernel: GaussianKernel
    eos: TaitEOS
    gravity: tuple[float, float]
    viscosity: MorrisViscosity | None
    density_flux: RusanovFlux | None

    @property
    def n(self) -> int:
        return len(self.y)


def no_ghosts() -> Ghosts:
    z2, z1 = np.zeros((0, 2)), np.zeros(0)
    return Ghosts(z2, z2.copy(), z1, z1.copy(), np.zeros(0, np.int64), np.zeros((0, 4)))


def lattice_problem(nx: int, ny: int, eps_over_dx: float) -> Problem:
    """The lattice of rhs_reference.c: nx x ny particles at spacing dx = 1/nx, perturbed by
    5 % of dx with the C's random numbers; rho = rho0 (1 + 1e-3 sin 7x cos 5y), u = 0.01 sin 3y,
    v = 0.01 cos 2x, m = rho0 dx^2; Morris viscosity (mu = 1e-3, the solver's regularisation)
    and the paper's Rusanov flux (no hydrostatic correction); no ghosts. Sorted by cell."""
    dx = 1.0 / nx
    n = nx * ny
    k = np.arange(n)
    draws = glibc_rand(SEED, 2 * n) / RAND_MAX - 0.5
    y = np.zeros((n, N_STATE))
    y[:, X] = (k % nx + 0.5) * dx + PERTURBATION * dx * draws[0::2]
    y[:, Y] = (k // nx + 0.5) * dx + PERTURBATION * dx * draws[1::2]
    y[:, RHO] = RHO0 * (1.0 + 1.0e-3 * np.sin(7.0 * y[:, X]) * np.cos(5.0 * y[:, Y]))
    y[:, U] = 0.01 * np.sin(3.0 * y[:, Y])
    y[:, V] = 0.01 * np.cos(2.0 * y[:, X])
    kernel = gaussian_kernel(eps_over_dx * dx, 2)
    problem = Problem(
        y=y,
        m=np.full(n, RHO0 * dx * dx),
        ghosts=no_ghosts(),
        kernel=kernel,
        eos=tait_eos(RHO0, C0),
        gravity=(0.0, -G),
        viscosity=MorrisViscosity(MU, VISCOUS_ETA2 * kernel.eps**2),
        density_flux=RusanovFlux(0.0, 0.0),
    )
    # as the solver keeps its particles between steps: sorted by cell
    order = neighbourhood(problem).order
    problem.y = problem.y[order]
    problem.m = problem.m[order]
    return problem


def neighbourhood(problem: Problem):
    nb, ok = build_neighbourhood(
        problem.y, problem.m, problem.ghosts, problem.eos, problem.kernel.cutoff
    )
    if not ok:
        raise JosephineError("the cell list refused the lattice (particles not finite?)")
    return nb


def evaluate(
    problem: Problem,
    nb,
    dydt: np.ndarray,
    viscosity="scene",
    density_flux="scene",
    shifting=None,
    correction=None,
    wall_force=None,
):
    """One right-hand side; the terms default to the problem's (no shifting, no gradient
    correction, no wall force; with a correction, its matrices are computed here, with a wall
    force, its rows' owners). Returns the pair count."""
    viscosity = problem.viscosity if viscosity == "scene" else viscosity
    density_flux = problem.density_flux if density_flux == "scene" else density_flux
    if correction is not None:
        correction = correction_matrices(nb, problem.kernel, correction, problem.ghosts)
    density_flux = with_density_gradient(
        density_flux, nb, problem.kernel, problem.ghosts, problem.gravity
    )
    wall_force = with_image_owners(wall_force, nb, problem.ghosts)
    return evaluate_rhs(
        nb,
        problem.kernel,
        problem.gravity,
        viscosity,
        density_flux,
        shifting,
        correction,
        dydt,
        wall_force,
    )


def interactions(problem: Problem) -> int:
    """Pairs (i, j), i != j, within the cut-off 3 eps, as evaluate_rhs counts them."""
    dydt = np.empty_like(problem.y)
    return int(evaluate(problem, neighbourhood(problem), dydt))


def checksum(dydt: np.ndarray) -> float:
    """rhs_reference.c's checksum: mean of |drho/dt| 1e-3 + |du/dt| + |dv/dt|."""
    total = np.abs(dydt[:, RHO]) * 1.0e-3 + np.abs(dydt[:, U]) + np.abs(dydt[:, V])
    return float(total.sum() / len(dydt))


@dataclass
class RhsTiming:
    seconds: float  # median per evaluation
    pairs: int
    n: int

    @property
    def pips(self) -> float:
        return self.pairs / self.seconds

    @property
    def neighbours(self) -> float:
        return self.pairs / self.n


def median_time(call, repeats: int) -> tuple[float, object]:
    """One untimed warm-up call (compiles or loads from the cache), then the median of
    `repeats` timed calls; returns (seconds, last result)."""
    result = call()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = call()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), result


# -- the C yardstick ---------------------------------------------------------------------------


@dataclass
class CResult:
    particles: int
    neighbours: float
    seconds: float
    pips: float
    checksum: float


_C_LINE = re.compile(
    r"particles (\d+) .*neighbours ([\d.]+)\s+seconds/eval ([\d.eE+-]+)\s+PIPS ([\d.eE+-]+)"
    r"\s+checksum ([\d.eE+-]+)"
)


def compile_reference(source: Path, folder: Path) -> tuple[Path | None, str]:
    """Compile rhs_reference.c as its header says: (executable, the compiler line), or
    (None, why not)."""
    gcc = shutil.which("gcc")
    if gcc is None:
        return None, "gcc not found: the C yardstick is skipped, no ratio to C"
    if not source.is_file():
        return None, f"C yardstick '{source}' not found: skipped, no ratio to C (-reference)"
    exe = folder / "rhs_reference"
    cmd = [gcc, *CFLAGS, str(source), "-o", str(exe), "-lm"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        return None, f"'{' '.join(cmd)}' failed: {done.stderr.strip()[-500:]}; no ratio to C"
    return exe, " ".join(["gcc", *CFLAGS])


def run_reference(exe: Path, nx: int, ny: int, eps: float, repeats: int, threads: int):
    env = {**os.environ, "OMP_NUM_THREADS": str(threads)}
    cmd = [str(exe), str(nx), str(ny), repr(eps), str(repeats)]
    done = subprocess.run(cmd, capture_output=True, text=True, env=env)
    match = _C_LINE.search(done.stdout)
    if done.returncode != 0 or match is None:
        raise JosephineError(f"the C yardstick failed: {done.stdout}{done.stderr}"[-1000:])
    particles, neighbours, seconds, pips, check = match.groups()
    neighbours, pips = float(neighbours), float(pips)
    # seconds/eval is printed with 4 decimals; pairs / PIPS keeps the digits at small sizes
    seconds = neighbours * int(particles) / pips if pips > 0 else float(seconds)
    return CResult(int(particles), neighbours, seconds, pips, float(check))


# -- the dam-break-like step -------------------------------------------------------------------


def dam_break(nx: int, ny: int, eps_over_dx: float) -> tuple[Scene, Particles]:
    """A column of nx x ny particles (dx = 1/nx) at rest and hydrostatic, in a tank with slip
    walls left, right (at 3.22/1.2 of the column's length) and bottom; the damBreak
    tutorial's terms: inviscid, rusanovHydrostatic."""
    dx = 1.0 / nx
    n = nx * ny
    kernel = gaussian_kernel(eps_over_dx * dx, 2)
    eos = tait_eos(RHO0, C0)
    height = ny * dx
    y = np.zeros((n, N_STATE))
    k = np.arange(n)
    y[:, X] = (k % nx + 0.5) * dx
    y[:, Y] = (k // nx + 0.5) * dx
    p = RHO0 * G * (height - y[:, Y])
    y[:, RHO] = RHO0 * (1.0 + p / eos.b) ** (1.0 / 7.0)
    del k, p
    particles = Particles(y, y[:, RHO] * dx * dx, np.zeros(n, np.int64), np.arange(n))
    length = TANK_OVER_COLUMN * nx * dx
    walls = static_walls([(0.0, 0.0), (length, 0.0), (0.0, 0.0)], [(1, 0), (-1, 0), (0, 1)])
    scene = Scene(
        dx=dx,
        kernel=kernel,
        eos=eos,
        gravity=(0.0, -G),
        viscosity=None,
        density_flux=RusanovFlux(0.0, -G),
        walls=walls,
        wall_names=("left", "right", "bottom"),
    )
    return scene, particles


PARTS = (
    ("neighbour search: cell list", "cell list"),
    ("neighbour search: re-sort by cell", "re-sort"),
    ("boundaries: ghosts", "ghosts"),
    ("boundaries: wall reflection", "reflection"),
    ("right-hand side (evaluate_rhs)", "rhs"),
)


class SteppedCase:
    """The solver's step (josephine.simulation.run.Solver.run) written out with a clock
    around each part: per stage ghosts, cell list and right-hand side; then the time step,
    the Runge-Kutta update, the state check, the wall reflection and the re-sort by cell.
    "rest" is the step's wall time less the timed parts (Runge-Kutta combinations, time-step
    limits, state check, the copy of the last good state). Function objects, the log and the
    progress bar are not in it; output is timed apart (`write`)."""

    def __init__(self, scene: Scene, particles: Particles):
        self.scene = scene
        self.particles = particles
        self.gravity = np.asarray(scene.gravity)
        self.rk = RungeKutta("rk4", particles.y.shape)
        self.limits = TimeStepLimits(
            eps=scene.kernel.eps,
            c0=scene.eos.c0,
            rho0=scene.eos.rho0,
            nu=scene.nu,
            max_co=MAX_CO,
            viscous_number=VISCOUS_NUMBER,
            force_number=FORCE_NUMBER,
        )
        self.last_good = particles.y.copy()
        self.t = 0.0
        self.seconds = dict.fromkeys([key for _, key in PARTS], 0.0)
        self.pairs = 0
        self.ghosts = 0
        self.evaluations = 0
        self.nb = None

    def derivative(self, y, t, dydt):
        s = self.scene
        clock = time.perf_counter
        t0 = clock()
        walls = s.walls_at(t)
        ghosts = make_ghosts(y, self.particles.m, walls, s.kernel.cutoff, s.eos, self.gravity)
        t1 = clock()
        nb, ok = build_neighbourhood(y, self.particles.m, ghosts, s.eos, s.kernel.cutoff)
        t2 = clock()
        if not ok:
            raise JosephineError("the benchmark's dam break became unstable")
        correction = s.gradient_correction
        if correction is not None:
            correction = correction_matrices(nb, s.kernel, correction, ghosts)
        flux = with_density_gradient(s.density_flux, nb, s.kernel, ghosts, s.gravity)
        self.pairs += evaluate_rhs(
            nb, s.kernel, s.gravity, s.viscosity, flux, s.shifting, correction, dydt
        )
        t3 = clock()
        self.seconds["ghosts"] += t1 - t0
        self.seconds["cell list"] += t2 - t1
        self.seconds["rhs"] += t3 - t2
        self.ghosts += len(ghosts.m)
        self.evaluations += 1
        self.nb = nb

    def step(self) -> float:
        """One step; returns its wall time."""
        clock = time.perf_counter
        t0 = clock()
        y = self.particles.y
        rk = self.rk
        self.derivative(y, self.t, rk.first_stage)
        dt = min(self.limits.limits(*state_extremes(y, rk.first_stage)).values())
        np.copyto(self.last_good, y)
        rk.step(y, self.t, dt, self.derivative)
        self.t += dt
        problem = check_state(y, self.scene)
        if problem is not None:
            raise JosephineError(f"the benchmark's dam break became unstable: {problem}")
        t1 = clock()
        walls = self.scene.walls_at(self.t)
        reflect_at_walls(y, walls, WALL_PENETRATION * self.scene.dx)
        t2 = clock()
        order = self.nb.order
        self.particles.reorder(order[order < len(self.particles)])
        t3 = clock()
        self.seconds["reflection"] += t2 - t1
        self.seconds["re-sort"] += t3 - t2
        return t3 - t0

    def reset_clocks(self) -> None:
        self.seconds = dict.fromkeys(self.seconds, 0.0)
        self.pairs = self.ghosts = self.evaluations = 0

    def write(self, folder: Path) -> float:
        """Write one time directory as the solver does (binary); returns its wall time."""
        t0 = time.perf_counter()
        p = pressure_of(self.scene.eos, self.particles.y)
        write_particles(folder, self.particles, p, binary=True, time=self.t, index=1, delta_t=0.0)
        return time.perf_counter() - t0


def resident_bytes() -> tuple[int, int]:
    """(current, peak) resident set of this process, from /proc/self/status (Linux) or, for
    the peak only, getrusage's ru_maxrss; current is -1 where unknown."""
    try:
        fields = dict(
            line.split(":", 1) for line in Path("/proc/self/status").read_text().splitlines()
        )
        kib = [int(fields[k].split()[0]) for k in ("VmRSS", "VmHWM")]
        return kib[0] * 1024, kib[1] * 1024
    except (OSError, KeyError, ValueError):
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        return -1, rss if sys.platform == "darwin" else rss * 1024


def reset_peak() -> bool:
    """Lower the recorded peak resident set to the current one (Linux: /proc/self/clear_refs),
    so that the peak measured next belongs to what follows, not to numba's start-up."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        return False
    return True


def measure_case(nx: int, ny: int, eps_over_dx: float, steps: int, folder: Path) -> dict:
    """Build the dam break and time one warm-up step and `steps` steps, in a fresh process,
    with the growth of the peak resident set over it."""
    peak_reset = reset_peak()
    before, _ = resident_bytes()
    case = SteppedCase(*dam_break(nx, ny, eps_over_dx))
    case.step()
    case.reset_clocks()
    walls = [case.step() for _ in range(steps)]
    _, peak = resident_bytes()
    result = {
        "n": len(case.particles),
        "steps": steps,
        "step_s": sum(walls) / steps,
        "step_median_s": float(np.median(walls)),
        "parts_s": {k: v / steps for k, v in case.seconds.items()},
        "rhs_s": case.seconds["rhs"] / case.evaluations,
        "pairs_per_eval": case.pairs / case.evaluations,
        "ghosts_per_eval": case.ghosts / case.evaluations,
        "evaluations_per_step": case.evaluations / steps,
        "peak_bytes": peak - before if peak_reset and before >= 0 else None,
    }
    result["output_s"] = case.write(folder / "case" / "1")
    return result


def worker(spec: dict) -> dict:
    """The measurements made in a fresh process: import and first-step time (compile on a
    cold cache, load on a warm one), then optionally a case (`measure_case`)."""
    import numba

    out = {"import_s": spec["import_s"], "threads": numba.get_num_threads()}
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        small = lattice_problem(*WARMUP_SIZE, spec["eps"])
        for viscosity, flux in ((small.viscosity, small.density_flux), (None, None)):
            evaluate(small, neighbourhood(small), np.empty_like(small.y), viscosity, flux)
        case = SteppedCase(*dam_break(*WARMUP_SIZE, spec["eps"]))
        case.step()
        case.write(Path(tmp) / "warmup" / "1")
        out["first_step_s"] = time.perf_counter() - t0
        if spec.get("nx"):
            out.update(measure_case(spec["nx"], spec["ny"], spec["eps"], spec["steps"], Path(tmp)))
    return out


_WORKER_CODE = (
    "import time; t0 = time.perf_counter(); import json, sys; "
    "import josephine.utilities.josephineBench as b; "
    "spec = json.loads(sys.argv[1]); spec['import_s'] = time.perf_counter() - t0; "
    "print(b.JSON_PREFIX + json.dumps(b.worker(spec)))"
)


def run_worker(spec: dict, threads: int, cache_dir: Path | None = None) -> dict:
    """Run `worker` in a fresh Python process; adds its wall time (start to exit)."""
    env = {**os.environ, "NUMBA_NUM_THREADS": str(threads)}
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = str(cache_dir)
    t0 = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-c", _WORKER_CODE, json.dumps(spec)],
        capture_output=True,
        text=True,
        env=env,
    )
    wall = time.perf_counter() - t0
    lines = [s for s in done.stdout.splitlines() if s.startswith(JSON_PREFIX)]
    if done.returncode != 0 or not lines:
        raise JosephineError(f"a benchmark process failed:\n{done.stderr[-2000:]}")
    result = json.loads(lines[-1][len(JSON_PREFIX) :])
    result["process_s"] = wall
    return result


# -- the report --------------------------------------------------------------------------------


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def section_rhs(problem: Problem, nx, ny, eps, repeats, threads, exe) -> None:
    """C and josephine alternately, ROUNDS times (C, J, C, J, ..., C): each josephine round is
    compared with the mean of the C runs on either side of it, so that a change of load on a
    shared machine shows as a spread of ratios instead of a biased one."""
    n = problem.n
    print(
        f"\n1. Right-hand side of eq. (4) on the lattice of rhs_reference.c: {nx} x {ny}, "
        f"eps/dx {eps:g}; {ROUNDS} rounds, each the median of {repeats} evaluations"
    )
    dydt = np.empty_like(problem.y)
    nb = neighbourhood(problem)
    t_nb, _ = median_time(lambda: neighbourhood(problem), repeats)
    c_runs = []
    ours = []
    for _ in range(ROUNDS):
        if exe is not None:
            c_runs.append(run_reference(exe, nx, ny, eps, repeats, threads))
        t_rhs, pairs = median_time(lambda: evaluate(problem, nb, dydt), repeats)
        ours.append(RhsTiming(t_rhs, int(pairs), n))
    if exe is not None:
        c_runs.append(run_reference(exe, nx, ny, eps, repeats, threads))
    ratios = []
    if c_runs:
        ratios = [
            j.pips / (0.5 * (c_runs[k].pips + c_runs[k + 1].pips)) for k, j in enumerate(ours)
        ]
    c_pips = float(np.median([c.pips for c in c_runs])) if c_runs else None

    head = f"  {'code':40s} {'particles':>10s} {'neighbours':>10s} {'s/eval':>9s} {'PIPS':>10s}"
    print(head + ("  ratio to C" if c_pips else ""))

    def row(name, neighbours, seconds, pips, ratio=None):
        if ratio is None and c_pips:
            ratio = pips / c_pips
        tail = f"  {ratio:10.3f}" if ratio is not None else ""
        print(f"  {name:40s} {n:10d} {neighbours:10.1f} {seconds:9.4f} {pips:10.3e}{tail}")

    for k, c in enumerate(c_runs):
        row(f"C rhs_reference, run {k + 1}", c.neighbours, c.seconds, c.pips)
    for k, j in enumerate(ours):
        ratio = ratios[k] if ratios else None
        row(f"josephine evaluate_rhs, round {k + 1}", j.neighbours, j.seconds, j.pips, ratio)
    best = ours[int(np.argsort([j.seconds for j in ours])[len(ours) // 2])]
    t_both = best.seconds + t_nb
    row("josephine cell list + evaluate_rhs", best.neighbours, t_both, best.pairs / t_both)
    print(f"  cell list alone (build_neighbourhood, with p and c): {t_nb:.4f} s")
    if not c_runs:
        return
    print(
        f"  ratio josephine / C (PIPS of evaluate_rhs over the mean of the C runs either side): "
        f"median {np.median(ratios):.3f}, range {min(ratios):.3f} to {max(ratios):.3f}. "
        "The C's timed loop also computes p and c, which josephine does in its cell list."
    )
    c = c_runs[0]
    if abs(c.neighbours - best.neighbours) > 0.05:
        print(f"  NOTE: neighbours differ: C {c.neighbours:.1f}, josephine {best.neighbours:.1f}")
    ours_sum = checksum(dydt)
    # the C's viscous term has no regularisation of 1 / r^2: the same formula is eta^2 = 0
    evaluate(problem, nb, dydt, viscosity=MorrisViscosity(MU, 0.0))
    plain_sum = checksum(dydt)
    # the C prints 7 significant digits: half a unit of the last one, relative
    rounding = 0.5e-6 * 10.0 ** math.floor(math.log10(abs(c.checksum))) / abs(c.checksum)
    print(
        f"  checksum: C {c.checksum:.6e}; josephine with eta^2 = 0 (the C's formula) "
        f"{plain_sum:.6e}, relative difference {abs(plain_sum / c.checksum - 1):.1e}; with the "
        f"solver's eta^2 = {VISCOUS_ETA2:g} eps^2 {ours_sum:.6e}, "
        f"{abs(ours_sum / c.checksum - 1):.1e} (the C's printed rounding: {rounding:.1e})"
    )


def section_absent_terms(problem: Problem, repeats: int) -> None:
    visc, flux = problem.viscosity, problem.density_flux
    dx = math.sqrt(problem.m[0] / RHO0)  # m = rho0 dx^2
    schemes = SchemeSettings("gaussian", 1.33, "rusanov", 1.0, "artificial", 0.02, "deltaPlus")
    physical = PhysicalSettings(RHO0, 0.0, C0, (0.0, -G))
    artificial = SCHEMES["viscosity"]["artificial"](schemes, physical, problem.kernel, dx)
    shifting = SCHEMES["shifting"]["deltaPlus"](schemes, physical, problem.kernel, dx)
    kgc = SCHEMES["gradientCorrection"]["kernel"](schemes, physical, problem.kernel, dx)
    dsph = SCHEMES["densityFlux"]["deltaSPH"](schemes, physical, problem.kernel, dx)
    wall = SCHEMES["wallForce"]["monaghanKajtar"](schemes, physical, problem.kernel, dx)
    mu0 = MorrisViscosity(0.0, visc.eta2)
    # (names of the viscosity, densityFlux, shifting, gradientCorrection, wallForce; records)
    variants = [
        ("Morris", "Rusanov", "None", "None", "None", visc, flux, None, None, None),
        ("Morris, mu = 0", "Rusanov", "None", "None", "None", mu0, flux, None, None, None),
        ("None", "Rusanov", "None", "None", "None", None, flux, None, None, None),
        ("Morris", "None", "None", "None", "None", visc, None, None, None, None),
        ("None", "None", "None", "None", "None", None, None, None, None, None),
        ("Artificial", "Rusanov", "None", "None", "None", artificial, flux, None, None, None),
        ("Morris", "Rusanov", "deltaPlus", "None", "None", visc, flux, shifting, None, None),
        (
            "Artificial",
            "Rusanov",
            "deltaPlus",
            "None",
            "None",
            artificial,
            flux,
            shifting,
            None,
            None,
        ),
        ("Morris", "Rusanov", "None", "kernel", "None", visc, flux, None, kgc, None),
        ("None", "Rusanov", "None", "kernel", "None", None, flux, None, kgc, None),
        ("None", "deltaSPH", "None", "None", "None", None, dsph, None, None, None),
        ("Artificial", "deltaSPH", "None", "None", "None", artificial, dsph, None, None, None),
        ("Morris", "Rusanov", "None", "None", "MK", visc, flux, None, None, wall),
    ]
    nb = neighbourhood(problem)
    dydt = np.empty_like(problem.y)
    times = [[] for _ in variants]
    for *_, v, f, sh, gc, wf in variants:  # warm-up: compile or load each specialisation
        evaluate(problem, nb, dydt, v, f, sh, gc, wf)
    for _ in range(repeats):  # round robin, so that load changes hit all alike
        for k, (*_, v, f, sh, gc, wf) in enumerate(variants):
            t0 = time.perf_counter()
            evaluate(problem, nb, dydt, v, f, sh, gc, wf)
            times[k].append(time.perf_counter() - t0)
    medians = [float(np.median(t)) for t in times]
    print(
        f"\n2. Absent terms (None: compiled out at typing time), same lattice, round robin, "
        f"median of {repeats}"
    )
    print(
        f"  {'viscosity':16s} {'densityFlux':12s} {'shifting':10s} {'gradient':9s} "
        f"{'wallForce':10s} {'s/eval':>9s} {'vs the first':>13s}"
    )
    for (vname, fname, sname, gname, wname, *_), t in zip(variants, medians, strict=True):
        print(
            f"  {vname:16s} {fname:12s} {sname:10s} {gname:9s} {wname:10s} {t:9.4f} "
            f"{t / medians[0]:13.3f}"
        )
    print(
        "  'Morris, mu = 0' is the term present with a zero coefficient: its arithmetic is "
        "still done; None removes it. gradient kernel: the correction's matrices included; "
        "deltaSPH: its density gradient's pre-pass included; wallForce MK: monaghanKajtar, "
        "its rows' owners included (the lattice has no walls, so no pair is an image: what "
        "it costs is the test of every pair's owner, which a tank pays too; the force's own "
        "arithmetic runs on the few images within dx of a wall only)"
    )


def print_step(r: dict, nx: int, ny: int) -> None:
    n = r["n"]
    print(
        f"\n3. Whole step: dam-break-like column {nx} x {ny} in a tank with 3 slip walls "
        f"(damBreak tutorial's terms: inviscid, rusanovHydrostatic; rk4, "
        f"{r['evaluations_per_step']:.0f} evaluations a step), mean of {r['steps']} steps "
        "after one warm-up, fresh process"
    )
    total = r["step_s"]
    parts = r["parts_s"]
    rest = total - sum(parts.values())
    print(f"  {'part':44s} {'s/step':>9s} {'share':>7s}")
    for name, key in PARTS:
        print(f"  {name:44s} {parts[key]:9.4f} {parts[key] / total:7.1%}")
    print(f"  {'rest: RK update, time step, checks, copy':44s} {rest:9.4f} {rest / total:7.1%}")
    print(f"  {'total':44s} {total:9.4f}")
    print(
        f"  output, one written time (binary, as the solver writes): {r['output_s']:.4f} s a "
        f"write ({r['output_s'] / total:.2f} steps)"
    )
    print(
        f"  {n} particles, {r['ghosts_per_eval']:.0f} ghosts, "
        f"{r['pairs_per_eval'] / n:.1f} neighbours; {n / total:.3e} particle-steps/s, "
        f"{r['pairs_per_eval'] * r['evaluations_per_step'] / total:.3e} interactions/s "
        "over the whole step"
    )
    print(f"  memory: {memory_text(r)}")


def memory_text(r: dict) -> str:
    """Bytes per particle from the resident set (so numba's arrays count, which tracemalloc
    does not see)."""
    n = r["n"]
    if r["peak_bytes"] is None:
        return "peak not measured (no /proc/self/clear_refs to reset the start-up peak)"
    return (
        f"peak {r['peak_bytes'] / n:.0f} bytes/particle (growth of the peak resident set, "
        "VmHWM, over building the case and stepping it, the peak reset after start-up)"
    )


def section_compile(eps: float, threads: int) -> None:
    with tempfile.TemporaryDirectory(prefix="josephineBench-cache-") as cache:
        cold = run_worker({"eps": eps}, threads, Path(cache))
        warm = run_worker({"eps": eps}, threads, Path(cache))
    print(
        "\n4. Compile and start-up: a fresh process imports josephine, then runs every kernel "
        f"used here once at {WARMUP_SIZE[0]} x {WARMUP_SIZE[1]} (lattice rhs with and without "
        "terms, one dam-break step, one write)"
    )
    print(f"  {'numba cache':34s} {'process':>9s} {'import':>9s} {'first run':>10s}")
    for name, r in (("cold (empty NUMBA_CACHE_DIR)", cold), ("warm (the same, again)", warm)):
        print(f"  {name:34s} {r['process_s']:9.2f} {r['import_s']:9.2f} {r['first_step_s']:10.2f}")
    print("  (seconds; 'first run' is compiling on a cold cache, loading on a warm one)")


def scaling_size(n: float) -> tuple[int, int]:
    nx = int(round(math.sqrt(2.0 * n)))
    return nx, int(round(n / nx))


def section_scaling(eps: float, threads: int, steps: int) -> None:
    print(
        "\n5. Cost against size: the dam-break step of section 3 (fresh process for each size; "
        "s/step: median over the steps, s/rhs: mean over their evaluations)"
    )
    print(
        f"  {'column':>11s} {'particles':>10s} {'neighbours':>10s} {'s/rhs':>9s} {'s/step':>9s}"
        f" {'us/particle-step':>17s} {'bytes/particle':>15s} {'steps':>6s}"
    )
    rows = []
    for size in SCALING_SIZES:
        nx, ny = scaling_size(size)
        n_steps = max(steps, min(30, int(1.0e6 / size)))
        r = run_worker({"eps": eps, "nx": nx, "ny": ny, "steps": n_steps}, threads)
        n = r["n"]
        rows.append((n, r["rhs_s"], r["step_median_s"]))
        peak = "-" if r["peak_bytes"] is None else f"{r['peak_bytes'] / n:.0f}"
        print(
            f"  {f'{nx} x {ny}':>11s} {n:10d} {r['pairs_per_eval'] / n:10.1f} {r['rhs_s']:9.4f} "
            f"{r['step_median_s']:9.4f} {1e6 * r['step_median_s'] / n:17.3f} {peak:>15s}"
            f" {n_steps:6d}"
        )
    n, t_rhs, t_step = (np.log(np.array(c)) for c in zip(*rows, strict=True))
    a_rhs = np.polyfit(n, t_rhs, 1)[0]
    a_step = np.polyfit(n, t_step, 1)[0]
    print(
        f"  fitted cost ~ N^a (least squares in log-log): rhs a = {a_rhs:.3f}, "
        f"step a = {a_step:.3f}"
    )


def main() -> int:
    import numba

    args = ProgramArguments(
        "josephineBench",
        "Time the solver's own kernels on the lattice of ../shared/bench/rhs_reference.c "
        "against that C yardstick compiled and run here; split a whole step; memory, compile "
        "and start-up time; with -scaling the cost at 1e4, 1e5 and 1e6 particles.",
        case=False,
    )
    args.add_option(
        "-size",
        metavar="NX NY",
        help="Lattice size, NX x NY particles, dx = 1/NX",
        default=list(DEFAULT_SIZE),
        nargs=2,
    )
    args.add_option("-eps", metavar="EPS", help="Smoothing length eps / dx", default="1.33")
    args.add_option(
        "-repeats",
        metavar="N",
        help="Timed evaluations (median); timed steps: at most 3",
        default="5",
    )
    args.add_option(
        "-threads",
        metavar="N",
        help="Threads of numba and of the C's OpenMP (default: all of NUMBA_NUM_THREADS)",
    )
    args.add_option(
        "-reference", metavar="FILE", help="The C yardstick's source", default=str(REFERENCE)
    )
    args.add_flag("-scaling", help="Add the cost at 1e4, 1e5 and 1e6 particles")
    args.add_flag("-noC", help="Skip the C yardstick (no ratio)")
    args.add_flag("-noCompile", help="Skip the cold-cache compile and warm start-up runs")
    opts = args.parse()
    nx, ny = (whole_number(v, "-size") for v in opts.size)
    repeats = whole_number(opts.repeats, "-repeats")
    eps = real_number(opts.eps, "-eps", "a positive number", positive=True)
    available = numba.config.NUMBA_NUM_THREADS
    threads = available if opts.threads is None else whole_number(opts.threads, "-threads")
    if threads > available:
        raise JosephineError(
            f"-threads {threads} exceeds NUMBA_NUM_THREADS = {available}: set NUMBA_NUM_THREADS"
        )
    numba.set_num_threads(threads)
    steps = min(repeats, MAX_STEPS)

    print(f"josephineBench: numba {numba.__version__}, {threads} thread(s), {cpu_name()}")
    with tempfile.TemporaryDirectory(prefix="josephineBench-") as tmp:
        exe = None
        if not opts.noC:
            exe, note = compile_reference(Path(opts.reference), Path(tmp))
            print(f"C yardstick: {note}" if exe is not None else f"NOTE: {note}")
            if exe is not None:
                print(f"  {opts.reference}, OMP_NUM_THREADS = {threads}")
        problem = lattice_problem(nx, ny, eps)
        section_rhs(problem, nx, ny, eps, repeats, threads, exe)
    section_absent_terms(problem, repeats)
    del problem
    print_step(run_worker({"eps": eps, "nx": nx, "ny": ny, "steps": steps}, threads), nx, ny)
    if not opts.noCompile:
        section_compile(eps, threads)
    if opts.scaling:
        section_scaling(eps, threads, steps)
    return 0


def entry() -> None:
    run_program(main, "josephineBench")
