#!/usr/bin/env bash
# Generates a data set on a Slurm cluster: an array of SHARDS generate tasks, then a merge that
# runs once all of them succeeded.
#   deploy/slurm/submit.sh SCENARIO.toml OUT SHARDS
# FOLDBENCH (default: foldbench on the PATH) names the binary the tasks run.
set -euo pipefail
scenario=${1:?usage: submit.sh SCENARIO.toml OUT SHARDS}
out=${2:?usage: submit.sh SCENARIO.toml OUT SHARDS}
shards=${3:?usage: submit.sh SCENARIO.toml OUT SHARDS}
here=$(dirname "$0")
jid=$(sbatch --parsable --array="0-$((shards - 1))" "$here/generate.sbatch" "$scenario" "$out")
sbatch --dependency="afterok:${jid%%;*}" "$here/merge.sbatch" "$out"
