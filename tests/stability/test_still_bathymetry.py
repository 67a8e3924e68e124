"""Still water over beds of polyline walls (issue 16), held to the flat tank's bounds of
test_still_tank.py: the largest speed below 1 % of sqrt(gH), no particle through a wall, the
pressure within 2 % of rho0 g (H - y). The cases and their 1e4-step table are in
still_tanks.py (README, "Walls").

What holds: the tank as one polyline (its right-angled corners are the planar corner rule)
and, for 2000 steps, a step (a convex and a concave right angle, whose ghosts fill the
solid exactly: test_polylines.py), since the fluid in the convex corner's own wedge has a
point image through the corner (without it a slow instability grew there: 0.35 % at 1500
steps, 6.5 % at 3000, 42 % at 1e4; with it 22 % at 1e4). What does not, and is marked so:
the step over 3000 steps, and the 1:20 beach and the trapezoidal breakwater, whose lattice
stairs along the slopes leave particles a fraction of dx from the wall: the first steps
throw them about (28 % of sqrt(gH) within 40 steps, as beside an infinite plane wall at
1:20).

Start lattices tried against it, which did not help (not kept): the lattice clipped at 0.3 or
0.5 dx from the walls (the slope 40 and 48 % within 550 steps, against 28 %: the gaps left
pull the particles in); columns dx wide spread evenly from the bed to the surface, which cut
the slope's RMS speed after 1000 steps from 3.0 to 1.1 % of sqrt(gH) but not what grows after
(1e4 steps, against the square lattice in the same session: slope 34.5 % against 39.2 %, but
pressure 58 % against 46 %; breakwater 61 % against 57 %). The largest speeds were at the
shoreline's wedge of water under 2 dx deep and at the beach's toe.

The toe's part was the concave corner's rule: with the nearest-point rule a particle
crossing a segment's normal gains or loses an image at once, however flat the corner (the
kink below). Concave corners from 135 degrees now blend their two images (`concave_share`):
over 1e4 steps the beach went from 39 % / 46 % / 5207 crossings to 28 % / 37 % / 5036 and the
breakwater from 57 % / 35 % / 428 to 19 % / 3.1 % / 247 (README's table). What remains is the
start lattice along the slopes (28 % within 40 steps), the shoreline's wedge (nearly all the
beach's crossings) and the convex corners. A packed start (`packing {}`: the sites moved off
the walls to dx / 2, then down the gradient of their kernel sums with the ghosts and the
still surface mirrored) holds a 1:20 ramp between flat beds
(test_packed_start_holds_a_ramp); with the wall force it holds the beach's walls
(test_packed_beach_with_wall_force_holds_its_walls); it leaves the water under a spacing
deep at the shoreline and the blended 1:2 toes (README, "Walls").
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
    [("polylineTank", 3000), ("step", 2000)],
)
def test_still_tank_over_polyline_walls_holds(tmp_path, name, steps):
    """The tank as one polyline, and a step over 2000 steps with its convex corner's point
    image (the fluid past both segments' ends mirrored through the corner,
    `josephine.boundaries.polylines.wedge_weights`): measured 0.63 % of sqrt(gH) and 1.35 %
    of pressure there, where without the point image the particle in the corner's own
    wedge (no image of its own) starts an exponential growth (1.1 % by step 2000, 42 % by
    1e4)."""
    with Stopwatch(f"still {name}, {steps} steps") as sw:
        result = run_still(still_case(tmp_path / name, name, steps))
        assert result.steps >= steps
        check_flat_tank_bounds(name, result)
        sw.outcome = f"max speed {result.speed:.2%}, pressure {result.pressure:.2%}"


def test_still_tank_over_a_kink_holds_its_walls(tmp_path):
    """Two segments meeting at 0.6 degrees, the flattest concave corner: with the blend of
    the two mirror images (`josephine.boundaries.polylines.concave_share`) no particle goes
    through the bed and the pressure stays within the flat tank's 2 % over 3000 steps; with
    the nearest-point rule (images appearing at once as particles cross a normal) the
    particle above the kink reached 19 % of sqrt(gH) within 120 steps, 24 % over 3000, with
    10 particles put back through the bed.
    The speed's bound is the lattice's, not the flat tank's: the start lattice stairs along
    the 1:100 segment, 0.35 to 0.5 dx from it, and the flat tank's lattice lowered by 0.3 dx
    (its bottom row 0.2 dx from the bed) reaches 5.4 % within 100 steps by itself; measured
    here 4.6 % and the pressure 1.94 % (4.9 % and 1.78 % over 1e4 steps, README's table)."""
    with Stopwatch("still kink, 3000 steps") as sw:
        result = run_still(still_case(tmp_path / "kink", "kink", 3000))
        assert result.steps >= 3000
        assert result.crossings == 0, f"{result.crossings} particles through the bed"
        assert result.pressure < 0.02, f"pressure {result.pressure:.2%} off hydrostatic"
        assert result.speed < 0.06, f"max speed {result.speed:.2%} of sqrt(gH)"
        sw.outcome = f"max speed {result.speed:.2%}, pressure {result.pressure:.2%}"


def test_packed_start_holds_a_ramp(tmp_path):
    """A 1:20 ramp between flat beds from a packed start (`packing {}`: josephine.particles.
    packing): no particle through a wall and the pressure within the flat tank's 2 % over 1000
    steps, the speed within 2 % of sqrt(gH), where the lattice start reaches 28 % within 40
    steps (its stairs) and puts 73 particles through the bed over 3000. The bound is twice the
    flat tank's: the speed still grows slowly at the ramp's blended toe (measured 1.53 % and
    1.37 % of pressure over 1000 steps, 1.92 % / 1.88 % and none put back over 3000, with
    the start moved off the walls; 3.3 % over 3000 with one put back at the toe without;
    README, "Walls")."""
    with Stopwatch("still ramp, packed, 1000 steps") as sw:
        result = run_still(still_case(tmp_path / "ramp", "ramp", 1000, packed=True))
        assert result.steps >= 1000
        assert result.crossings == 0, f"{result.crossings} particles through a wall"
        assert result.pressure < 0.02, f"pressure {result.pressure:.2%} off hydrostatic"
        assert result.speed < 0.02, f"max speed {result.speed:.2%} of sqrt(gH)"
        sw.outcome = f"max speed {result.speed:.2%}, pressure {result.pressure:.2%}"


def test_packed_beach_with_wall_force_holds_its_walls(tmp_path):
    """The 1:20 beach to the shoreline from a packed start, its sites first moved off the
    walls and the shoreline's wedge packed with the rest (`josephine.particles.packing`),
    with `wallForce monaghanKajtar` at K = 0.001 c0^2: no particle through a wall over 2000
    steps, the pressure within 4.5 % and the speed within 13 % of sqrt(gH) (measured
    3.3 % and 10.8 %, the largest speed at the shoreline's tip, in water about dx deep;
    the margins, a third and a fifth of the figures, allow for another machine's
    round-off at that tip). With the wedge held on the lattice's stairs instead, 39.9 %
    and 5.4 %: the force threw off the bed the particles the stairs left a tenth of dx
    from it. Not the flat tank's bounds: the water under a spacing deep at the shoreline
    is what is left."""
    schemes = {"wallForce": "monaghanKajtar", "wallForceCoefficient": 0.001}
    with Stopwatch("still beach, packed, wall force, 2000 steps") as sw:
        result = run_still(still_case(tmp_path / "slope", "slope", 2000, True, schemes))
        assert result.steps >= 2000
        assert result.crossings == 0, f"{result.crossings} particles through a wall"
        assert result.pressure < 0.045, f"pressure {result.pressure:.2%} off hydrostatic"
        assert result.speed < 0.13, f"max speed {result.speed:.2%} of sqrt(gH)"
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
