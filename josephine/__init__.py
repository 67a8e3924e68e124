"""josephine: weakly compressible SPH for water waves on coastal structures.

Implements the method of Cherfils, Pinon & Rivoalen (JNGCGC 2012), "Simulation en méthode
particulaire d'un écoulement de houle sur des ouvrages marins": eq. (4) of the paper with a
Gaussian kernel cut at 3 eps (eq. 2), a Rusanov density flux, ghost-particle slip walls, a
piston wavemaker, an absorbing zone and an immersed-boundary method.
"""

import os

__version__ = "0.1.0"

# numba's OpenMP threads spin between the many short parallel regions of a step by default;
# two runs side by side then each wait for the other's spinning threads (a damBreak to 0.3 s
# took 14 times as long as alone). Passive waiting puts them to sleep instead. It must be set
# before numba loads its OpenMP layer (at the first parallel kernel), hence here; a user's own
# OMP_WAIT_POLICY is kept.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
