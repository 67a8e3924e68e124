"""`CpuStepper`: the step on the processor, with josephine's numba kernels, the state being
the run's `Particles` themselves (nothing is copied: `to_host` does nothing)."""

from __future__ import annotations

import numpy as np

from josephine.boundaries.ghosts import reflect_at_walls
from josephine.boundaries.immersed import enforce_no_slip
from josephine.boundaries.polylines import reflect_at_polylines
from josephine.integrators.runge_kutta import RungeKutta
from josephine.integrators.timestep import state_extremes
from josephine.neighbours.celllist import Neighbourhood
from josephine.particles.state import Particles
from josephine.physics.interpolation import Sampler
from josephine.simulation.checks import Diagnosis, check_state


class CpuStepper:
    """The state of `particles` advanced by the Runge-Kutta scheme `integrator` through the
    right-hand side of `scene` (`josephine.simulation.scene.Scene`); the calls of the seam
    (`josephine.backends`)."""

    def __init__(self, scene, particles: Particles, integrator: str):
        self.scene = scene
        self.particles = particles
        self.rk = RungeKutta(integrator, particles.y.shape)
        self._last_good = particles.y.copy()
        self.nb: Neighbourhood | None = None  # the last stage's

    def derivative(self, y, t, dydt) -> int:
        pairs, self.nb = self.scene.derivative(y, self.particles.m, t, dydt)
        return pairs

    def first_stage(self, t: float) -> int:
        np.copyto(self._last_good, self.particles.y)
        return self.derivative(self.particles.y, t, self.rk.first_stage)

    def sampler(self, t: float | None = None) -> Sampler:
        """What the function objects sample: the neighbourhood of the last stage evaluated
        (after first_stage: the state at t), or (t given) the state's at t, built afresh."""
        nb = self.nb
        if t is not None:
            nb = self.scene.neighbourhood(self.particles.y, self.particles.m, t)
        return Sampler(nb, self.scene.kernel)

    def extremes(self) -> tuple[float, float, float]:
        return state_extremes(self.particles.y, self.rk.first_stage)

    def step(self, t: float, dt: float) -> int:
        pairs = 0

        def stage(y, t_stage, dydt):
            nonlocal pairs
            pairs += self.derivative(y, t_stage, dydt)

        self.rk.step(self.particles.y, t, dt, stage)
        return pairs

    def enforce_no_slip(self, t: float, dt: float) -> None:
        for body in self.scene.bodies:
            enforce_no_slip(body, self.particles.y, self.particles.m, t, dt)

    def check(self) -> Diagnosis | None:
        return check_state(self.particles.y, self.scene)

    def keep_inside_walls(self, t: float, max_depth: float) -> tuple[int, int, int]:
        """Reflect the particles behind the walls at time t by less than max_depth: (number
        reflected, a particle deeper or -1, its wall), planes first, then polylines."""
        y = self.particles.y
        n, deep, wall = reflect_at_walls(y, self.scene.walls_at(t), max_depth)
        lines = self.scene.polylines_at(t)
        if deep < 0 and lines is not None:
            more, deep, wall = reflect_at_polylines(y, lines, max_depth)
            n += more
        return n, deep, wall

    def sort_by_cell(self) -> None:
        order = self.nb.order
        self.particles.reorder(order[order < len(self.particles)])

    def to_host(self) -> None:
        """Nothing to do: the particles are the state."""

    def last_good(self) -> np.ndarray:
        return self._last_good

    def restore_last_good(self) -> None:
        np.copyto(self.particles.y, self._last_good)

    def stage(self) -> np.ndarray:
        return self.rk.y_stage
