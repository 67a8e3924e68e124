"""Particles on a wall, overlapping, or outside the domain at the start.

Each would give a pair of particles at distance zero in the first step (a particle and its
own ghost, or two particles), where the density flux divides 0 by 0: NaN, and with NaN
positions the cell list writes out of bounds (a segmentation fault, measured before these
checks). josephineParticles refuses such regions and josephineSolver such a start state, with
an error naming the region, the wall or the particles; a particle close to a wall but in
front of it is fine and runs.
"""

import os
import subprocess
import sys

import numpy as np
import pytest
from casebuilder import run_program
from stability_runs import ONE_THREAD, Stopwatch, fresh, tank_case

from josephine.io.fields import read_field, write_field
from josephine.io.timedirs import list_times

WIDTH, DEPTH, DX = 0.2, 0.1, 0.01


def program(name, case):
    code = f"import sys; sys.argv[0] = {name!r}; import josephine.utilities.{name} as m; m.entry()"
    result = subprocess.run(
        [sys.executable, "-c", code, "-case", str(case)],
        capture_output=True,
        text=True,
        env={**os.environ, **ONE_THREAD},
        timeout=120,
    )
    assert "Traceback" not in result.stderr, result.stderr
    return result.returncode, " ".join(result.stderr.split())


def box(lo, hi):
    return {"type": "box", "min": [*lo, 0], "max": [*hi, 0]}


@pytest.mark.parametrize(
    "label, fluid, expected",
    [
        (
            "on the left wall",
            {"water": box((-DX / 2, 0), (0.1, DEPTH))},
            ["region 'water' puts 10 particle(s) on or behind wall 'left'", "(0, 0.005)"],
        ),
        (
            "through the right wall",
            {"water": box((0, 0), (WIDTH + 3 * DX, DEPTH))},
            ["region 'water' puts 30 particle(s) on or behind wall 'right'", "outside the domain"],
        ),
        (
            "below the bottom",
            {"water": box((0, 0), (0.1, DEPTH)), "drop": box((0, -0.5), (0.02, -0.48))},
            ["region 'drop' puts 4 particle(s) on or behind wall 'bottom'"],
        ),
        (
            "overlapping regions",
            {"a": box((0, 0), (0.1, DEPTH)), "b": box((0.05, 0), (0.15, DEPTH))},
            ["regions 'a' and 'b' overlap: 50 particle(s) of 'b' lie inside 'a'"],
        ),
        (
            "overlapping regions off the lattice",
            {"a": box((0, 0), (0.1, DEPTH)), "b": box((0.053, 0.003), (0.153, DEPTH))},
            ["regions 'a' and 'b' overlap"],
        ),
    ],
)
def test_particle_generator_refuses(tmp_path, label, fluid, expected):
    case = tank_case(
        tmp_path / "case", width=WIDTH, depth=DEPTH, dx=DX, end_time=0.01, c0=10.0, fluid=fluid
    )
    with Stopwatch(f"josephineParticles, region {label}") as sw:
        code, message = program("josephineParticles", case)
        assert code == 1, message
        assert message.startswith("josephineParticles: error:")
        assert "system/particleDict" in message
        for piece in expected:
            assert piece in message, message
        assert not (case / "0").exists()
        sw.outcome = "clean error: " + message.split("particleDict: ", 1)[1][:80] + "..."


def move(index, position):
    def edit(x):
        x[index, :2] = position

    return edit


def same_place(x):
    x[5] = x[6]


@pytest.mark.parametrize(
    "label, edit, expected",
    [
        ("on the left wall", move(3, (0.0, 0.005)), ["on or behind a wall", "wall 'left'"]),
        ("behind the bottom", move(7, (0.075, -0.002)), ["on or behind a wall", "wall 'bottom'"]),
        ("outside the tank", move(9, (0.5, 0.05)), ["on or behind a wall", "wall 'right'"]),
        ("at another's place", same_place, ["at the same place as another particle"]),
    ],
)
def test_solver_refuses_a_start_state(tmp_path, label, edit, expected):
    """A 0/ edited by hand (or by another tool), which josephineParticles did not check."""
    case = tank_case(
        tmp_path / "case",
        width=WIDTH,
        depth=DEPTH,
        dx=DX,
        end_time=0.01,
        c0=10.0,
        fluid={"water": box((0, 0), (0.1, DEPTH))},
    )
    fresh(case)
    x = read_field(case / "0" / "x")
    edit(x)
    write_field(case / "0" / "x", x, object_name="x", location="0")
    with Stopwatch(f"josephineSolver, a particle {label} at the start") as sw:
        code, message = program("josephineSolver", case)
        assert code == 1, message
        assert message.startswith("josephineSolver: error:")
        assert f"{case / '0' / 'x'}:" in message and "cannot start a run" in message
        assert "(id " in message  # which particle, by its persistent id
        for piece in expected:
            assert piece in message, message
        assert [p.name for _, p in list_times(case)] == ["0"]  # not one step taken
        sw.outcome = "clean error: " + message.split("cannot start a run: ", 1)[1][:80] + "..."


def test_particle_close_to_a_wall_runs(tmp_path):
    """Documented behaviour: a particle a tenth of a spacing in front of a wall (closer than
    the lattice's dx/2) is a valid start; its ghost pushes it off."""
    case = tank_case(
        tmp_path / "case",
        width=WIDTH,
        depth=DEPTH,
        dx=DX,
        end_time=0.02,
        c0=10.0,
        fluid={"water": box((0, 0), (0.1, DEPTH))},
    )
    fresh(case)
    x = read_field(case / "0" / "x")
    x[3, 0] = 0.1 * DX
    write_field(case / "0" / "x", x, object_name="x", location="0")
    with Stopwatch("a particle 0.1 dx in front of a wall at the start") as sw:
        run_program("josephineSolver", case, env=ONE_THREAD)
        end = read_field(case / "0.02" / "x")
        assert np.isfinite(end).all() and (end[:, 0] > 0).all() and (end[:, 1] > 0).all()
        sw.outcome = "runs (documented): the ghost pushes it off, nothing crosses the wall"
