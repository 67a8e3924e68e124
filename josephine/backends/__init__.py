"""The backend seam: what runs a step of the time loop (`josephine.simulation.run.Solver`),
behind one object, a *stepper*, so that the loop is the same on the processor (`cpu`), on one
NVIDIA GPU (`cuda`, numba's CUDA target, issue 18) and over MPI (issue 17: the same loop with
the communicator's reductions between the calls: `josephine.parallel.stepper`).

A stepper holds the fluid's state from the start of a run and advances it; the loop reads
the state on the host only through `to_host` (before writing a time or running a function
object) and the few numbers the calls return. Each call, in the order of a step:

| call                       | what it does                                                 |
|----------------------------|--------------------------------------------------------------|
| first_stage(t) -> pairs    | keep the state at t as the last good one, evaluate the first |
|                            | Runge-Kutta stage there (ghosts, cell list, eq. 4)           |
| sampler(t=None)            | what function objects and the absorbing paddle sample: that  |
|                            | stage's neighbourhood in host memory (t: the state's at t)   |
|                            | as a `josephine.physics.interpolation.Sampler`               |
| extremes()                 | (max |u|, max rho, max |du/dt|) of the state and that stage  |
|                            | (this process's particles: the loop reduces them globally)   |
| step(t, dt) -> pairs       | the other stages and the combination: the state at t + dt    |
| enforce_no_slip(t, dt)     | the immersed bodies' forcing at the end of the step          |
| check() -> diagnosis       | None if the state is physical (`simulation.checks`)          |
| keep_inside_walls(t, d)    | the reflection safeguard: (reflected, deep particle, wall)   |
| sort_by_cell()             | the state re-sorted in the last stage's cell order           |
| to_host()                  | the run's `Particles` filled with the state                  |
| last_good(), stage()       | the state at the start of the step, the last stage's state   |
|                            | (what a blow-up diagnoses), in host memory                   |
| restore_last_good()        | the state at the start of the step again (a blow-up writes   |
|                            | it before it stops the run)                                  |

`first_stage` and `step` raise `NeighbourSearchFailed` where the cell list fails.
`make_stepper` builds the one named by `device` in system/sphSolution (or `-device`)."""

from __future__ import annotations

from josephine.errors import JosephineError

DEVICES = ("cpu", "cuda")


def make_stepper(device: str, scene, particles, integrator: str, log=print):
    """The stepper of `device` for the run's `scene` and `particles` (a `Particles` the
    stepper keeps up to date at `to_host`), with the Runge-Kutta scheme `integrator`."""
    if device == "cpu":
        from josephine.backends.cpu import CpuStepper

        return CpuStepper(scene, particles, integrator)
    if device == "cuda":
        from josephine.backends.cuda import open_device

        open_device(scene, log)
        from josephine.backends.cuda.stepper import CudaStepper

        return CudaStepper(scene, particles, integrator)
    raise JosephineError(f"unknown device '{device}': expected one of {', '.join(DEVICES)}")
