#!/usr/bin/env bash
#SBATCH --job-name=pile-eval
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
# A sharded `pile eval` on Slurm: a job array with one task per shard, then `pile eval merge`
# as a job that starts when every task has succeeded (--dependency=afterok).
#
# Submit, from the directory the paths in the arguments are relative to:
#
#   scripts/slurm/eval.sbatch submit N OUT [pile eval arguments, without --out, --shard, --jobs]
#
# e.g.  scripts/slurm/eval.sbatch submit 8 out/eval --strategies strategies/*.pile \
#           --scenes scenes/fig8?.toml --seeds 1..10
#
# It runs these two sbatch commands and prints the job ids (array, then merge):
#
#   sbatch --array=1-N eval.sbatch shard N OUT ARGS...  task K: pile eval ARGS --shard K/N
#                                                       --jobs $SLURM_CPUS_PER_TASK --out OUT/shards/K
#   sbatch --dependency=afterok:ARRAY eval.sbatch merge N OUT
#                                                       pile eval merge OUT/shards/1..N --out OUT
#
# OUT then holds the report of one unsharded run (table2.md, results.json, results.csv, the
# figures, traces/, arrangements/), plus shards/ and the jobs' logs in logs/. A shard that
# fails (for instance because an episode failed) fails its task, and the merge is cancelled
# (--kill-on-invalid-dep=yes); `pile eval merge` can then be run by hand.
#
# Environment: PILE, the pile binary (default: `pile` on PATH, else target/release/pile below
# the submit directory); PILE_SBATCH_OPTS, more sbatch options for both jobs, split on spaces
# (e.g. "--partition=batch --time=2:00:00 --cpus-per-task=4"); sbatch's own SBATCH_* variables.
set -euo pipefail

usage() {
    echo "usage: $0 submit N OUT [pile eval arguments]" >&2
    exit 2
}

shard_count() {
    [[ $1 =~ ^[1-9][0-9]*$ ]] || { echo "$0: N must be a positive number of shards, not '$1'" >&2; exit 2; }
}

submit() {
    (($# >= 2)) || usage
    local n=$1 out=$2
    shift 2
    shard_count "$n"
    local a
    for a in "$@"; do
        case $a in
            --out | --out=* | --shard | --shard=* | --jobs | --jobs=*)
                echo "$0: leave ${a%%=*} out: the script sets it for each shard" >&2
                exit 2
                ;;
        esac
    done
    local pile=${PILE:-}
    if [[ -z $pile ]]; then
        pile=$(command -v pile || echo "$PWD/target/release/pile")
    fi
    [[ -x $pile ]] || { echo "$0: no pile binary at $pile (cargo build --release, or set PILE)" >&2; exit 1; }
    pile=$(realpath "$pile")
    local script
    script=$(realpath "${BASH_SOURCE[0]}")
    mkdir -p "$out/logs" "$out/shards"
    # shellcheck disable=SC2086 # PILE_SBATCH_OPTS is a list of options
    local array merge
    array=$(sbatch --parsable ${PILE_SBATCH_OPTS:-} --export=ALL,PILE="$pile" \
        --array="1-$n" --output="$out/logs/shard-%a.out" \
        "$script" shard "$n" "$out" "$@")
    array=${array%%;*}
    # shellcheck disable=SC2086
    merge=$(sbatch --parsable ${PILE_SBATCH_OPTS:-} --export=ALL,PILE="$pile" \
        --job-name=pile-eval-merge --dependency="afterok:$array" --kill-on-invalid-dep=yes \
        --output="$out/logs/merge.out" \
        "$script" merge "$n" "$out")
    merge=${merge%%;*}
    echo "$array $merge"
}

shard() {
    (($# >= 2)) || usage
    local n=$1 out=$2
    shift 2
    shard_count "$n"
    local k=${SLURM_ARRAY_TASK_ID:?shard runs as a task of a job array (sbatch --array=1-N)}
    echo "pile eval shard $k/$n on $(hostname -s), job ${SLURM_JOB_ID:-?}"
    exec "${PILE:?}" eval "$@" --shard "$k/$n" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
        --out "$out/shards/$k"
}

merge() {
    (($# == 2)) || usage
    local n=$1 out=$2
    shard_count "$n"
    local dirs=()
    for ((k = 1; k <= n; k++)); do dirs+=("$out/shards/$k"); done
    echo "pile eval merge of $n shards on $(hostname -s), job ${SLURM_JOB_ID:-?}"
    exec "${PILE:?}" eval merge "${dirs[@]}" --out "$out"
}

case ${1:-} in
    submit | shard | merge)
        mode=$1
        shift
        "$mode" "$@"
        ;;
    *) usage ;;
esac
