#!/usr/bin/env bash
# One shard of a foldbench data set, as one task of a Slurm job array. Submit the array and the
# merge after it with deploy/slurm/submit.sh; by hand:
#   jid=$(sbatch --parsable --array=0-7 deploy/slurm/generate.sbatch SCENARIO.toml OUT)
#   sbatch --dependency=afterok:$jid deploy/slurm/merge.sbatch OUT
# Every task writes the samples whose index is its task id modulo the array's task count into
# OUT (a shared file system), and its own coco.shard-I-of-N.json; merge joins those.
#SBATCH --job-name=foldbench-generate
#SBATCH --cpus-per-task=4
#SBATCH --mem=8G
#SBATCH --time=02:00:00
#SBATCH --output=foldbench-generate-%A_%a.out
set -euo pipefail
scenario=${1:?usage: generate.sbatch SCENARIO.toml OUT}
out=${2:?usage: generate.sbatch SCENARIO.toml OUT}
foldbench=${FOLDBENCH:-foldbench}
"$foldbench" generate "$scenario" --out "$out" \
    --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" \
    --threads "${SLURM_CPUS_PER_TASK:-1}"
