#!/bin/bash
# labeler_experiment.sh: the paper's experiment on one fold, once per labeler, with the engine's
# verbs. The labelers learn from the OTHER fold's expert demos (few-shot data) only; the fold's
# tasks are then planned from their sentences alone (the planner shown the other fold's
# examples), generated once, and the same videos are labelled by every labeler; one policy is
# trained on each labeller's demos and evaluated on the fold, whose tasks no expert demonstrated.
#
#   tools/labeler_experiment.sh --fold fold2 --out runs/labelers-fold2 \
#       [--labelers pose,idm,pose-oracle,oracle] [--experts 22] [--demos 20] [--episodes 20] [--first-seed 100]
#       [--eval-seed 2000000] [--label-seconds 1800] [--train-steps 10000]
#
# Labelers: pose (labeler-pose, learned), idm (labeler-idm with the README's best settings,
# learned), pose-oracle (labeler-pose-oracle: the true hand trajectory, an ORACLE ablation),
# oracle (labeler-oracle: the executed actions, an ORACLE ablation). The generator records the
# executed actions and the true hand for the ablations and for tools/label_table; no learned
# labeler reads them. Every stage's run directory is under --out and a finished stage is not
# run again; the last lines of each <labeler> block are eval's table. Every policy trains for
# the same number of optimiser steps (policy-lcbc's learning rate is constant and its data order
# seeded), so rows compare whatever else loads the machine.
set -euo pipefail

here="$(cd "$(dirname "$0")/.." && pwd)"
demogen="$here/build/bin/demogen"
fold="" out="" labelers="pose,idm,pose-oracle,oracle" experts_n=22 demos=20 episodes=20 first_seed=100 eval_seed=2000000
label_seconds=1800 train_steps=10000
while [ $# -gt 0 ]; do
  case "$1" in
    --fold) fold="$2" ;;
    --out) out="$2" ;;
    --labelers) labelers="$2" ;;
    --experts) experts_n="$2" ;;
    --demos) demos="$2" ;;
    --episodes) episodes="$2" ;;
    --first-seed) first_seed="$2" ;;
    --eval-seed) eval_seed="$2" ;;
    --label-seconds) label_seconds="$2" ;;
    --train-steps) train_steps="$2" ;;
    *) echo "labeler_experiment.sh: unknown option $1 (see the comment at the top of $0)" >&2; exit 2 ;;
  esac
  shift 2
done
case "$fold" in
  fold1) other=fold2 ;;
  fold2) other=fold1 ;;
  *) echo "labeler_experiment.sh: give --fold fold1 or --fold fold2" >&2; exit 2 ;;
esac
if [ -z "$out" ]; then echo "labeler_experiment.sh: give --out DIR" >&2; exit 2; fi
if [ ! -x "$demogen" ]; then echo "labeler_experiment.sh: $demogen is not built (run tools/setup)" >&2; exit 2; fi
export OPENBLAS_NUM_THREADS=1
mkdir -p "$out"
tasks=$(sed -n "/^$fold = \[/,/\]/p" "$here/configs/tasks/sets.toml" | grep -o '"[a-z-]*"' | tr -d '"')
size=128   # what the labelers see; policy-lcbc resizes every frame to its image_size (64)

# the few-shot data: the other fold's experts (22 per task: train holds the last 2 out for validation)
experts="$out/expert-$other"
[ -f "$experts/collect.json" ] || "$demogen" collect --tasks "$other" --episodes "$experts_n" --width $size --height $size \
  --set collect.videos=false --out "$experts" > "$experts.log" 2>&1

# the labelers, each trained on the few-shot data only
train_labeler() {  # NAME PLUGIN [flags]
  local name=$1 plugin=$2; shift 2
  [ -f "$out/$name/train.json" ] || "$demogen" train --labeler "$plugin" --datasets "$experts/datasets" --tasks "$other" \
    --zero-shot-tasks "$fold" "$@" --out "$out/$name" > "$out/$name.log" 2>&1
}
checkpoint_of() {  # LABELER -> the labeler plugin and its checkpoint
  case "$1" in
    pose) train_labeler labeler-pose labeler-pose --time-limit "$label_seconds" --set dynamics_labeler.config.channels=16
          echo "labeler-pose $out/labeler-pose/checkpoint" ;;
    idm) train_labeler labeler-idm labeler-idm --time-limit 600 --set dynamics_labeler.config.action_bins=3 \
           --set dynamics_labeler.config.window=6 --set dynamics_labeler.config.model_dim=64 \
           --set dynamics_labeler.config.feedforward_dim=128 --set dynamics_labeler.config.layers=1 \
           --set dynamics_labeler.config.train_stride=6 --set dynamics_labeler.config.learning_rate=0.001 \
           --set dynamics_labeler.config.preprocess=gray --set dynamics_labeler.config.motion_input=true \
           --set dynamics_labeler.config.motion_stride=4 --set dynamics_labeler.config.reverse_probability=0.5
         echo "labeler-idm $out/labeler-idm/checkpoint" ;;
    pose-oracle) train_labeler labeler-pose-oracle labeler-pose-oracle
                 echo "labeler-pose-oracle $out/labeler-pose-oracle/checkpoint" ;;
    oracle) train_labeler labeler-oracle labeler-oracle
            echo "labeler-oracle $out/labeler-oracle/checkpoint" ;;
    *) echo "labeler_experiment.sh: unknown labeler '$1' (pose, idm, pose-oracle, oracle)" >&2; exit 2 ;;
  esac
}

# the fold's demos, generated once from the sentences (zero-shot plans), on seeds of their own
for task in $tasks; do
  sentence=$(sed -n 's/^instruction = "\(.*\)"$/\1/p' "$here/configs/tasks/$task.toml")
  gen="$out/generate-$task"
  [ -f "$gen/summary.json" ] || "$demogen" generate "$sentence" --n "$demos" --width $size --height $size \
    --set generate.first_seed="$first_seed" --set video_generator.config.record_oracle_actions=true \
    --out "$gen" > "$gen.log" 2>&1
done

# per labeler: label every task's demos, train one policy on all of them, evaluate on the fold
IFS=',' read -ra chosen <<< "$labelers"
for labeler in "${chosen[@]}"; do
  read -r plugin checkpoint <<< "$(checkpoint_of "$labeler")"
  flags=()
  case "$labeler" in
    oracle) flags=(--oracle --missing-states placeholder) ;;
    pose-oracle) flags=(--oracle) ;;
  esac
  datasets=() runs=()
  for task in $tasks; do
    label="$out/label-$labeler-$task"
    [ -f "$label/dataset.hdf5" ] || "$demogen" label --labeler "$plugin" --checkpoint "$checkpoint" \
      --frames "$out/generate-$task/frames.hdf5" ${flags[@]+"${flags[@]}"} --out "$label" > "$label.log" 2>&1
    datasets+=("$label/dataset.hdf5")
    runs+=("$label")
  done
  list=$(IFS=,; echo "${datasets[*]}")
  policy="$out/lcbc-$labeler"
  [ -f "$policy/train.json" ] || "$demogen" train --policy policy-lcbc --datasets "$list" --time-limit 3600 \
    --set policy_learner.config.max_steps="$train_steps" --set policy_learner.config.patience=4 --out "$policy" > "$policy.log" 2>&1
  [ -f "$policy-eval/results.json" ] || "$demogen" eval --policy policy-lcbc --checkpoint "$policy/checkpoint" \
    --tasks "$fold" --episodes "$episodes" --videos 1 --set eval.first_seed="$eval_seed" --set eval.images=true \
    --set eval.width=$size --set eval.height=$size --out "$policy-eval" > "$policy-eval.log" 2>&1
  echo "== $labeler ($plugin)"
  "${PYTHON:-/usr/bin/python3}" "$here/tools/label_table/label_table.py" --label "${runs[@]}" | tail -n 1
  tail -n 1 "$policy-eval/results.md"
done
