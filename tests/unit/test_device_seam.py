"""The backend seam (`josephine.backends`) through josephineSolver: `device cuda` (or
`-device cuda`) runs the same time loop as the processor, and gives the processor's answers.

Where no GPU is at hand the CUDA runs go through numba's CUDA simulator
(NUMBA_ENABLE_CUDASIM=1 in the solver's environment), the kernels then running as Python on
the processor: about 20 s a step for the hundred particles here, hence two steps (and some
forty particles in the smaller tanks).
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from casebuilder import run_program, tank_walls, write_case

from josephine.io.functionobjectfiles import read_column_file
from josephine.io.particlefields import read_particles, write_particles
from josephine.io.timedirs import list_times
from josephine.physics.eos import pressure_of, tait_eos

needs_numba_cuda = pytest.mark.skipif(
    importlib.util.find_spec("numba_cuda") is None, reason="numba-cuda is not installed"
)
SIMULATOR = {"NUMBA_ENABLE_CUDASIM": "1", "NUMBA_NUM_THREADS": "1"}
DT = 1e-4
DEPTH, LENGTH, DX = 0.1, 0.4, 0.02


def paddle_flume(root: Path) -> Path:
    """A flume with an absorbing piston paddle (the paddle's measurement goes through the
    seam's neighbourhood), an absorbing zone, an immersed circle (its forcing on the host),
    a wave gauge, a probe and the circle's forces (sampled every step), two steps of DT."""
    walls = tank_walls(LENGTH)
    walls["left"]["motion"] = {
        "type": "piston",
        "amplitude": 0.01,
        "frequency": 1.5,
        "rampTime": 0.2,
        "absorption": True,
    }
    every_step = {"writeControl": "timeStep", "writeInterval": 1}
    functions = {
        "gauges": {"type": "waveGauges", "x": [0.2], **every_step},
        "probes": {
            "type": "probes",
            "fields": ["p", "U"],
            "probeLocations": [[0.1, 0.05, 0]],
            **every_step,
        },
        "cylinderForces": {"type": "forces", "bodies": ["cylinder"], **every_step},
    }
    return write_case(
        root,
        control={
            "endTime": 2 * DT,
            "deltaT": DT,
            "adjustTimeStep": False,
            "writeControl": "timeStep",
            "writeInterval": 1,
            "functions": functions,
        },
        particles={
            "dx": DX,
            "walls": walls,
            "fluid": {"water": {"type": "box", "min": [0, 0, 0], "max": [LENGTH, DEPTH, 0]}},
            "absorbingZone": {"end": LENGTH, "strength": 1},
            "bodies": {"cylinder": {"type": "circle", "centre": [0.3, 0.05, 0], "radius": 0.02}},
        },
        schemes={"densityFlux": "rusanovHydrostatic", "densityFluxCoefficient": 0.1},
        solution={"integrator": "rk4", "nThreads": 1},
        physical={"rho0": 1000.0, "nu": 0.0, "maxVelocity": (9.81 * DEPTH) ** 0.5},
    )


def by_id(folder: Path) -> np.ndarray:
    particles = read_particles(folder)
    return particles.y[np.argsort(particles.id)]


def assert_same_particles(cpu: Path, gpu: Path, times: list[str], dx: float) -> None:
    """The particles written at `times` by the two runs, equal to a thousand units of
    round-off of the velocity scale g t (t the last time) and of rho0, positions of dx."""
    g_t = 9.81 * float(times[-1])
    bound = 1e3 * np.finfo(float).eps * np.array([dx, dx, g_t, g_t, 1000.0])
    for name in times:
        difference = np.abs(by_id(cpu / name) - by_id(gpu / name)).max(axis=0)
        assert (difference <= bound).all(), (name, difference, bound)


def run_both(root: Path, make_case, generate=True) -> tuple[Path, Path, list[str]]:
    """make_case(folder) run by josephineSolver on the processor and with `-device cuda`
    (under the simulator where no GPU is at hand): the two cases and the times written.
    generate: whether josephineParticles makes the particles (else make_case has)."""
    cpu, gpu = make_case(root / "cpu"), make_case(root / "gpu")
    if generate:
        run_program("josephineParticles", cpu)
        run_program("josephineParticles", gpu)
    run_program("josephineSolver", cpu, env={"NUMBA_NUM_THREADS": "1"})
    log = run_program("josephineSolver", gpu, "-device", "cuda", env=SIMULATOR).stdout
    assert "Device = cuda" in log
    times = [p.name for _, p in list_times(cpu)]
    assert [p.name for _, p in list_times(gpu)] == times
    return cpu, gpu, times


def small_tank(root: Path, walls: dict, schemes: dict | None = None) -> Path:
    """A column of water 0.1 m wide and 0.04 m high in a tank 0.2 m long (walls: its walls),
    at dx 0.01 m (40 particles), released for two steps of DT."""
    return write_case(
        root,
        control={
            "endTime": 2 * DT,
            "deltaT": DT,
            "adjustTimeStep": False,
            "writeControl": "timeStep",
            "writeInterval": 1,
        },
        particles={
            "dx": 0.01,
            "walls": walls,
            "fluid": {"water": {"type": "box", "min": [0, 0, 0], "max": [0.1, 0.04, 0]}},
        },
        schemes=schemes,
        solution={"integrator": "rk4", "nThreads": 1},
        physical={"rho0": 1000.0, "nu": 1e-6, "maxVelocity": 2.0},
    )


@needs_numba_cuda
def test_device_cuda_runs_delta_sph_as_the_processor(tmp_path):
    """densityFlux deltaSPH: its density-gradient pre-pass on the device
    (josephine.backends.cuda.density_gradient) and its flux in the pair loop."""

    def case(root):
        return small_tank(root, tank_walls(0.2), {"densityFlux": "deltaSPH"})

    cpu, gpu, times = run_both(tmp_path, case)
    assert times == ["0", "0.0001", "0.0002"]
    # as test_device_cuda_gives_the_processors_run: the same sums in the same order, rounded
    # apart by the device's fused multiply-adds and library functions only
    assert_same_particles(cpu, gpu, times[1:], 0.01)


@needs_numba_cuda
def test_device_cuda_gives_the_processors_run(tmp_path):
    cpu = paddle_flume(tmp_path / "cpu")
    gpu = paddle_flume(tmp_path / "gpu")
    run_program("josephineParticles", cpu)
    run_program("josephineParticles", gpu)
    run_program("josephineSolver", cpu, env={"NUMBA_NUM_THREADS": "1"})
    log = run_program("josephineSolver", gpu, "-device", "cuda", env=SIMULATOR).stdout
    assert "Device = cuda" in log
    cpu_times = [p.name for _, p in list_times(cpu)]
    assert [p.name for _, p in list_times(gpu)] == cpu_times == ["0", "0.0001", "0.0002"]
    # Each right-hand side sums the same neighbours in the same order on both (the device's
    # cell list is a counting sort in the processor's row order); what may differ is the
    # rounding of a fused multiply-add or of a library function (exp) on the device: 1e-18
    # m/s was measured on velocities of 1e-5 m/s after two steps. The bound is a thousand
    # units of round-off of the velocity scale g t and of rho0, positions a thousand of dx.
    assert_same_particles(cpu, gpu, cpu_times[1:], DX)
    for path in ("gauges/0/eta", "probes/0/p", "cylinderForces/0/force.dat"):
        t_cpu, v_cpu = read_column_file(cpu / "postProcessing" / path)
        t_gpu, v_gpu = read_column_file(gpu / "postProcessing" / path)
        np.testing.assert_array_equal(t_gpu, t_cpu)
        scale = np.abs(v_cpu).max()
        # the probe's pressure and the force come from the state through sums of the same
        # kind: the same relative round-off, of their scale
        np.testing.assert_allclose(v_gpu, v_cpu, rtol=0, atol=1e3 * np.finfo(float).eps * scale)


@needs_numba_cuda
def test_device_cuda_runs_a_polyline_bed_as_the_processor(tmp_path):
    """A column against a step (a polyline bed with a concave and a convex corner, its ends on
    the side walls): the polylines' ghosts and the planes' ghosts of theirs on the device
    (josephine.backends.cuda.polylines)."""

    def case(root):
        walls = tank_walls(0.2)
        del walls["bottom"]
        walls["bed"] = {
            "type": "polyline",
            "points": [[0, 0, 0], [0.1, 0, 0], [0.1, 0.02, 0], [0.2, 0.02, 0]],
            "fluidSide": "left",
        }
        return small_tank(root, walls)

    cpu, gpu, times = run_both(tmp_path, case)
    assert times == ["0", "0.0001", "0.0002"]
    assert len(by_id(cpu / "0")) == 40  # the column against the step, within reach of its top
    # as test_device_cuda_gives_the_processors_run
    assert_same_particles(cpu, gpu, times[1:], 0.01)


def one_step_tank(tmp_path, schemes=None):
    """A small tank run for one step, its particles written."""
    case = write_case(
        tmp_path / "tank",
        control={"endTime": DT, "deltaT": DT, "writeControl": "timeStep", "writeInterval": 1},
        particles={
            "dx": DX,
            "walls": tank_walls(0.2),
            "fluid": {"water": {"type": "box", "min": [0, 0, 0], "max": [0.1, 0.04, 0]}},
        },
        schemes=schemes,
    )
    run_program("josephineParticles", case)
    return case


def test_an_unknown_device_is_an_error_naming_the_choices(tmp_path):
    case = one_step_tank(tmp_path)
    with pytest.raises(AssertionError) as failed:
        run_program("josephineSolver", case, "-device", "gpu")
    assert "option '-device' expects one of cpu, cuda, found 'gpu'" in str(failed.value)
    (case / "system" / "sphSolution").write_text(
        (case / "system" / "sphSolution").read_text().replace("rk4;", "rk4;\ndevice opencl;")
    )
    with pytest.raises(AssertionError) as failed:
        run_program("josephineSolver", case)
    message = str(failed.value)
    assert "sphSolution" in message and "device" in message and "cuda" in message
    assert "Traceback" not in message


@needs_numba_cuda
def test_device_cuda_runs_the_wall_force_as_the_processor(tmp_path):
    """wallForce monaghanKajtar (josephine.backends.cuda.wall_force and the pair loop) on the
    small tank, one particle moved to 0.15 dx above the bottom (its image 0.3 dx away) and
    one to 0.15 dx from the left wall: two steps on both."""

    def case(root):
        folder = small_tank(root, tank_walls(0.2), {"wallForce": "monaghanKajtar"})
        run_program("josephineParticles", folder)
        ((_, start),) = list_times(folder)
        particles = read_particles(start)
        y = particles.y
        low = np.argmin(np.abs(y[:, 0] - 0.055) + y[:, 1])  # in the bottom row
        side = np.argmin(y[:, 0] + np.abs(y[:, 1] - 0.025))  # in the left column
        y[low, 1] = 0.0015
        y[side, 0] = 0.0015
        write_particles(
            start,
            particles,
            pressure_of(tait_eos(1000.0, 20.0), y),
            binary=True,
            time=0.0,
            index=0,
            delta_t=0,
        )
        return folder

    cpu, gpu, times = run_both(tmp_path, case, generate=False)
    assert times == ["0", "0.0001", "0.0002"]
    start, end = by_id(cpu / "0"), by_id(cpu / "0.0002")
    # the force acts: K W(q) / r with K = 0.01 c0^2 = 4 m^2/s^2 is 700 m/s^2 at r = 0.3 dx,
    # against g: more than 0.1 m/s in 2e-4 s away from the wall, where a particle at dx / 2
    # gains nothing from it
    low, side = np.argmin(start[:, 1]), np.argmin(start[:, 0])
    assert start[low, 1] == start[side, 0] == 0.0015
    assert end[low, 3] > 0.1 and end[side, 2] > 0.1
    # as test_device_cuda_gives_the_processors_run
    assert_same_particles(cpu, gpu, times[1:], 0.01)
