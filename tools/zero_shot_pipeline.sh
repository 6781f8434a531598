#!/bin/bash
# zero_shot_pipeline.sh: the paper's experiment on one fold, with the engine's own verbs.
# For every task of FOLD it generates demos from the task's sentence (the planner shown only
# the other fold's examples), labels them with a dynamics labeler, trains one policy on all of
# them, and evaluates it on FOLD, whose tasks no expert demonstrated.
#
#   tools/zero_shot_pipeline.sh --fold fold2 --out runs/zero-shot-fold2 \
#       [--labeler oracle | --idm-checkpoint runs/train-<time>/checkpoint] \
#       [--policy policy-lcbc] [--demos 20] [--size 64] [--train-seconds 1500] [--episodes 10]
#
# --labeler oracle labels with the actions the generator executed (labeler-oracle: an ORACLE
# ablation, marked so in every dataset's provenance); --idm-checkpoint labels with a trained
# labeler-idm. Each stage's run directory is under --out; the last lines are eval's table.
set -euo pipefail

here="$(cd "$(dirname "$0")/.." && pwd)"
demogen="$here/build/bin/demogen"
fold="" out="" labeler="" idm="" policy="policy-lcbc" demos=20 size=64 seconds=1500 episodes=10
while [ $# -gt 0 ]; do
  case "$1" in
    --fold) fold="$2" ;;
    --out) out="$2" ;;
    --labeler) labeler="$2" ;;
    --idm-checkpoint) idm="$2" ;;
    --policy) policy="$2" ;;
    --demos) demos="$2" ;;
    --size) size="$2" ;;
    --train-seconds) seconds="$2" ;;
    --episodes) episodes="$2" ;;
    *) echo "zero_shot_pipeline.sh: unknown option $1 (see the comment at the top of $0)" >&2; exit 2 ;;
  esac
  shift 2
done
if [ -z "$fold" ] || [ -z "$out" ]; then echo "zero_shot_pipeline.sh: give --fold and --out" >&2; exit 2; fi
if [ "$labeler" != "oracle" ] && [ -z "$idm" ]; then
  echo "zero_shot_pipeline.sh: give --labeler oracle (ablation) or --idm-checkpoint CHECKPOINT" >&2; exit 2
fi
if [ ! -x "$demogen" ]; then echo "zero_shot_pipeline.sh: $demogen is not built (run tools/setup)" >&2; exit 2; fi
export OPENBLAS_NUM_THREADS=1

# the fold's tasks (configs/tasks/sets.toml) and each one's instruction (configs/tasks/<task>.toml)
tasks=$(sed -n "/^$fold = \[/,/\]/p" "$here/configs/tasks/sets.toml" | grep -o '"[a-z-]*"' | tr -d '"')
if [ -z "$tasks" ]; then echo "zero_shot_pipeline.sh: no set '$fold' in configs/tasks/sets.toml" >&2; exit 2; fi
mkdir -p "$out"

generator_flags=()
label_flags=()
if [ "$labeler" = "oracle" ]; then
  generator_flags=(--set video_generator.config.record_oracle_actions=true)
  # labeler-oracle needs a "trained" checkpoint (it records which datasets it saw); any expert
  # dataset with video does
  if [ ! -f "$out/oracle/checkpoint" ]; then
    "$demogen" collect --tasks reach --episodes 1 --width "$size" --height "$size" --set collect.videos=false \
      --out "$out/oracle-data" > "$out/oracle-data.log" 2>&1
    "$demogen" train --labeler labeler-oracle --datasets "$out/oracle-data/datasets" --out "$out/oracle" \
      > "$out/oracle.log" 2>&1
  fi
  label_flags=(--labeler labeler-oracle --oracle --missing-states placeholder --checkpoint "$out/oracle/checkpoint")
else
  label_flags=(--labeler labeler-idm --checkpoint "$idm")
fi

datasets=()
for task in $tasks; do
  sentence=$(sed -n 's/^instruction = "\(.*\)"$/\1/p' "$here/configs/tasks/$task.toml")
  if [ ! -f "$out/label-$task/dataset.hdf5" ]; then
    "$demogen" generate "$sentence" --n "$demos" --width "$size" --height "$size" ${generator_flags[@]+"${generator_flags[@]}"} \
      --out "$out/generate-$task" > "$out/generate-$task.log" 2>&1
    "$demogen" label "${label_flags[@]}" --frames "$out/generate-$task/frames.hdf5" --out "$out/label-$task" \
      > "$out/label-$task.log" 2>&1
  fi
  echo "$task: \"$sentence\": $(tail -n 3 "$out/label-$task.log" | head -n 1)"
  datasets+=("$out/label-$task/dataset.hdf5")
done

list=$(IFS=,; echo "${datasets[*]}")
images=()
if [ "$policy" != "policy-bc" ]; then images=(--set eval.images=true --set eval.width="$size" --set eval.height="$size"); fi
"$demogen" train --policy "$policy" --datasets "$list" --time-limit "$seconds" --set policy_learner.config.patience=4 \
  --out "$out/train" > "$out/train.log" 2>&1
tail -n 3 "$out/train.log" | head -n 1
"$demogen" eval --policy "$policy" --checkpoint "$out/train/checkpoint" --tasks "$fold" --episodes "$episodes" \
  --videos 1 ${images[@]+"${images[@]}"} --out "$out/eval" > "$out/eval.log" 2>&1
sed -n '5,14p' "$out/eval/results.md"
tail -n 3 "$out/eval.log" | head -n 1
