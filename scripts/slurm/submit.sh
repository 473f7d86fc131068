#!/usr/bin/env bash
# Run a stormlife study on a Slurm cluster: for a physics study (one with a [bridge]) a library
# job first, then one job-array task per shard, then a merge job.
#
#   scripts/slurm/submit.sh STUDY.toml --tasks N --out DIR [options] [-- SBATCH_OPTION...]
#
#   --tasks N            number of shards = array tasks 0..N-1 (at most the run's blocks of 2048
#                        realisations; the preflight says so)
#   --out DIR            results folder on a file system every node sees. Task K writes its blocks
#                        to DIR/shards/K, the merge writes DIR/*.parquet; logs go to DIR/logs and
#                        the generated job scripts to DIR/slurm
#   --realisations R     override the study's number of realisations
#   --seed S             override the study's seed
#   --cpus-per-task C    threads per task (default 1; passed to sbatch and to stormlife --threads)
#   --max-running M      run at most M tasks at once (sbatch --array=...%M)
#   --only STAGE         submit one stage: `library` (the library job alone), `array` (every
#                        task, no merge; finished shards are no-ops) or `merge` (the merge alone)
#   --only LIST          submit only these tasks (Slurm array syntax: 2 | 2,5 | 0-3) and a merge
#                        after them: the repair of failed tasks, their finished blocks are kept
#   --library-cpus C     cores of the library job (default: a whole node, sbatch --exclusive)
#   --stormlife PATH     the stormlife binary, visible on every node (default: $STORMLIFE, else
#                        ${CARGO_TARGET_DIR:-target}/release/stormlife of this repository, else
#                        `stormlife` on PATH)
#   -- ...               further sbatch options for both jobs (--partition, --account, --time, --mem)
#
# Each task runs `stormlife run STUDY --shards N --resume --out DIR/shards/$SLURM_ARRAY_TASK_ID`:
# the shard index comes from SLURM_ARRAY_TASK_ID, and --resume makes a task idempotent (a
# requeued or resubmitted task keeps its finished blocks; a finished shard is a no-op). The merge
# job (`--dependency=afterok`, cancelled if a task fails) runs `stormlife merge` over the shard
# folders; the merged files are byte-identical to a single-process run of the same study from
# the same directory (the study path is part of the results' metadata, so give it the same way).
# The job ids are also written to DIR/slurm/jobs.env (LIBRARY_JOB=..., ARRAY_JOB=..., MERGE_JOB=...).
#
# Physics studies (issue #20): the everyday damage library is the same for every shard, so one
# library job (`stormlife run STUDY --library-only`, all cores of a node) writes it to
# DIR/library-cache (with the deck panel's influence surfaces of a study with local deck details),
# and the array waits for it (--dependency=afterok). Each task reads it with
# --library-read-only: it never simulates or writes a library nor solves the deck panel, and a
# task that finds no library fails at once naming the cache file. A measured-spectrum study has no library and no library job.
set -euo pipefail

die() { echo "submit.sh: $*" >&2; exit 2; }
need() { if [ $# -lt 2 ] || [ -z "$2" ]; then die "$1 needs a value (see --help)"; fi; }
usage() { sed -n '2,/^#   -- /p' "$0" | sed 's/^# \{0,1\}//'; exit "$1"; }

here=$(cd "$(dirname "$0")/../.." && pwd)
study="" tasks="" out="" realisations="" seed="" cpus=1 max_running="" only="" bin="${STORMLIFE:-}"
library_cpus=""
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --tasks) need "$@"; tasks=$2; shift 2 ;;
    --out) need "$@"; out=$2; shift 2 ;;
    --realisations) need "$@"; realisations=$2; shift 2 ;;
    --seed) need "$@"; seed=$2; shift 2 ;;
    --cpus-per-task) need "$@"; cpus=$2; shift 2 ;;
    --max-running) need "$@"; max_running=$2; shift 2 ;;
    --only) need "$@"; only=$2; shift 2 ;;
    --library-cpus) need "$@"; library_cpus=$2; shift 2 ;;
    --stormlife) need "$@"; bin=$2; shift 2 ;;
    -h | --help) usage 0 ;;
    --) shift; extra=("$@"); break ;;
    -*) die "unknown option $1 (see --help)" ;;
    *) [ -z "$study" ] || die "one study file, got $study and $1"; study=$1; shift ;;
  esac
done
[ -n "$study" ] || { echo "submit.sh: give a study file" >&2; usage 2 >&2; }
[ -f "$study" ] || die "study file $study not found"
[[ "$tasks" =~ ^[1-9][0-9]*$ ]] || die "--tasks N: give a positive number of tasks"
[ -n "$out" ] || die "--out DIR: give a results folder every node can see"
[[ "$cpus" =~ ^[1-9][0-9]*$ ]] || die "--cpus-per-task C: give a positive number"
[ -z "$max_running" ] || [[ "$max_running" =~ ^[1-9][0-9]*$ ]] || die "--max-running M: give a positive number"
[ -z "$library_cpus" ] || [[ "$library_cpus" =~ ^[1-9][0-9]*$ ]] || die "--library-cpus C: give a positive number"
stage=all
case "$only" in
  library | array | merge) stage=$only; only="" ;;
  "") ;;
  *) stage=tasks ;;
esac
if [ -n "$only" ]; then
  IFS=, read -ra parts <<<"$only"
  for p in "${parts[@]}"; do
    [[ "$p" =~ ^([0-9]+)(-([0-9]+))?$ ]] || die "--only $only: task ids like 2 or 2,5 or 0-3"
    lo=$((10#${BASH_REMATCH[1]})) hi=$((10#${BASH_REMATCH[3]:-${BASH_REMATCH[1]}}))
    [ "$lo" -le "$hi" ] || die "--only $only: the range $p runs backwards"
    [ "$hi" -lt "$tasks" ] || die "--only $only: the tasks of --tasks $tasks are numbered 0 to $((tasks - 1))"
  done
fi
command -v sbatch >/dev/null || die "sbatch not found: run this on a Slurm login node"

if [ -z "$bin" ]; then
  if [ -x "${CARGO_TARGET_DIR:-$here/target}/release/stormlife" ]; then
    bin="${CARGO_TARGET_DIR:-$here/target}/release/stormlife"
  elif command -v stormlife >/dev/null; then
    bin=$(command -v stormlife)
  else
    die "no stormlife binary: build it (cargo build --release) or give --stormlife PATH"
  fi
fi
[ -x "$bin" ] || die "--stormlife $bin is not an executable"
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")

overrides=()
[ -z "$realisations" ] || overrides+=(--realisations "$realisations")
[ -z "$seed" ] || overrides+=(--seed "$seed")

# Preflight: the study resolves and splits into this many shards (exit 2 otherwise).
plan=$(env -u SLURM_ARRAY_TASK_ID -u JOB_COMPLETION_INDEX \
  "$bin" run "$study" --shards "$tasks" --dry-run "${overrides[@]}") || exit $?
name=$(printf '%s\n' "$plan" | head -1 | cut -d: -f1)
physics=""
if printf '%s\n' "$plan" | grep -q '^  library:'; then physics=1; fi
[ -n "$physics" ] || [ "$stage" != library ] || die "--only library: $study has no everyday damage library (a measured-spectrum study)"

mkdir -p "$out"/shards "$out"/logs "$out"/slurm
out=$(cd "$out" && pwd)
submit_dir=$(pwd)
q() { printf '%q' "$1"; }
run_cmd="$(q "$bin") run $(q "$study") --shards $tasks --resume --threads $cpus"
for o in "${overrides[@]}"; do run_cmd+=" $(q "$o")"; done
[ -z "$physics" ] || run_cmd+=" --library-cache $(q "$out")/library-cache --library-read-only"
run_cmd+=" --out $(q "$out")/shards/\"\$SLURM_ARRAY_TASK_ID\""

if [ -n "$physics" ]; then
  library_cmd="$(q "$bin") run $(q "$study") --library-only --library-cache $(q "$out")/library-cache"
  for o in "${overrides[@]}"; do library_cmd+=" $(q "$o")"; done
  if [ -n "$library_cpus" ]; then
    library_res="#SBATCH --cpus-per-task=$library_cpus"
    library_cmd+=" --threads $library_cpus"
  else
    library_res="#SBATCH --exclusive"
  fi
  cat > "$out/slurm/library.sh" <<EOF
#!/usr/bin/env bash
#SBATCH --job-name=stormlife-$name-library
#SBATCH --output=$out/logs/library-%j.out
$library_res
# The everyday damage library of $study (and its deck panel's influence surfaces), once for
# every task (generated by scripts/slurm/submit.sh); what is already in the cache is read, not
# simulated or solved again.
set -euo pipefail
cd $(q "$submit_dir")
exec $library_cmd
EOF
  chmod +x "$out/slurm/library.sh"
fi

cat > "$out/slurm/task.sh" <<EOF
#!/usr/bin/env bash
#SBATCH --job-name=stormlife-$name
#SBATCH --output=$out/logs/task-%A_%a.out
#SBATCH --cpus-per-task=$cpus
# One shard of $study (generated by scripts/slurm/submit.sh). Rerun task K alone with
#   sbatch --array=K $out/slurm/task.sh
set -euo pipefail
cd $(q "$submit_dir")
exec $run_cmd
EOF

cat > "$out/slurm/merge.sh" <<EOF
#!/usr/bin/env bash
#SBATCH --job-name=stormlife-$name-merge
#SBATCH --output=$out/logs/merge-%j.out
# Merge the $tasks shards of $study (generated by scripts/slurm/submit.sh). The merge names any
# missing or incomplete shard; rerun that task, then this script: sbatch $out/slurm/merge.sh
set -euo pipefail
inputs=()
for k in \$(seq 0 $((tasks - 1))); do
  [ -d $(q "$out")/shards/\$k ] && inputs+=($(q "$out")/shards/\$k)
done
if [ \${#inputs[@]} -eq 0 ]; then
  echo "merge: no shard folder in $out/shards: did every task fail? See $out/logs" >&2
  exit 2
fi
# --force: the folder also holds this workflow's logs/, shards/ and slurm/ (not stormlife's
# outputs); they are kept, and only stormlife's own result files are replaced.
exec $(q "$bin") merge "\${inputs[@]}" --out $(q "$out") --force
EOF
chmod +x "$out/slurm/task.sh" "$out/slurm/merge.sh"

array=${only:-0-$((tasks - 1))}${max_running:+%$max_running}
library_job="" array_job="" merge_job=""
if [ -n "$physics" ] && { [ "$stage" = all ] || [ "$stage" = library ]; }; then
  library_job=$(sbatch --parsable "${extra[@]}" "$out/slurm/library.sh" | cut -d';' -f1)
fi
if [ "$stage" = all ] || [ "$stage" = array ] || [ "$stage" = tasks ]; then
  after=()
  [ -z "$library_job" ] || after=(--dependency=afterok:"$library_job" --kill-on-invalid-dep=yes)
  array_job=$(sbatch --parsable --array="$array" "${after[@]}" "${extra[@]}" "$out/slurm/task.sh" | cut -d';' -f1)
fi
if [ "$stage" = all ] || [ "$stage" = tasks ] || [ "$stage" = merge ]; then
  after=()
  [ -z "$array_job" ] || after=(--dependency=afterok:"$array_job" --kill-on-invalid-dep=yes)
  merge_job=$(sbatch --parsable "${after[@]}" "${extra[@]}" "$out/slurm/merge.sh" | cut -d';' -f1)
fi
printf 'LIBRARY_JOB=%s\nARRAY_JOB=%s\nMERGE_JOB=%s\nTASKS=%s\nARRAY=%s\n' \
  "$library_job" "$array_job" "$merge_job" "$tasks" "$array" > "$out/slurm/jobs.env"

jobs=$(printf '%s\n' "$library_job" "$array_job" "$merge_job" | grep . | paste -sd, -)
printf '%s\n' "$plan" | head -1
[ -z "$library_job" ] || echo "submitted library job $library_job -> $out/library-cache"
[ -z "$array_job" ] || echo "submitted array job $array_job (tasks $array${library_job:+, after the library job}) -> $out/shards/<task>"
[ -z "$merge_job" ] || echo "submitted merge job $merge_job${array_job:+ (runs when every task has succeeded)} -> $out/*.parquet"
cat <<EOF
follow it:
  squeue -j $jobs
  tail -f $out/logs/*.out
  scontrol show job ${array_job:-$jobs}      # state and ExitCode of every job (array task)
if a job fails, the jobs after it are cancelled: fix the cause, then repair with
  $0 $study --tasks $tasks --out $out${realisations:+ --realisations $realisations}${seed:+ --seed $seed} --cpus-per-task $cpus --stormlife $bin --only <failed task ids | library | array | merge>
(finished shards and a finished library are kept; a new merge job waits for the rerun tasks)
EOF
