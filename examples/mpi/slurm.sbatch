#!/bin/bash
# One forcescape run over several nodes (docs/scaling.md). Submit from the folder that holds
# the run description:   sbatch slurm.sbatch analysis.toml
# The cluster's forcescape must be the MPI build (cmake -DFORCESCAPE_MPI=ON, against the
# cluster's OpenMPI and parallel HDF5), on a file system every node sees (the frames, the
# journals and the store are read and written by every rank).
#SBATCH --job-name=forcescape
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1          # one rank per node ...
#SBATCH --cpus-per-task=32           # ... and its worker threads on the node's cores
#SBATCH --time=12:00:00
#SBATCH --output=forcescape-%j.log
#SBATCH --open-mode=append           # a requeued job appends to the same log
#SBATCH --requeue                    # a node failure requeues: the same command resumes
set -euo pipefail
DESC="${1:?usage: sbatch slurm.sbatch analysis.toml}"
# Parallel HDF5 over a parallel file system: collective buffering on (ROMIO hints); on
# Lustre also stripe the store's folder, e.g. lfs setstripe -c 4 "$(dirname store)".
export ROMIO_HINTS="${ROMIO_HINTS:-}"
# HDF5's file locking is unreliable on some network file systems; the run takes its own
# lock (STORE.lock) on rank 0.
export HDF5_USE_FILE_LOCKING=FALSE
# The same command after a stop (time limit, a node lost, scancel) resumes from the
# journals: keep --ntasks the same (a resume with another rank count is refused).
srun --cpu-bind=cores forcescape run "$DESC" --threads "${SLURM_CPUS_PER_TASK}"
