"""josephine: weakly compressible SPH for water waves on coastal structures.

Implements the method of Cherfils, Pinon & Rivoalen (JNGCGC 2012), "Simulation en méthode
particulaire d'un écoulement de houle sur des ouvrages marins": eq. (4) of the paper with a
Gaussian kernel cut at 3 eps (eq. 2), a Rusanov density flux, ghost-particle slip walls
(planes and polylines), piston and flap wavemakers, an absorbing zone and an
immersed-boundary method.
"""

import os

__version__ = "0.1.0"

# numba's OpenMP threads (libgomp) spin up to 300,000 times between the many short parallel
# regions of a step before they sleep; two runs side by side then wait for each other's
# spinning threads (a damBreak to 0.3 s with 2 threads: 9.8 s alone, 82 s each with two at
# once with OMP_WAIT_POLICY=ACTIVE; at libgomp's default 28 s here, 132 s in issue 15). A
# short spin keeps most of the speed of a run alone and shares the cores: with
# GOMP_SPINCOUNT=3000, 10.7 to 13.5 s alone and 22 to 24 s each with two (no spin,
# OMP_WAIT_POLICY=PASSIVE: 16.6 s either way). It must be set before numba loads its OpenMP
# layer (at the first parallel kernel), hence here; a user's own OMP_WAIT_POLICY or
# GOMP_SPINCOUNT is kept.
if "OMP_WAIT_POLICY" not in os.environ and "GOMP_SPINCOUNT" not in os.environ:
    os.environ["GOMP_SPINCOUNT"] = "3000"

# The one dense solve of a step, the immersed bodies' marker system (np.linalg.solve, tens to
# hundreds of unknowns), gives results that change from run to run at round-off when
# OpenBLAS splits it over threads (the plateWave tutorial to 0.1 s with 2 threads: two runs
# differed by 1e-16 m in position, 2e-14 m/s in velocity; with one BLAS thread they are
# bitwise equal). A run must repeat itself exactly (a restart, the serial and decomposed runs
# compared), and a matrix that small gains nothing from threads: one, unless the user says.
# Like the above, it must be set before numpy loads OpenBLAS, hence here.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
