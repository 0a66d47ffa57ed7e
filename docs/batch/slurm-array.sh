#!/usr/bin/env bash
# Slurm job array recipe: one array task per manifest job.
#   sbatch --array=0-$(( $(talkinghead batch jobs.jsonl --dry-run | wc -l) - 1 )) \
#          docs/batch/slurm-array.sh jobs.jsonl
# Each task runs job SLURM_ARRAY_TASK_ID; a requeued or resubmitted task skips a finished job.
# Exit 2 (bad input) is final: do not requeue those tasks; exit 3 (environment) may be retried
# (e.g. sbatch --requeue, or resubmit the failed indices from sacct).
#SBATCH --job-name=talkinghead
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=00:30:00
set -euo pipefail
manifest=$1
: "${SLURM_ARRAY_TASK_ID:?run as a job array (sbatch --array=0-N)}"
exec "${TALKINGHEAD:-talkinghead}" batch "$manifest" --index "$SLURM_ARRAY_TASK_ID"
