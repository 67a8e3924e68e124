"""Tests of josephine.parallel.halo, with 2 to 4 ranks simulated in one process: the blocks
each rank would send are handed to the others by the test. The dam break's particles are
split into subdomains; every rank builds its halo, appends it to its own particles and makes
the ghosts of both (halos before ghosts); each particle it owns must then see exactly the
neighbours (fluid and ghost rows, every value of them) it sees undecomposed, and the
right-hand side of eq. (4) must be that of the undecomposed state up to the order of its
sums. Then the particles move across the cuts, without migration and with it.

The real MPI exchange of the same functions is tests/parallel/test_mpi.py.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from josephine.boundaries.ghosts import make_ghosts
from josephine.case.settings import read_case
from josephine.neighbours.celllist import build_neighbourhood
from josephine.parallel.communicator import SerialCommunicator
from josephine.parallel.decomposition import Decomposition
from josephine.parallel.halo import (
    HALO_COLUMNS,
    exchange_halo,
    extent,
    halo_plan,
    migrate,
    migration_plan,
    pack_halo,
    pack_particles,
    unpack_halo,
    unpack_particles,
)
from josephine.particles.generate import generate_particles
from josephine.particles.state import Particles
from josephine.physics.rhs import evaluate_rhs
from josephine.simulation.scene import Scene

DAM_BREAK = Path(__file__).resolve().parents[2] / "tutorials" / "damBreak"
DX = 0.015  # the tutorial's spacing (H / resolution = 0.6 / 40)


@pytest.fixture(scope="module")
def scene() -> Scene:
    return Scene.from_settings(read_case(DAM_BREAK))


@pytest.fixture(scope="module")
def state(scene) -> Particles:
    """The dam break's 3200 particles off their lattice (by up to 0.2 dx), with random
    velocities and densities, so that every value of a row counts."""
    s = read_case(DAM_BREAK)
    assert s.particles.dx == DX
    p = generate_particles(s.particles.regions, DX, s.physical)
    rng = np.random.default_rng(11)
    p.y[:, :2] += rng.uniform(-0.2, 0.2, (len(p), 2)) * DX
    p.y[:, 2:4] = rng.normal(0.0, 0.3, (len(p), 2))
    p.y[:, 4] *= 1.0 + rng.normal(0.0, 1e-3, len(p))
    return p


def neighbour_rows(y, m, scene, owned: int) -> list[frozenset]:
    """For each of the first `owned` particles of the state y (masses m): the rows (x, y, u,
    v, rho, m) within the kernel's cut-off, fluid and ghosts, itself excepted."""
    ghosts = make_ghosts(
        y, m, scene.walls_at(0.0), scene.kernel.cutoff, scene.eos, np.asarray(scene.gravity)
    )
    rows = np.vstack(
        [np.column_stack([y, m]), np.column_stack([ghosts.x, ghosts.u, ghosts.rho, ghosts.m])]
    )
    out = []
    for i in range(owned):
        d2 = (rows[:, 0] - y[i, 0]) ** 2 + (rows[:, 1] - y[i, 1]) ** 2
        near = np.flatnonzero(d2 < scene.kernel.cutoff2)
        out.append(frozenset(map(tuple, rows[near[near != i]])))
    return out


def right_hand_side(y, m, scene) -> np.ndarray:
    """dy/dt of eq. (4) for every fluid row of y, through the solver's kernels."""
    ghosts = make_ghosts(
        y, m, scene.walls_at(0.0), scene.kernel.cutoff, scene.eos, np.asarray(scene.gravity)
    )
    nb, ok = build_neighbourhood(y, m, ghosts, scene.eos, scene.kernel.cutoff)
    assert ok
    dydt = np.empty_like(y)
    evaluate_rhs(
        nb,
        scene.kernel,
        scene.gravity,
        scene.viscosity,
        scene.density_flux,
        scene.shifting,
        None,
        dydt,
    )
    return dydt


def halos(decomposition, y, m, owner, reach):
    """Each rank's (own rows, halo state, halo masses, halo order keys: their rows in y), its
    blocks handed over by hand as `exchange_halo` would through MPI, and the plans (who sends
    whom which rows)."""
    ranks = range(decomposition.size)
    own = [np.flatnonzero(owner == r) for r in ranks]
    extents = [extent(decomposition, r, y[own[r], :2]) for r in ranks]
    plans = [halo_plan(extents, r, y[own[r], :2], reach) for r in ranks]
    for r in ranks:  # the exchange is both ways: every pair sends to each other
        assert all(r in plans[s] for s in plans[r])
    out = []
    for r in ranks:
        received = {s: pack_halo(y[own[s]], m[own[s]], own[s], plans[s][r]) for s in plans[r]}
        out.append((own[r], *unpack_halo(received)))
    return out, plans


CORNER = Decomposition("simple", (2 * DX,), (2 * DX,))  # 4 boxes, the first 2 x 2 particles
DECOMPOSITIONS = {
    "2 slabs": Decomposition("slabs", (0.6,), ()),
    "3 slabs": Decomposition("slabs", (0.405, 0.795), ()),
    "2 x 2 boxes": Decomposition("simple", (0.6,), (0.3,)),
    "boxes at the corner": CORNER,
}


@pytest.mark.parametrize("name", DECOMPOSITIONS)
def test_each_rank_sees_the_neighbours_of_the_undecomposed_state(name, scene, state):
    decomposition = DECOMPOSITIONS[name]
    y, m = state.y, state.m
    reach = scene.kernel.cutoff
    serial = neighbour_rows(y, m, scene, len(y))
    serial_rhs = right_hand_side(y, m, scene)
    parts, plans = halos(decomposition, y, m, decomposition.owner(y[:, :2]), reach)
    halo_ghosts_seen = 0
    for rank, (own, halo_y, halo_m, halo_key) in enumerate(parts):
        assert np.array_equal(y[halo_key], halo_y) and np.array_equal(m[halo_key], halo_m)
        y_rank = np.concatenate([y[own], halo_y])
        m_rank = np.concatenate([m[own], halo_m])
        seen = neighbour_rows(y_rank, m_rank, scene, len(own))
        assert seen == [serial[i] for i in own], f"rank {rank}"
        # the sums are the same but for their order (the cell grid starts at the rank's own
        # lowest particle): ~40 terms, each rounding by 1.1e-16 of the sum of their sizes,
        # which the cancelling pressures make up to ~100 times the largest derivative of a
        # column: 1e-12 of that
        rhs = right_hand_side(y_rank, m_rank, scene)[: len(own)]
        scale = np.abs(serial_rhs).max(axis=0)
        assert np.all(np.abs(rhs - serial_rhs[own]) <= 1e-12 * scale), f"rank {rank}"
        # the halo particles near the walls are mirrored by the rank that receives them
        ghosts = make_ghosts(
            y_rank, m_rank, scene.walls_at(0.0), reach, scene.eos, np.asarray(scene.gravity)
        )
        from_halo = ghosts.source >= len(own)
        rows = np.column_stack([ghosts.x, ghosts.u, ghosts.rho, ghosts.m])[from_halo]
        used = set().union(*seen) & set(map(tuple, rows))
        halo_ghosts_seen += len(used)
        # the boxes beside the corner box see double images (through the corner (0, 0)) of
        # its particles, their halo (the box across the corner is beyond the cut-off)
        if decomposition is CORNER and rank in (1, 2):
            assert any(gx < 0 and gy < 0 for gx, gy, *_ in used), f"rank {rank}"
    assert halo_ghosts_seen > 0
    rows = sum(len(rows) for plan in plans for rows in plan.values())
    print(f"\n[halo] {name}: {rows} halo rows, {halo_ghosts_seen} ghosts of them seen")


def test_particles_that_crossed_a_cut_before_migrating(scene, state):
    """Between two migrations particles leave their box: the ranks' extents grow with them
    and the halo still completes every neighbourhood. Then the migration hands each to the
    owner of its new box, whole."""
    decomposition = DECOMPOSITIONS["3 slabs"]
    owner = decomposition.owner(state.y[:, :2])
    y = state.y.copy()
    y[:, 0] += 0.7 * DX  # the column's particles all move right, past the cuts
    crossed = decomposition.owner(y[:, :2]) != owner
    assert crossed.sum() == 2 * 40  # a column at each cut
    serial = neighbour_rows(y, state.m, scene, len(y))
    parts, _ = halos(decomposition, y, state.m, owner, scene.kernel.cutoff)
    for own, halo_y, halo_m, _ in parts:
        y_rank = np.concatenate([y[own], halo_y])
        m_rank = np.concatenate([state.m[own], halo_m])
        assert neighbour_rows(y_rank, m_rank, scene, len(own)) == [serial[i] for i in own]
    # the migration, the blocks handed over by hand as `migrate` does through MPI
    moved = Particles(y, state.m, state.kind, state.id)
    own = [np.flatnonzero(owner == r) for r in range(3)]
    ranks = [Particles(y[o], state.m[o], state.kind[o], state.id[o]) for o in own]
    plans = [
        migration_plan(decomposition, r, ranks[r].y[:, :2], scene.kernel.cutoff) for r in range(3)
    ]
    assert all(len(strays) == 0 for _, strays in plans)
    after = []
    for r in range(3):
        leaving = np.concatenate(list(plans[r][0].values()))
        stay = np.setdiff1d(np.arange(len(ranks[r])), leaving)
        arrived = [
            pack_particles(ranks[s], own[s], plans[s][0][r]) for s in range(3) if r in plans[s][0]
        ]
        records = np.concatenate([pack_particles(ranks[r], own[r], stay), *arrived])
        p, key = unpack_particles(records)
        assert np.array_equal(state.id[key], p.id)  # the order key travels with its particle
        after.append(p)
    ids = np.concatenate([p.id for p in after])
    assert sorted(ids) == sorted(state.id)  # each particle on one rank
    new_owner = decomposition.owner(y[:, :2])
    by_id = np.argsort(state.id)
    for r, p in enumerate(after):
        rows = by_id[np.searchsorted(state.id[by_id], p.id)]
        assert np.all(new_owner[rows] == r)
        assert np.array_equal(p.y, moved.y[rows]) and np.array_equal(p.m, moved.m[rows])
        assert np.array_equal(p.kind, moved.kind[rows])


def test_a_particle_that_jumped_beyond_the_neighbours_is_a_stray(state, scene):
    """A particle can only have moved to a neighbouring box in one step; one found farther
    has flown off: `migrate` keeps it and returns the diagnosis (for `verdict`)."""
    decomposition = DECOMPOSITIONS["3 slabs"]
    own = np.flatnonzero(decomposition.owner(state.y[:, :2]) == 0)
    y = state.y[own].copy()
    y[5, 0] = 1.0  # from the first slab into the third, over the second
    plan, strays = migration_plan(decomposition, 0, y[:, :2], scene.kernel.cutoff)
    assert list(plan) == [1] and strays.tolist() == [5]


def test_one_rank_has_no_halo_and_no_migration(state, scene):
    """The serial communicator: one subdomain, no neighbour, nothing sent, nothing lost."""
    comm = SerialCommunicator()
    whole = Decomposition("slabs", (), ())
    key = np.arange(len(state))
    halo_y, halo_m, halo_key = exchange_halo(
        comm, whole, state.y, state.m, key, scene.kernel.cutoff
    )
    assert halo_y.shape == (0, 5) and halo_m.shape == (0,) and halo_key.shape == (0,)
    kept, kept_key, problem = migrate(comm, whole, state, key, scene.kernel.cutoff)
    assert problem is None and np.array_equal(kept_key, key)
    for name in ("y", "m", "kind", "id"):
        assert np.array_equal(getattr(kept, name), getattr(state, name))
    assert HALO_COLUMNS == 7  # x y u v rho m and the order key: the 56 bytes a halo row costs
