#!/bin/bash
# An example SLURM batch script for a parallel run of this case, submitted from the case
# folder (sbatch damBreak.sbatch). UNTESTED on a cluster (there is none here; the same
# sequence on one machine is Allrun-parallel). Install mpi4py against the cluster's MPI
# (README).
#SBATCH --job-name=damBreak
#SBATCH --ntasks=4
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=log.slurm-%j
set -e
cd "$SLURM_SUBMIT_DIR"
# module load openmpi                     # the cluster's MPI module, if it has one
export NUMBA_NUM_THREADS="$SLURM_CPUS_PER_TASK"
sed -i "s/^numberOfSubdomains .*;/numberOfSubdomains  $SLURM_NTASKS;/" system/decomposeParDict
josephineParticles -case . > log.josephineParticles
josephineDecompose -case . -force > log.josephineDecompose
srun josephineSolver -case . -parallel > log.josephineSolver
josephineReconstruct -case . > log.josephineReconstruct
