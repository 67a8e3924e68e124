"""Run on MPI ranks by tests/parallel/test_mpi.py (`mpiexec -n N python mpi_check.py`):
the MPI communicator's collectives and exchange, then the halo and the migration of the dam
break through it, each rank checking its own part against the undecomposed state it also
builds. A failed check raises inside `stop_all_on_error`, which ends every rank; each rank
that passes prints `rank R of N: ok`.

`mpi_check.py fail` has the last rank raise, to show that it stops the others.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

TESTS = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(TESTS / "unit"))  # the helpers of the in-process halo tests

from test_halo import DAM_BREAK, DX, neighbour_rows  # noqa: E402

from josephine.case.settings import read_case  # noqa: E402
from josephine.parallel.communicator import MPICommunicator  # noqa: E402
from josephine.parallel.decomposition import Decomposition, balanced_cuts  # noqa: E402
from josephine.parallel.halo import HALO_COLUMNS, exchange_halo, migrate  # noqa: E402
from josephine.particles.generate import generate_particles  # noqa: E402
from josephine.particles.state import Particles  # noqa: E402
from josephine.simulation.scene import Scene  # noqa: E402


def check(condition: bool, what: str) -> None:
    if not condition:
        raise AssertionError(what)


def collectives(comm) -> None:
    r, n = comm.rank, comm.size
    check(comm.sum(r + 1) == n * (n + 1) // 2, "sum of numbers")
    check((comm.max(float(r)), comm.min(float(r))) == (n - 1.0, 0.0), "max and min")
    total = comm.sum(np.array([float(r), 1.0]))
    check(np.array_equal(total, [n * (n - 1) / 2, n]), f"sum of arrays: {total}")
    check(np.array_equal(comm.max(np.array([r, -r])), [n - 1, 0]), "max of arrays")
    check(comm.allgather(r * r) == [k * k for k in range(n)], "allgather")
    check(comm.broadcast("latestTime" if r == 0 else None) == "latestTime", "broadcast")
    comm.barrier()
    check(comm.verdict(None) is None, "verdict without a problem")
    found = comm.verdict(f"blew up on {r}" if r > 0 else None)
    check(found == (1, "blew up on 1"), f"verdict names the lowest rank with a problem: {found}")
    # a ring: to the next rank r + 1 rows of r, none to the one before (unless it is the next)
    after, before = (r + 1) % n, (r - 1) % n
    outgoing = {after: np.full((r + 1, 3), float(r))}
    if before != after:
        outgoing[before] = np.empty((0, 3))
    received = comm.exchange(outgoing, sorted({after, before}), 3)
    check(np.array_equal(received[before], np.full((before + 1, 3), float(before))), "ring")
    if before != after:
        check(received[after].shape == (0, 3), "an empty block")


def halo_and_migration(comm, scene) -> None:
    s = read_case(DAM_BREAK)
    p = generate_particles(s.particles.regions, DX, s.physical)
    rng = np.random.default_rng(11)  # the same state on every rank, as tests/unit/test_halo
    p.y[:, :2] += rng.uniform(-0.2, 0.2, (len(p), 2)) * DX
    p.y[:, 2:4] = rng.normal(0.0, 0.3, (len(p), 2))
    p.y[:, 4] *= 1.0 + rng.normal(0.0, 1e-3, len(p))
    reach = scene.kernel.cutoff
    slabs = Decomposition("slabs", balanced_cuts(p.y[:, 0], comm.size), ())
    own = np.flatnonzero(slabs.owner(p.y[:, :2]) == comm.rank)
    serial = neighbour_rows(p.y, p.m, scene, len(p))
    # the particles move right across the cuts, not yet migrated: the halo still completes
    for shift in (0.0, 0.7 * DX):
        y = p.y[own].copy()
        y[:, 0] += shift
        whole = p.y.copy()
        whole[:, 0] += shift
        expected = serial if shift == 0.0 else neighbour_rows(whole, p.m, scene, len(p))
        halo_y, halo_m, halo_key = exchange_halo(comm, slabs, y, p.m[own], p.id[own], reach)
        check(np.array_equal(p.y[halo_key, 2:], halo_y[:, 2:]), "the order keys travel")
        seen = neighbour_rows(
            np.concatenate([y, halo_y]), np.concatenate([p.m[own], halo_m]), scene, len(own)
        )
        check(seen == [expected[i] for i in own], f"neighbours after a shift of {shift:g} m")
    mine = Particles(y, p.m[own], p.kind[own], p.id[own])
    kept, key, problem = migrate(comm, slabs, mine, p.id[own], reach)
    check(problem is None, f"no stray: {problem}")
    check(np.array_equal(key, kept.id), "the order keys migrate with their particles")
    check(np.all(slabs.owner(kept.y[:, :2]) == comm.rank), "each particle with its owner")
    ids = np.concatenate(comm.allgather(kept.id))
    check(np.array_equal(np.sort(ids), np.sort(p.id)), "every particle on one rank, once")
    check(comm.sum(len(kept)) == len(p), "the count kept")
    # a particle of the first slab flown over the second: the first rank keeps it and
    # every rank stops with its diagnosis
    if comm.size >= 3:
        if comm.rank == 0:
            kept.y[0, 0] = 10.0
        kept, key, problem = migrate(comm, slabs, kept, key, reach)
        found = comm.verdict(problem)
        check(
            found is not None and found[0] == 0 and "beyond its neighbours" in found[1],
            f"the stray's verdict: {found}",
        )
    check(HALO_COLUMNS == 7, "56 bytes a halo row")


def main() -> None:
    comm = MPICommunicator()
    with comm.stop_all_on_error():
        if sys.argv[1:] == ["fail"]:
            comm.barrier()
            if comm.rank == comm.size - 1:
                raise RuntimeError("a rank that fails")
            comm.barrier()  # the others wait here, until the failing rank's abort ends them
        collectives(comm)
        halo_and_migration(comm, Scene.from_settings(read_case(DAM_BREAK)))
    print(f"rank {comm.rank} of {comm.size}: ok", flush=True)


if __name__ == "__main__":
    main()
