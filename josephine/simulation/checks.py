"""Checks after each step that the state is still physical; the diagnosis names when, where
and which particles."""

from __future__ import annotations

import numpy as np

from josephine.particles.state import RHO
from josephine.simulation.scene import Scene

# Densities outside these bounds (relative to rho0) are far beyond the ~1 % variations of a
# weakly compressible run (the paper, section 2.2): the run has blown up.
DENSITY_BOUNDS = (0.5, 1.5)
# How many offending particles a message lists.
SHOWN = 5


def _describe(indices: np.ndarray, y: np.ndarray) -> str:
    shown = ", ".join(
        f"#{i} at ({y[i, 0]:.4g}, {y[i, 1]:.4g}) rho = {y[i, RHO]:.5g}" for i in indices[:SHOWN]
    )
    more = f" and {len(indices) - SHOWN} more" if len(indices) > SHOWN else ""
    return f"{len(indices)} particle(s): {shown}{more}"


def check_state(y: np.ndarray, scene: Scene) -> str | None:
    """None if the state is sound, else what is wrong and with which particles."""
    bad = np.flatnonzero(~np.isfinite(y).all(axis=1))
    if len(bad):
        return f"non-finite values in {_describe(bad, np.nan_to_num(y))}"
    rel = y[:, RHO] / scene.eos.rho0
    bad = np.flatnonzero((rel < DENSITY_BOUNDS[0]) | (rel > DENSITY_BOUNDS[1]))
    if len(bad):
        return (
            f"density outside {DENSITY_BOUNDS[0]}..{DENSITY_BOUNDS[1]} rho0 in {_describe(bad, y)}"
        )
    return None
