#!/usr/bin/env bash
# One task of a lavaflow ensemble's Slurm job array: chunk SLURM_ARRAY_TASK_ID
# of CHUNKS (lavaflow ensemble --chunk), its members' rasters into
# DIR/members/. Members already complete in DIR are skipped, so a task that
# died, or was requeued, is run again and continues where it stopped.
#
#   sbatch --array=0-$((CHUNKS - 1)) tools/slurm/ensemble.sbatch CHUNKS SCENE.ini DIR [ENSEMBLE OPTIONS]...
#
# ENSEMBLE OPTIONS go to lavaflow ensemble (--members, --seed, --set, --jobs,
# --quiet); every task must get the same ones. LAVAFLOW names the executable
# (default: lavaflow on PATH). tools/slurm/submit.sh submits the array and the
# merge job that follows it.
#SBATCH --job-name=lavaflow-ensemble
#SBATCH --cpus-per-task=1
#SBATCH --requeue
set -euo pipefail
if [ $# -lt 3 ]; then
    echo "usage: sbatch --array=0-(CHUNKS-1) ensemble.sbatch CHUNKS SCENE.ini DIR [ENSEMBLE OPTIONS]..." >&2
    exit 2
fi
chunks=$1 scene=$2 dir=$3
shift 3
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
    echo "ensemble.sbatch: not an array task (submit it with sbatch --array=0-$((chunks - 1)))" >&2
    exit 2
fi
exec "${LAVAFLOW:-lavaflow}" ensemble "$scene" --out "$dir" --chunk "$SLURM_ARRAY_TASK_ID/$chunks" "$@"
