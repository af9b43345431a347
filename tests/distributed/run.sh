#!/usr/bin/env bash
# The documented sharded workflow (docs/distributed.md), run for real on this machine, twice:
# the Slurm job array (`sbatch --array=0-3` of the page's script on a one-node Slurm on
# loopback) and GNU parallel (the page's two lines). Each ends in `study merge` and `compare` on the merged
# directory, and its merged summary must be byte-identical to an unsharded study's.
#
# The blocks are taken from docs/distributed.md as they stand; the one change the test makes to
# them is to add `--budget $BUDGET --ignore-load` to the `polebench study --mode …` command (a
# small budget, and no load guard on a shared CI machine), and `polebench` is this build's.
#
# Usage: tests/distributed/run.sh [all|parallel|slurm]   (default all; needs a release build)
#   POLEBENCH_BIN     the binary (default target/release/polebench)
#   BUDGET            environment steps per run (default 1024: one batch)
# Exit 0 when every part that ran passed; a part that cannot run here (not root, packages
# missing) is skipped with the reason printed. If the Slurm daemons do not come up, the page's
# script still runs, through bash with the array variables set, and the failure is printed.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
what=${1:-all}
bin=${POLEBENCH_BIN:-$repo/target/release/polebench}
budget=${BUDGET:-1024}
[ -x "$bin" ] || { echo "no binary at $bin (cargo build --release first)" >&2; exit 1; }
work=$(mktemp -d /tmp/polebench-distributed.XXXXXX)
mkdir -p "$work/bin"
ln -s "$bin" "$work/bin/polebench"
export PATH="$work/bin:$PATH"
status=0

now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f s", b - a }'; }

# The first ```sh block after the line of docs/distributed.md matching $1.
readme_block() {
    awk -v start="$1" '
        index($0, start) { found = 1; next }
        found && /^```sh/ { inside = 1; next }
        inside && /^```/ { exit }
        inside { print }' "$repo/docs/distributed.md"
}

# The test's one change to a documented block (see the header).
with_test_flags() {
    sed "s|polebench study --mode|polebench study --budget $budget --ignore-load --mode|"
}

# `study merge` output in $1/runs/study, the reference in $work/reference: summaries identical,
# and compare runs on the merged directory.
check_merged() {
    local dir=$1 label=$2 t
    for f in summary.json summary.md; do
        if ! cmp -s "$work/reference/study/discrete/$f" "$dir/runs/study/discrete/$f"; then
            echo "FAIL $label: merged $f differs from the unsharded study's" >&2
            diff <(head -c 2000 "$work/reference/study/discrete/$f") <(head -c 2000 "$dir/runs/study/discrete/$f") | head -20 >&2 || true
            return 1
        fi
    done
    echo "  $label: merged summary.json and summary.md byte-identical to the unsharded study's"
    t=$(now)
    (cd "$dir" && polebench compare > compare.out 2> compare.err) || {
        echo "FAIL $label: compare on the merged directory: $(tail -1 "$dir/compare.err")" >&2
        return 1
    }
    echo "  $label: compare on the merged directory: $(grep -c . "$dir/runs/compare.md") lines in runs/compare.md ($(since "$t"))"
}

reference() {
    local t
    t=$(now)
    polebench study --mode all --jobs 2 --budget "$budget" --ignore-load --out "$work/reference/study" \
        > "$work/reference.out" 2> "$work/reference.err"
    echo "reference: unsharded study --mode all --budget $budget ($(since "$t"))"
}

part_parallel() {
    if ! command -v parallel > /dev/null; then
        echo "SKIP parallel: GNU parallel is not installed (apt-get install parallel)"
        return 0
    fi
    local dir=$work/parallel t
    mkdir -p "$dir"
    readme_block "With GNU parallel" | with_test_flags > "$dir/workflow.sh"
    echo "parallel: the documented block, as run:"
    sed 's/^/    /' "$dir/workflow.sh"
    t=$(now)
    (cd "$dir" && bash -euo pipefail workflow.sh > workflow.out 2> workflow.err) || {
        echo "FAIL parallel: $(tail -3 "$dir/workflow.err")" >&2
        return 1
    }
    echo "  parallel: 4 shards and the merge ($(since "$t"))"
    check_merged "$dir" parallel
}

# The documented Slurm script through bash, one task after another, with the variables Slurm sets.
slurm_by_hand() {
    local dir=$1 i
    for i in 0 1 2 3; do
        (cd "$dir" && SLURM_ARRAY_TASK_ID=$i SLURM_ARRAY_TASK_COUNT=4 bash shard.sh > "shard$i.out" 2> "shard$i.err")
    done
}

stop_started() {
    local state=$1 name pid
    [ -f "$state/started" ] || return 0
    while read -r name pid; do
        if kill "$pid" 2> /dev/null; then
            echo "  stopped $name (pid $pid)"
        fi
    done < <(tac "$state/started")
    rm -f "$state/started" # stopped once; a PID is never signalled again (it may be reused)
}

part_slurm() {
    local dir=$work/slurm state=$work/slurm-state t
    if [ "$(id -u)" -ne 0 ]; then
        echo "SKIP slurm: needs root (to start munged, slurmctld and slurmd)"
        return 0
    fi
    if ! command -v sbatch > /dev/null || ! command -v munged > /dev/null; then
        echo "SKIP slurm: slurm-wlm and munge are not installed (apt-get install slurm-wlm munge)"
        return 0
    fi
    mkdir -p "$dir/logs"
    readme_block "A Slurm job array" | with_test_flags > "$dir/shard.sh"
    echo "slurm: the documented script, as submitted:"
    sed 's/^/    /' "$dir/shard.sh"
    t=$(now)
    if "$here/slurm_start.sh" "$state" > "$work/slurm-start.out" 2>&1; then
        echo "  slurm: munge, slurmctld and slurmd up ($(since "$t"))"
        export SLURM_CONF=$state/slurm.conf
        t=$(now)
        local rc=0
        (cd "$dir" && timeout 1800 sbatch --wait --array=0-3 --output="$dir/logs/%A_%a.out" shard.sh \
            > sbatch.out 2> sbatch.err) || rc=$?
        stop_started "$state"
        if [ "$rc" -ne 0 ]; then
            echo "FAIL slurm: sbatch --wait exited $rc: $(tail -2 "$dir/sbatch.err") $(tail -2 "$dir"/logs/*.out 2> /dev/null)" >&2
            return 1
        fi
        echo "  slurm: $(cat "$dir/sbatch.out"); the array of 4 finished ($(since "$t"))"
    else
        echo "NOTE slurm: the daemons did not come up: $(tail -3 "$work/slurm-start.out" | tr '\n' ' ')"
        for f in "$state"/log/*.log; do [ -f "$f" ] && echo "    $(basename "$f"): $(tail -2 "$f" | tr '\n' ' ')"; done
        stop_started "$state"
        echo "  slurm: running the documented script through bash with SLURM_ARRAY_TASK_ID=0..3, SLURM_ARRAY_TASK_COUNT=4"
        t=$(now)
        slurm_by_hand "$dir" || { echo "FAIL slurm (by hand): $(tail -2 "$dir"/shard*.err)" >&2; return 1; }
        echo "  slurm (by hand): 4 tasks ($(since "$t"))"
    fi
    t=$(now)
    (cd "$dir" && polebench study merge shards/* --out runs/study > merge.out 2> merge.err) || {
        echo "FAIL slurm: merge: $(tail -1 "$dir/merge.err")" >&2
        return 1
    }
    echo "  slurm: $(head -1 "$dir/merge.out") ($(since "$t"))"
    check_merged "$dir" slurm
}

# Whatever happens, the daemons this script started are stopped.
trap 'stop_started "$work/slurm-state"' EXIT
t0=$(now)
reference
case $what in
    parallel) part_parallel || status=1 ;;
    slurm) part_slurm || status=1 ;;
    all)
        part_slurm || status=1
        part_parallel || status=1
        ;;
    *) echo "usage: $0 [all|parallel|slurm]" >&2; exit 2 ;;
esac
echo "distributed ($what): $( [ $status -eq 0 ] && echo passed || echo FAILED ) in $(since "$t0"); work in $work"
if [ $status -eq 0 ]; then rm -rf "$work"; fi
exit $status
