"""What the immersed bodies' forcing copies between the device and the host in a step, on
tutorials/plateWave: `CudaStepper.enforce_no_slip` runs the forcing on the host, so each step
the particles within reach of a body's markers go there and back. Counted by wrapping the
device arrays' copies (every byte between host and device passes through `copy_to_host` or
`copy_to_device` there: the kernels' scalar arguments are not arrays), with the figures the
count must equal (the rows the host's `candidates_near` selects, 40 B of state and 8 B of
mass a row to the host, 40 B back, 8 B for the count of rows). Under numba's simulator where
no GPU is at hand (the bytes are the same; times are not printed):

    NUMBA_ENABLE_CUDASIM=1 python tests/device/forcing_copies.py [--resolution N]

(default: the tutorial's own resolution).
"""

from __future__ import annotations

import argparse
import re
import shutil
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path[:0] = [str(ROOT), str(ROOT / "tests" / "unit")]


def plate(resolution: int | None):
    """The settings and particles of tutorials/plateWave at `resolution` (None: its own)."""
    from josephine.case.settings import read_case
    from josephine.particles.generate import generate_particles

    with tempfile.TemporaryDirectory() as tmp:
        case = Path(tmp) / "plateWave"
        shutil.copytree(ROOT / "tutorials" / "plateWave", case)
        if resolution is not None:
            path = case / "system" / "particleDict"
            text = re.sub(
                r"^resolution\s+\d+;", f"resolution {resolution};", path.read_text(), flags=re.M
            )
            path.write_text(text)
        settings = read_case(case)
    p = settings.particles
    return settings, generate_particles(p.regions, p.dx, settings.physical)


class CopyCounter:
    """Within: the bytes each way through the methods of the device array class `cls`."""

    def __init__(self, cls):
        self.cls = cls
        self.to_host = self.to_device = 0

    def __enter__(self):
        import numpy as np

        counter, cls = self, self.cls
        self.saved = cls.copy_to_host, cls.copy_to_device

        def copy_to_host(array, *args, **kwargs):
            counter.to_host += array.nbytes
            return counter.saved[0](array, *args, **kwargs)

        def copy_to_device(array, source, *args, **kwargs):
            if isinstance(source, np.ndarray):  # from the device itself: no transfer
                counter.to_device += source.nbytes
            return counter.saved[1](array, source, *args, **kwargs)

        cls.copy_to_host, cls.copy_to_device = copy_to_host, copy_to_device
        return self

    def __exit__(self, *exc):
        self.cls.copy_to_host, self.cls.copy_to_device = self.saved


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", type=int, default=None)
    args = parser.parse_args()

    from josephine.backends.cuda import no_device_message, simulated, unavailable

    reason = unavailable()
    if reason is not None:
        print(no_device_message(reason), file=sys.stderr)
        return 1
    from cuda_cases import simulator_threads

    from josephine.backends.cuda.stepper import CudaStepper
    from josephine.boundaries.immersed import candidates_near
    from josephine.simulation.scene import Scene

    settings, particles = plate(args.resolution)
    scene = Scene.from_settings(settings)
    n = len(particles)
    where = "numba's CUDA simulator" if simulated() else "the GPU"
    print(f"tutorials/plateWave, dx = {scene.dx:.4g} m: {n} particles, on {where}")
    state = n * (particles.y.itemsize * particles.y.shape[1] + particles.m.itemsize)
    t, dt = 0.0, 1e-4  # the state at rest: which rows are in reach, not the forcing's values
    with simulator_threads():
        stepper = CudaStepper(scene, particles, settings.solution.integrator)
        stepper.first_stage(t)  # as in a step: the forcing comes after the stages
        total = 0
        for body in scene.bodies:
            expected = len(candidates_near(body, particles.y, t))
            with CopyCounter(type(stepper.y)) as copies:
                stepper.enforce_no_slip(t, dt)
            # the count of rows (8 B), then 40 B of state and 8 B of mass a row out, 40 B back
            predicted = (8 + 48 * expected, 40 * expected)
            assert (copies.to_host, copies.to_device) == predicted, (copies.__dict__, predicted)
            total += copies.to_host + copies.to_device
            print(
                f"  body {body.name}: {len(body.markers)} markers, {expected} particles in "
                f"reach ({expected / n:.1%}); per step {copies.to_host} B to the host, "
                f"{copies.to_device} B back"
            )
    print(
        f"  in all {total} B a step, {total / state:.1%} of the state's {state} B "
        f"(x, y, u, v, rho and m of every particle)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
