#!/usr/bin/env bash
# Submits a lavaflow ensemble to Slurm: a job array of CHUNKS tasks
# (tools/slurm/ensemble.sbatch, one chunk of the members each), then a merge
# job (lavaflow ensemble --merge DIR) that runs once every task has ended,
# whether or not each succeeded, and builds the maps from the members that
# are complete. Prints the two job ids, "ARRAY_ID MERGE_ID", on stdout.
#
#   tools/slurm/submit.sh [OPTIONS] SCENE.ini DIR [ENSEMBLE OPTIONS]...
#     --chunks C      array tasks (default 10)
#     --parallel P    at most P tasks at once (sbatch --array=...%P; default no limit)
#     --tasks LIST    submit only these tasks, e.g. 2 or 1,3 (a re-run of tasks that
#                     died; their complete members are skipped), with the same C
#     --sbatch ARG    one more sbatch option for both jobs (repeatable), e.g.
#                     --sbatch=--partition=gpu --sbatch=--gres=gpu:1
#
# The task logs go to DIR/slurm/task-ARRAYID_K.out, the merge's to
# DIR/slurm/merge-ID.out. LAVAFLOW names the lavaflow executable (default:
# lavaflow on PATH); it and the rest of the environment reach the jobs
# (sbatch --export=ALL).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
chunks=10 parallel="" tasks="" extra=()
while [ $# -gt 0 ]; do
    case $1 in
    --chunks) chunks=$2; shift 2 ;;
    --chunks=*) chunks=${1#*=}; shift ;;
    --parallel) parallel=$2; shift 2 ;;
    --parallel=*) parallel=${1#*=}; shift ;;
    --tasks) tasks=$2; shift 2 ;;
    --tasks=*) tasks=${1#*=}; shift ;;
    --sbatch) extra+=("$2"); shift 2 ;;
    --sbatch=*) extra+=("${1#*=}"); shift ;;
    -h | --help) sed -n '2,/^set /p' "$0" | sed -e '$d' -e 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "submit.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) break ;;
    esac
done
if [ $# -lt 2 ]; then
    echo "submit.sh: needs SCENE.ini and DIR (see --help)" >&2
    exit 2
fi
case $chunks in '' | *[!0-9]* | 0) echo "submit.sh: --chunks needs a whole number > 0, not '$chunks'" >&2; exit 2 ;; esac
scene=$1 dir=$2
shift 2
lavaflow=${LAVAFLOW:-lavaflow}
mkdir -p "$dir/slurm"
array=${tasks:-0-$((chunks - 1))}${parallel:+%$parallel}
array_id=$(sbatch --parsable "${extra[@]}" --array="$array" --output="$dir/slurm/task-%A_%a.out" \
    "$here/ensemble.sbatch" "$chunks" "$scene" "$dir" "$@")
array_id=${array_id%%;*}
merge_id=$(sbatch --parsable "${extra[@]}" --job-name=lavaflow-merge --dependency="afterany:$array_id" \
    --output="$dir/slurm/merge-%j.out" --wrap="$(printf '%q ' "$lavaflow" ensemble --merge "$dir")")
merge_id=${merge_id%%;*}
echo "$array_id $merge_id"
