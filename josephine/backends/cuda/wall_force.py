"""The wall force's record on the device (`josephine.physics.terms.MonaghanKajtarWallForce`,
after Monaghan & Kajtar 2009): the fluid particle each work row mirrors, one thread a row.

The pair loop (`josephine.backends.cuda.rhs`) takes the CPU's record with these owners and
adds the CPU's `monaghan_kajtar_pair` of each image of a particle. The owners are the CPU's
`image_owners`, row by row (that loop is an njit function of arrays, which numba's simulator
cannot call from a kernel: the two lines of its body are repeated here).
"""

from __future__ import annotations

import numpy as np
from numba import cuda

from josephine.backends.cuda import THREADS, blocks
from josephine.physics.terms import MonaghanKajtarWallForce


@cuda.jit(cache=True)
def _image_owners(order, n_fluid, source, owner):
    k = cuda.grid(1)
    if k >= owner.shape[0]:
        return
    g = order[k] - n_fluid  # the ghost a row holds, negative for a fluid row
    owner[k] = source[g] if g >= 0 else -1


class DeviceWallForce:
    """The owners of a `MonaghanKajtarWallForce` record for each right-hand side, in a
    buffer that grows with the work array."""

    def __init__(self, wall_force: MonaghanKajtarWallForce):
        self.wall_force = wall_force
        self.owner = cuda.device_array(THREADS, np.int64)

    def record(self, nb, ghosts) -> MonaghanKajtarWallForce:
        """The record with the owner of every row of the device neighbourhood `nb` (ghosts:
        the `Ghosts` it holds), as `with_image_owners` gives it on the CPU."""
        rows = nb.work.shape[0]
        if self.owner.shape[0] < rows:
            self.owner = cuda.device_array(rows + rows // 4 + THREADS, np.int64)
        owner = self.owner[:rows]
        _image_owners[blocks(rows), THREADS](nb.order, nb.n_fluid, ghosts.source, owner)
        return self.wall_force._replace(owner=owner)
