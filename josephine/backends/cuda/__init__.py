"""The solver's step on one NVIDIA GPU, through numba's CUDA target (numba-cuda: `pip install
-e '.[cuda]'`).

The same kernels as the CPU path, one thread a particle: `ghosts` and `polylines` (the
walls' ghosts in two passes and a prefix sum, the polylines' reflection safeguard),
`celllist` (a counting sort by cell on the device, the CPU's row order), `rhs` (the
right-hand side of eq. (4) in the gather form and the absorbing zone), `correction` and
`density_gradient` (the pre-passes of the kernel gradient correction and of delta-SPH's
diffusion), `wall_force` (the owner of each row for the wall force), `state` (Runge-Kutta
stages, plane walls, re-sorting), `reductions` (prefix sums, time-step extremes, checks),
`terms` (the optional terms dispatched on the device) and `stepper` (`CudaStepper`: the
state kept on the device between steps, behind the time loop's backend seam,
`josephine.backends`).

Under numba's CUDA simulator (`NUMBA_ENABLE_CUDASIM=1` before numba.cuda is first imported)
the same kernels run as Python on the CPU, slowly: the tests use it where no GPU is at hand.
"""

from __future__ import annotations

import importlib.util

from josephine.errors import JosephineError


def simulated() -> bool:
    """Whether numba's CUDA target is the simulator (NUMBA_ENABLE_CUDASIM=1)."""
    try:
        from numba.cuda.core import config
    except ImportError:  # no numba-cuda: `unavailable` says so
        return False
    return bool(config.ENABLE_CUDASIM)


# Threads of a block (a power of two, a multiple of the warp). The simulator runs each thread
# of a block as a Python thread and polls them all: there, blocks of one warp run faster.
# Nothing computed depends on it (the reductions' maxima and integer sums are exact).
THREADS = 32 if simulated() else 128


def blocks(n: int) -> int:
    """Blocks of THREADS that cover n items (at least one, so that a launch is valid)."""
    return max(1, (n + THREADS - 1) // THREADS)


def unavailable() -> str | None:
    """Why the CUDA backend cannot run here (None: it can, on a GPU or the simulator)."""
    if importlib.util.find_spec("numba_cuda") is None:
        return "numba's CUDA target (the package numba-cuda) is not installed"
    try:
        from numba import cuda
    except ImportError as err:  # numba-cuda without the CUDA bindings
        return f"numba's CUDA target cannot be imported ({err})"
    if cuda.is_available():
        return None
    try:
        cuda.current_context()
    except Exception as err:  # the driver's own words: library not found, no device, ...
        return " ".join(str(err).split())
    return "no CUDA device was found"


def require_cuda() -> None:
    """Raise the one-paragraph error of `device cuda` where no CUDA device or driver is found."""
    reason = unavailable()
    if reason is not None:
        raise JosephineError(no_device_message(reason))


def no_device_message(reason: str) -> str:
    """What a user reads where the CUDA backend cannot run, with the reason found."""
    return (
        f"The CUDA backend (device cuda) cannot run here: {reason.rstrip(' .:')}. It needs an "
        "NVIDIA GPU with its driver (libcuda, as `nvidia-smi` shows it) and numba's CUDA "
        "target with the CUDA libraries, which `pip install -e '.[cuda]'` installs "
        "(numba-cuda with the CUDA 12 toolkit's wheels; a driver of CUDA 12 or newer). "
        "Without a GPU the solver runs on the processor (the default); numba's simulator "
        "(NUMBA_ENABLE_CUDASIM=1) runs the CUDA kernels on the processor too, far more "
        "slowly, for tests."
    )


def open_device(scene, log) -> None:
    """Check that `scene` can run on the GPU (a device and its driver) and log the device's
    name; a clear error where not."""
    require_cuda()
    from numba import cuda

    if simulated():
        log("Device = cuda: numba's CUDA simulator (the kernels run on the processor)")
        return
    device = cuda.get_current_device()
    name = device.name.decode() if isinstance(device.name, bytes) else str(device.name)
    major, minor = device.compute_capability
    log(f"Device = cuda: {name} (compute capability {major}.{minor})")
