# tiny_experiment.sh: sourced by the experiment tests (with $work and $source_dir set). Writes
# $work/tiny.toml, an experiment of seconds (drawer-open's experts, drawer-close zero-shot, a
# few steps of every learner, the labelled demos validated) with the learned labeler-pose, and $work/tiny-oracle.toml, the
# same with the labeler-oracle ablation, and $work/tiny-bc.toml, the state policy policy-bc with
# labeler-pose; all keep their runs and stage cache under $work.
tiny_common() {
  cat <<TOML
[engine]
runs_dir = "$work/runs"
[experiment]
few_shot = ["drawer-open"]
zero_shot = ["drawer-close"]
experts = 4
demos = 3
eval_episodes = 3
width = 64
height = 64
labeler_time_limit_s = 0.0
policy_time_limit_s = 0.0
validate = true
policy_seeds = 1
few_shot_data = "experts"  # paper.toml's "generated" is tested on its own (experiment_test.sh, 3c)
[policy_learner.config]
image_size = 32
max_steps = 20
threads = 1
TOML
}
{
  echo "extends = \"$source_dir/configs/experiments/paper.toml\""
  echo 'name = "tiny"'
  tiny_common
  cat <<'TOML'
[dynamics_labeler.config]
image_size = 48
channels = 8
epochs = 2
max_steps = 20
response_epochs = 3
threads = 1
TOML
} > "$work/tiny.toml"
{
  echo "extends = \"$source_dir/configs/ablations/labeler-oracle.toml\""
  echo 'name = "tiny-oracle"'
  tiny_common
} > "$work/tiny-oracle.toml"
{
  echo "extends = \"$source_dir/configs/experiments/base.toml\""
  echo 'name = "tiny-bc"'
  tiny_common | sed '/^\[policy_learner.config\]/,$d'
  cat <<'TOML'
[dynamics_labeler]
plugin = "labeler-pose"
[policy_learner]
plugin = "policy-bc"
[policy_learner.config]
max_steps = 20
threads = 1
TOML
} > "$work/tiny-bc.toml"
