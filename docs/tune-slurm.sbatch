#!/bin/bash
# One `ssdo tune` sweep spread over 8 GPUs with a Slurm job array:  sbatch docs/tune-slurm.sbatch
#
# Slurm gives each task SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT and SLURM_ARRAY_TASK_MIN;
# ssdo reads them and measures only that task's share of the candidates. Each task writes its
# own cache (a task that is requeued resumes from it); join them when the array is done:
#
#   ssdo tune merge results/shard-*.jsonl --out merged.jsonl
#   ssdo tune --cache merged.jsonl <the same sweep arguments> --report report/
#
#SBATCH --job-name=ssdo-tune
#SBATCH --array=0-7
#SBATCH --gres=gpu:1
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --requeue
#SBATCH --output=results/slurm-%A_%a.log

set -eu
mkdir -p results
ssdo tune --scene train --method all --strategy exhaustive --size 1920x1080 \
  --cache "results/shard-${SLURM_ARRAY_TASK_ID}.jsonl" \
  --json "results/shard-${SLURM_ARRAY_TASK_ID}.json"
