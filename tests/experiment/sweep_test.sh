#!/usr/bin/env bash
# `demogen sweep` end to end: a 2-point grid (policy steps 20, 21) of the tiny experiment, run
# by LAUNCHER (local: a process pool of 2; slurm: a job array on a single-node Slurm cluster
# this test starts on localhost), then its comparison table checked. Points share the stage
# cache, so only the policy's stages run twice.
set -euo pipefail
demogen=$1
source_dir=$2
python=$3
launcher=$4
work=$(mktemp -d)
export OPENBLAS_NUM_THREADS=1
cleanup() {
  [ "$launcher" = slurm ] && "$source_dir/tests/experiment/local_slurm.sh" "$work/slurm" stop
  rm -rf "$work"
}
trap cleanup EXIT
source "$source_dir/tests/experiment/tiny_experiment.sh"

if [ "$launcher" = slurm ]; then
  mkdir -p "$work/slurm"
  SLURM_CONF=$("$source_dir/tests/experiment/local_slurm.sh" "$work/slurm")
  export SLURM_CONF
fi

# a bad axis is refused before anything runs, naming the point
set +e
"$demogen" sweep "$work/tiny.toml" --axis policy_learner.config.max_stepz=1,2 --launcher "$launcher" --out "$work/bad" \
  > "$work/bad.log" 2>&1
code=$?
set -e
[ "$code" -eq 2 ] && grep -q "sweep point 0 (policy_learner.config.max_stepz=1, seed 0)" "$work/bad.log" \
  || { echo "exit $code"; cat "$work/bad.log"; exit 1; }
[ ! -e "$work/bad/point-0" ] || { echo "a point of an invalid sweep ran"; exit 1; }

"$demogen" sweep "$work/tiny.toml" --axis policy_learner.config.max_steps=20,21 --launcher "$launcher" --jobs 2 \
  --out "$work/sweep" > "$work/sweep.log" 2>&1 || { cat "$work/sweep.log"; cat "$work"/sweep/point-*.log; exit 1; }
if [ "$launcher" = slurm ]; then
  grep -q "^#SBATCH --array=0-1%2" "$work/sweep/sweep.sbatch" || { cat "$work/sweep/sweep.sbatch"; exit 1; }
  [ -s "$work/sweep/slurm-0.out" ] && [ -s "$work/sweep/slurm-1.out" ] || { ls "$work/sweep"; exit 1; }
  grep -q "Submitted batch job" "$work/sweep/sbatch.out"
fi
"$python" - "$work/sweep" <<'PY'
import json, sys
d = sys.argv[1]
c = json.load(open(d + "/comparison.json"))
assert not c["failed"], c["failed"]
rows = c["points"]
assert [r["values"] for r in rows] == [["20"], ["21"]], rows
for r in rows:
    z = r["zero_shot"]["drawer-close"]
    for policy in ("expert_generated", "expert_only"):
        e = z[policy]
        assert e["groups"] == 1 and e["episodes"] == 3 and 0 <= e["successes"] <= 3, (r, policy)
    # what the comparison says is what the point's own report says
    point = json.load(open(r["dir"] + "/results.json"))
    own = point["splits"][0]["policies"]["expert_generated"]["zero_shot"]
    assert own["successes"] == z["expert_generated"]["successes"], (own, z)
# the upstream stages ran once for both points
ran = [json.load(open(r["dir"] + "/results.json"))["stages"] for r in rows]
upstream = lambda stages: {s["dir"] for s in stages if s["job"] in ("collect", "generate", "label")}
assert upstream(ran[0]) == upstream(ran[1]), "the points did not share the stage cache"
runs = sum(not s["cached"] for stages in ran for s in stages if s["job"] in ("collect", "generate", "label"))
assert runs == 3, f"collect/generate/label ran {runs} times for two points, expected 3 (once each)"
md = open(d + "/comparison.md").read()
assert "| policy_learner.config.max_steps |" in md and "drawer-close: generated" in md, md
print("sweep comparison OK")
PY
# local: two config files, the learned labeler's and the oracle ablation's, as an axis
if [ "$launcher" = local ]; then
  "$demogen" sweep "$work/tiny.toml" "$work/tiny-oracle.toml" --jobs 2 --out "$work/files" > "$work/files.log" 2>&1 \
    || { cat "$work/files.log"; cat "$work"/files/point-*.log; exit 1; }
  "$python" - "$work/files" <<'PY'
import json, sys
c = json.load(open(sys.argv[1] + "/comparison.json"))
assert not c["failed"], c["failed"]
names = [r["config"].rsplit("/", 1)[1] for r in c["points"]]
assert names == ["tiny.toml", "tiny-oracle.toml"], names
assert "(learned)" in c["points"][0]["provenance"] and "ORACLE" in c["points"][1]["provenance"], c["points"]
md = open(sys.argv[1] + "/comparison.md").read()
assert "| 1 | tiny-oracle.toml | 0 | labeler-oracle 0.1.0 (ORACLE) |" in md, md
print("sweep over config files OK")
PY
fi
echo "sweep test ($launcher) OK"
