"""Still water held for thousands of steps: it must stay still, inside its walls and
hydrostatic."""

import numpy as np
from stability_runs import RHO0, G, Stopwatch, Watch, fresh, long_wave_speed, run_watched, tank_case

from josephine.particles.state import X, Y
from josephine.physics.eos import pressure_of

WIDTH, DEPTH, DX = 0.3, 0.15, 0.01  # 30 x 15 = 450 particles


def test_still_tank_stays_still_and_hydrostatic(tmp_path):
    speed = long_wave_speed(DEPTH)  # sqrt(g H) = 1.21 m/s
    # c0 = 10 sqrt(gH), maxCo 0.4: dt = 4.4e-4 s, so 1.4 s is over 3000 steps
    case = tank_case(
        tmp_path / "still", width=WIDTH, depth=DEPTH, dx=DX, end_time=1.4, c0=10.0 * speed
    )
    with Stopwatch("still tank, 3000+ steps") as sw:
        fresh(case)
        watch = Watch()
        solver, summary = run_watched(case, watch)
        y = solver.particles.y
        assert summary.steps >= 3000
        # Spurious currents: measured 0.35 % of sqrt(gH) (the truncated kernel at the free
        # surface). 1 % of the long-wave speed would carry a particle 0.16 dx in the whole run:
        # anything above it is a current, not noise.
        assert max(watch.speed) < 0.01 * speed, max(watch.speed) / speed
        # No particle ever went through a wall (not even the shallow crossings the solver puts
        # back, which it counts), and all are inside the tank at the end.
        assert summary.wall_reflections == 0
        assert (y[:, X] > 0).all() and (y[:, X] < WIDTH).all() and (y[:, Y] > 0).all()
        # Pressure against rho0 g (h - y): measured within 1.0 % of rho0 g H everywhere (the
        # largest departures in the surface layer, where the kernel is truncated). 2 % leaves
        # room for round-off in the 7th power of the Tait equation; a drift of the kind the
        # paper's plain Rusanov flux gives (17 % in 3 s, see RusanovFlux) fails it at once.
        pressure = pressure_of(solver.scene.eos, y)
        hydrostatic = RHO0 * G * (DEPTH - y[:, Y])
        error = np.abs(pressure - hydrostatic).max() / (RHO0 * G * DEPTH)
        assert error < 0.02, error
        sw.outcome = (
            f"held {summary.steps} steps, max speed {max(watch.speed) / speed:.2%} of sqrt(gH), "
            f"0 wall crossings, pressure within {error:.2%} of rho g H"
        )
