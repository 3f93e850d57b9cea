#!/bin/bash
# Robust tuning on a cluster with Slurm and Open MPI (docs/cluster.md).
#
#   sbatch tuning/tune-cluster.slurm tuning/pd-smcv-robust.yaml
#
# Rank 0 runs the optimizer; each cost evaluation's scenario × sample
# simulations are spread over all ranks (job j on rank j mod N), each rank
# using --cpus-per-task threads. The result is bit-identical to a
# single-process run. If the job dies (time limit, node failure, scancel),
# submit it again: --resume replays every evaluation already in the history
# and continues where it stopped.
#SBATCH --job-name=formtune-tune
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=8          # MPI ranks per node
#SBATCH --cpus-per-task=4            # threads per rank (optimizer.threads)
#SBATCH --time=04:00:00
#SBATCH --output=formtune-tune-%j.out
#SBATCH --requeue                    # a preempted job starts again and resumes
set -euo pipefail
TUNING=${1:?usage: sbatch tune-cluster.slurm TUNING.yaml}
HISTORY=${HISTORY:-${TUNING%.yaml}.history.csv}
FORMTUNE=${FORMTUNE:-build/formtune}
# A requeued job resumes its history; an empty one (nothing to resume) is replaced.
RESUME=()
if [ -s "$HISTORY" ]; then
  RESUME=(--resume "$HISTORY")
elif [ -e "$HISTORY" ]; then
  RESUME=(--overwrite)
fi
# Ranks that wait for work should not spin on a core another rank's threads need.
export OMPI_MCA_mpi_yield_when_idle=1
srun --cpu-bind=cores "$FORMTUNE" tune "$TUNING" --threads "$SLURM_CPUS_PER_TASK" \
  --history "$HISTORY" "${RESUME[@]}" --json > "${TUNING%.yaml}.result-$SLURM_JOB_ID.json"
# Without srun's PMI support use instead:
#   mpirun -n "$SLURM_NTASKS" --map-by "ppr:$SLURM_NTASKS_PER_NODE:node:PE=$SLURM_CPUS_PER_TASK" \
#     "$FORMTUNE" tune "$TUNING" --threads "$SLURM_CPUS_PER_TASK" --history "$HISTORY" "${RESUME[@]}"
