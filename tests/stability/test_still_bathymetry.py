"""Still water over beds of polyline walls (issue 16), held to the flat tank's bounds of
test_still_tank.py: the largest speed below 1 % of sqrt(gH), no particle through a wall, the
pressure within 2 % of rho0 g (H - y). The cases and their 1e4-step table are in
still_tanks.py (README, "Walls").

What holds: the tank as one polyline (its right-angled corners are the planar corner rule)
and, for a thousand steps, a step (a convex and a concave right angle, whose ghosts fill
the solid exactly: test_polylines.py). What does not, and is marked so: the step over 3000
steps (a slow instability grows at its convex corner: 0.35 % at 1500 steps, 6.5 % at 3000,
42 % at 1e4), and the 1:20 beach and the trapezoidal breakwater, whose lattice stairs along
the slopes leave particles a fraction of dx from the wall: the first steps throw them about
(28 % of sqrt(gH) within 40 steps, as beside an infinite plane wall at 1:20).

Start lattices tried against it, which did not help (not kept): the lattice clipped at 0.3 or
0.5 dx from the walls (the slope 40 and 48 % within 550 steps, against 28 %: the gaps left
pull the particles in); columns dx wide spread evenly from the bed to the surface, which cut
the slope's RMS speed after 1000 steps from 3.0 to 1.1 % of sqrt(gH) but not what grows after
(1e4 steps, against the square lattice in the same session: slope 34.5 % against 39.2 %, but
pressure 58 % against 46 %; breakwater 61 % against 57 %). The largest speeds are at the
shoreline's wedge of water under 2 dx deep and at the beach's toe.
"""

import pytest
from stability_runs import Stopwatch
from still_tanks import run_still, still_case


def check_flat_tank_bounds(name: str, result) -> None:
    assert result.speed < 0.01, f"{name}: max speed {result.speed:.2%} of sqrt(gH)"
    assert result.crossings == 0, f"{name}: {result.crossings} particles through a wall"
    assert result.pressure < 0.02, f"{name}: pressure {result.pressure:.2%} off hydrostatic"


@pytest.mark.parametrize(
    "name, steps",
    [("polylineTank", 3000), ("step", 1000)],
)
def test_still_tank_over_polyline_walls_holds(tmp_path, name, steps):
    with Stopwatch(f"still {name}, {steps} steps") as sw:
        result = run_still(still_case(tmp_path / name, name, steps))
        assert result.steps >= steps
        check_flat_tank_bounds(name, result)
        sw.outcome = f"max speed {result.speed:.2%}, pressure {result.pressure:.2%}"


@pytest.mark.xfail(
    strict=True,
    reason="known miss (issue 16): spurious currents grow at convex corners and along "
    "slopes the lattice is not aligned with; see the module docstring",
)
@pytest.mark.parametrize(
    "name, steps",
    [("step", 3000), ("slope", 500), ("breakwater", 500)],
)
def test_still_tank_over_slopes_and_convex_corners(tmp_path, name, steps):
    result = run_still(still_case(tmp_path / name, name, steps))
    check_flat_tank_bounds(name, result)
