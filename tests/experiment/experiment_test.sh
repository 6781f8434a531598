#!/usr/bin/env bash
# `demogen experiment` end to end on a tiny split (drawer-open's experts, drawer-close zero-shot):
# the report's tables, a rerun taken from the stage cache, a policy-only change re-running only
# the policy's stages, and a kill -9 mid-stage followed by a rerun giving the same results as an
# uninterrupted run, with the killed stage's folder not taken as complete.
set -euo pipefail
demogen=$1
source_dir=$2
python=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OPENBLAS_NUM_THREADS=1

source "$source_dir/tests/experiment/tiny_experiment.sh"

# the engine's data (configs, templates) from a copy, so that step 2 can edit its documentation
mkdir -p "$work/data"
cp -r "$source_dir/configs" "$work/data/configs"
cp -r "$source_dir/sdk/templates" "$work/data/templates"
export DEMOGEN_DATA_DIR="$work/data"

run() {  # OUT [flags...]
  local out=$1; shift
  "$demogen" experiment "$work/tiny.toml" --out "$out" "$@" > "$out.log" 2>&1 || { cat "$out.log"; exit 1; }
}

# 1. the whole experiment: 11 stages, the tables
run "$work/a"
for f in results.json results.md stages.json config.resolved.toml run.log; do
  [ -s "$work/a/$f" ] || { echo "experiment: $f missing"; exit 1; }
done
grep -q "zero-shot drawer-close: experts + generated demos" "$work/a.log" || { cat "$work/a.log"; exit 1; }
grep -q "| drawer | " "$work/a/results.md" || { cat "$work/a/results.md"; exit 1; }
grep -q "labeler labeler-pose 0.1.0 (learned)" "$work/a/results.md"
"$python" - "$work/a" <<'PY'
import json, sys
d = sys.argv[1]
r = json.load(open(d + "/results.json"))
stages = json.load(open(d + "/stages.json"))
assert len(stages) == 11 and not any(s["cached"] for s in stages), [(s["label"], s["cached"]) for s in stages]
(split,) = r["splits"]
assert split["zero_shot_tasks"] == ["drawer-close"] and split["few_shot_tasks"] == ["drawer-open"], split
assert split["generated"]["drawer-close"]["demos"] == 3, split["generated"]
for policy in ("expert_only", "expert_generated"):
    for s, task in (("zero_shot", "drawer-close"), ("few_shot", "drawer-open")):
        e = split["policies"][policy][s]
        t = e["tasks"][task]
        assert t["episodes"] == 3 and 0 <= t["successes"] <= 3, (policy, s, t)
        assert t["wilson95"][0] <= t["rate"] <= t["wilson95"][1], t
        assert e["groups"] == 1 and list(e["group_results"]) == ["drawer"], e
assert not r["provenance"]["labeler_oracle"]
labels = split["labels"]["drawer-close"]   # Table 5: measured against the recorded actions
assert len(labels["agreement"]) == 4 and all(0 <= a <= 1 for a in labels["agreement"]), labels
assert labels["transitions"] > 0 and labels["hand_error_cm"] > 0, labels
v = split["validation"]["drawer-close"]   # Table 3: the labelled demos replayed and judged
assert v["demos"] == 3 and v["judge"] == "scene" and v["require"] == ["consistent", "accomplished"], v
assert 0 <= v["accepted"] == v["accomplished"] <= v["consistent"] <= 3 and 0 <= v["physical"] <= 3, v
assert r["provenance"]["validate"] is True
(validate,) = [s for s in stages if s["job"] == "validate"]
vj = json.load(open(validate["dir"] + "/validation.json"))
assert len(vj["demos"]) == 3 and vj["total"]["accepted"] == v["accepted"], vj["total"]
train_generated = [s for s in stages if s["job"] == "train" and "generated" in s["label"]][0]
assert validate["dir"] + "/dataset.hdf5" in open(train_generated["dir"] + "/stage.toml").read()
md = open(d + "/results.md").read()
assert "(the paper's Table 5)" in md and "| drawer-close | " in md and "| **all** | " in md, md
assert "(the paper's Table 3, judged automatically)" in md, md
assert md.count("*Provenance: labeler labeler-pose 0.1.0 (learned); planner expander-fewshot") == 4, md  # under every table
print("experiment report OK")
PY

# 1b. the HTML report in a real browser (headless Chromium): every plot decodes, every video
# loads, and the tables are there
grep -q "data:image/png;base64," "$work/a/report.html" || { echo "report.html holds no plot"; exit 1; }
browser=$(command -v chromium || command -v chromium-browser || true)
[ -n "$browser" ] || { echo "chromium is not installed (tools/setup installs it)"; exit 1; }
timeout 120 "$browser" --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --user-data-dir="$work/chromium" \
  --virtual-time-budget=30000 --dump-dom "file://$work/a/report.html" > "$work/dom.html" 2> "$work/chromium.log" || {
  echo "chromium failed"; cat "$work/chromium.log"; exit 1; }
"$python" - "$work/dom.html" "$work/a/plots" <<'PY'
import os, re, sys
dom, plots = open(sys.argv[1]).read(), sys.argv[2]
m = re.search(r'data-check="images (\d+)/(\d+) videos (\d+)/(\d+)"', dom)
assert m, "the report's check did not run: " + dom[-2000:]
images_ok, images, videos_ok, videos = map(int, m.groups())
pngs = [f for f in os.listdir(plots) if f.endswith(".png")]
assert images == len(pngs) >= 2 and images_ok == images, (m.group(0), pngs)
assert videos >= 2 and videos_ok == videos, m.group(0)
assert dom.count("<table>") >= 4 and "Table 3, judged automatically" in dom and "Table 5" in dom, dom[:3000]
print("HTML report in headless Chromium OK:", m.group(0))
PY

# 2. unchanged but for the task suite's documentation: every stage from the cache
echo "An edit of the suite's documentation changes no result." >> "$work/data/configs/tasks/README.md"
run "$work/b"
"$python" - "$work/b/stages.json" <<'PY'
import json, sys
stages = json.load(open(sys.argv[1]))
assert len(stages) == 11 and all(s["cached"] for s in stages), [(s["label"], s["cached"]) for s in stages]
print("rerun from cache OK")
PY

# 3. only the policy's config changed: its 2 trainings and 4 evaluations run, nothing upstream
run "$work/c" --set policy_learner.config.max_steps=21
"$python" - "$work/c/stages.json" <<'PY'
import json, sys
stages = json.load(open(sys.argv[1]))
ran = sorted(s["job"] for s in stages if not s["cached"])
kept = sorted(s["job"] for s in stages if s["cached"])
assert ran == ["eval"] * 4 + ["train"] * 2, ran
assert kept == ["collect", "generate", "label", "train", "validate"], kept   # the labeler's training is kept
print("policy change re-runs only training and evaluation OK")
PY

# 3c. an ensemble of two policy seeds: the first seed's trainings come from the cache (run 1's),
# each policy is trained once more with the next seed, and each evaluation acts with both
run "$work/e" --set experiment.policy_seeds=2
"$python" - "$work/e/stages.json" <<'PY'
import json, sys
stages = json.load(open(sys.argv[1]))
trains = [s for s in stages if s["job"] == "train" and "labeler" not in s["label"]]
assert len(trains) == 4, [s["label"] for s in trains]
assert sorted(s["cached"] for s in trains) == [False, False, True, True], [(s["label"], s["cached"]) for s in trains]
import tomllib
for s in trains:
    seed = tomllib.load(open(s["dir"] + "/stage.toml", "rb"))["policy_learner"].get("config", {}).get("seed", 0)
    assert seed == (0 if s["cached"] else 1), (s["label"], seed)
evals = [s for s in stages if s["job"] == "eval"]
assert len(evals) == 4 and not any(s["cached"] for s in evals), [(s["label"], s["cached"]) for s in evals]
for e in evals:
    assert "ensemble" in e["label"], e["label"]
    members = tomllib.load(open(e["dir"] + "/stage.toml", "rb"))["eval"]["ensemble"]
    assert len(members) == 1 and members[0].endswith("/checkpoint"), members
    r = json.load(open(e["dir"] + "/results.json"))
    assert len(r["ensemble"]) == 1 and r["ensemble"][0] != r["checkpoint"], r["ensemble"]
assert "an ensemble of 2 training seeds" in open(sys.argv[1].replace("stages.json", "results.md")).read()
print("an ensemble of policy seeds trains each extra seed and evaluates their mean OK")
PY

# 3b. robot play for the labeler: one more collect stage, the labeler trained on both, and only
# what is downstream of the labeler runs again (the experts, generation and the baseline kept)
run "$work/p" --set experiment.labeler_play=1
"$python" - "$work/p/stages.json" <<'PY'
import json, sys
stages = json.load(open(sys.argv[1]))
assert len(stages) == 12, [(s["label"], s["cached"]) for s in stages]
ran = sorted(s["job"] for s in stages if not s["cached"])
kept = sorted(s["job"] for s in stages if s["cached"])
assert ran == ["collect", "eval", "eval", "label", "train", "train", "validate"], ran
assert kept == ["collect", "eval", "eval", "generate", "train"], kept
(play,) = [s for s in stages if "robot play in the few-shot scenes" in s["label"]]
(labeler,) = [s for s in stages if s["job"] == "train" and "labeler" in s["label"]]
assert "and robot play" in labeler["label"] and not labeler["cached"], labeler
toml = open(labeler["dir"] + "/stage.toml").read()
assert play["dir"] + "/datasets" in toml, toml
(baseline,) = [s for s in stages if s["job"] == "train" and "experts only" in s["label"]]
assert baseline["cached"], baseline
import h5py
with h5py.File(play["dir"] + "/datasets/drawer-open.hdf5", "r") as f:
    p = f["data/demo_0"].attrs["provenance"]
    assert (p.decode() if isinstance(p, bytes) else p) == "play", p
print("labeler play re-runs only the labeler and what is downstream of it OK")
PY

# 3b'. robot play in scenes assembled from the asset library: one more collect stage (task
# "play-scene", no task file read), whose episodes the labeler trains on beside the experts
run "$work/ps" --set experiment.labeler_play_scenes=1
"$python" - "$work/ps/stages.json" <<'PY'
import json, sys
stages = json.load(open(sys.argv[1]))
assert len(stages) == 12, [(s["label"], s["cached"]) for s in stages]
(scenes,) = [s for s in stages if "scenes assembled from the asset library" in s["label"]]
(labeler,) = [s for s in stages if s["job"] == "train" and "labeler" in s["label"]]
assert scenes["dir"] + "/datasets" in open(labeler["dir"] + "/stage.toml").read()
summary = json.load(open(labeler["dir"] + "/train.json"))
assert summary["tasks"]["play-scene"]["train_episodes"] == 1, summary["tasks"]
assert summary["tasks"]["drawer-open"]["train_episodes"] > 0, summary["tasks"]
collected = json.load(open(scenes["dir"] + "/collect.json"))["tasks"]
assert list(collected) == ["play-scene"], collected
print("labeler play in assembled scenes reaches the labeler OK")
PY

# 3c. the few-shot tasks as generated demos too (few_shot_data = "generated"): the few-shot task
# is generated and labelled like the zero-shot one, and the policy beside the baseline learns
# from the labelled demos alone (no expert dataset); the baseline and the zero-shot demos are kept
run "$work/g" --set experiment.validate=false --set 'experiment.few_shot_data="generated"'
"$python" - "$work/g" <<'PY'
import json, sys, tomllib
d = sys.argv[1]
stages = json.load(open(d + "/stages.json"))
r = json.load(open(d + "/results.json"))
by = lambda text: [s for s in stages if text in s["label"]]
(gen_few,) = by("generate drawer-open (few-shot)")
(lab_few,) = by("label drawer-open with")
(gen_zero,) = by("generate drawer-close from")
(collect,) = [s for s in stages if s["job"] == "collect"]
assert gen_zero["cached"] and not gen_few["cached"] and not lab_few["cached"], [(s["label"], s["cached"]) for s in stages]
(train,) = by("on generated demos only")
datasets = tomllib.load(open(train["dir"] + "/stage.toml", "rb"))["train"]["datasets"]
assert lab_few["dir"] + "/dataset.hdf5" in datasets and not any(collect["dir"] in p for p in datasets), datasets
(baseline,) = by("on experts only")
assert baseline["cached"], baseline
assert collect["dir"] + "/datasets" in tomllib.load(open(baseline["dir"] + "/stage.toml", "rb"))["train"]["datasets"]
(split,) = r["splits"]
assert sorted(split["generated"]) == ["drawer-close", "drawer-open"], split["generated"]
assert r["provenance"]["few_shot_data"] == "generated", r["provenance"]
md = open(d + "/results.md").read()
assert "| group | zero-shot: expert only | zero-shot: generated demos only |" in md, md
assert "3 generated demos per task, few-shot and zero-shot" in md, md
print("few-shot tasks as generated demos OK")
PY
grep -q "zero-shot drawer-close: generated demos only" "$work/g.log" || { cat "$work/g.log"; exit 1; }
set +e
"$demogen" experiment "$work/tiny.toml" --set 'experiment.few_shot_data="generate"' --out "$work/bad6" > "$work/bad6.log" 2>&1
code6=$?
set -e
[ "$code6" -eq 2 ] && grep -q "did you mean 'generated'" "$work/bad6.log" || { echo "exit $code6"; cat "$work/bad6.log"; exit 1; }

# 4. kill -9 mid-stage (the generated demos' labelling or a policy's training), then rerun
cache="$work/cache2"
setsid "$demogen" experiment "$work/tiny.toml" --set experiment.cache_dir="\"$cache\"" --out "$work/killed" \
  > "$work/killed.log" 2>&1 &
pid=$!
victim=""
for _ in $(seq 1 1200); do
  for d in "$cache"/label-* "$cache"/train-expert_only-*; do
    if [ -d "$d" ] && [ ! -f "$d/stage.json" ]; then victim=$d; break 2; fi
  done
  sleep 0.05
done
[ -n "$victim" ] || { echo "no stage was seen running"; cat "$work/killed.log"; exit 1; }
kill -9 -- "-$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
sleep 0.5
echo "killed the experiment while $(basename "$victim") ran"
[ ! -f "$victim/stage.json" ] || { echo "the killed stage $victim looks complete"; exit 1; }
[ ! -f "$work/killed/results.json" ] || { echo "a killed experiment wrote results"; exit 1; }
run "$work/resumed" --set experiment.cache_dir="\"$cache\""
grep -q "running in $victim" "$work/resumed.log" || { echo "the killed stage was not run again"; cat "$work/resumed.log"; exit 1; }
"$python" - "$work/a" "$work/resumed" <<'PY'
import glob, json, sys
import h5py
import numpy as np
a, b = (json.load(open(d + "/results.json")) for d in sys.argv[1:])
strip = lambda r: [{k: v for k, v in s.items() if k not in ("generated",)} for s in r["splits"]]
def numbers(r):
    out = {}
    for s in r["splits"]:
        for policy, sets in s["policies"].items():
            for name, e in sets.items():
                out[(policy, name)] = {t: v["successes"] for t, v in e["tasks"].items()}
        out["generated"] = {t: g["accomplished"] for t, g in s["generated"].items()}
    return out
assert numbers(a) == numbers(b), (numbers(a), numbers(b))
def labels(r):
    stages = r["stages"]
    (label,) = [s for s in stages if s["job"] == "label"]
    with h5py.File(label["dir"] + "/dataset.hdf5", "r") as f:
        return np.concatenate([f["data"][k]["actions"][:] for k in sorted(f["data"].keys())])
assert np.array_equal(labels(a), labels(b)), "the resumed run labelled the demos differently"
print("kill -9 and resume: same results OK")
PY

# 5. every shipped experiment config is valid (base.toml is only extended)
for f in "$source_dir"/configs/quickstart.toml "$source_dir"/configs/experiments/paper.toml "$source_dir"/configs/ablations/*.toml; do
  "$demogen" config check "$f" > "$work/check.log" 2>&1 || { echo "$f:"; cat "$work/check.log"; exit 1; }
done

# 6. bad input: unpaired splits, a task on both sides
set +e
"$demogen" experiment "$work/tiny.toml" --set 'experiment.zero_shot=["drawer-close","door-close"]' --out "$work/bad1" > "$work/bad1.log" 2>&1
code1=$?
"$demogen" experiment "$work/tiny.toml" --set 'experiment.zero_shot=["drawer-open"]' --out "$work/bad2" > "$work/bad2.log" 2>&1
code2=$?
"$demogen" experiment "$work/tiny.toml" --set 'experiment.few_shot=["drawer-open","drawer-open"]' \
  --set 'experiment.zero_shot=["drawer-close","drawer-close"]' --out "$work/bad3" > "$work/bad3.log" 2>&1
code3=$?
# a stage config that cannot be valid is refused before any stage runs
"$demogen" experiment "$work/tiny.toml" --set 'eval.episodez=3' --set experiment.cache_dir="\"$work/cache3\"" \
  --out "$work/bad4" > "$work/bad4.log" 2>&1
code4=$?
set -e
[ "$code1" -eq 2 ] && grep -q "pair up one entry per split" "$work/bad1.log" || { echo "exit $code1"; cat "$work/bad1.log"; exit 1; }
[ "$code2" -eq 2 ] && grep -q "'drawer-open' is in both" "$work/bad2.log" || { echo "exit $code2"; cat "$work/bad2.log"; exit 1; }
[ "$code3" -eq 2 ] && grep -q "names 'drawer-close' twice" "$work/bad3.log" || { echo "exit $code3"; cat "$work/bad3.log"; exit 1; }
[ "$code4" -eq 2 ] && grep -q "episodez" "$work/bad4.log" || { echo "exit $code4"; cat "$work/bad4.log"; exit 1; }
[ ! -e "$work/cache3" ] || { echo "a stage ran although a later stage's config was invalid"; ls "$work/cache3"; exit 1; }
# 7. a state policy: refused before any stage while it would train on labelled videos (labeler-pose
# labels the hand, not the 39-D state); generated = false runs the experts-only baseline alone
set +e
"$demogen" experiment "$work/tiny-bc.toml" --set experiment.cache_dir="\"$work/cache-bc\"" --out "$work/bc1" > "$work/bc1.log" 2>&1
code5=$?
"$demogen" experiment "$work/tiny-bc.toml" --set experiment.generated=false --set experiment.baseline=false \
  --set experiment.cache_dir="\"$work/cache-bc\"" --out "$work/bc2" > "$work/bc2.log" 2>&1
code6=$?
set -e
[ "$code5" -eq 2 ] && grep -q "policy-bc learns from the simulator's observation vector" "$work/bc1.log" &&
  grep -q "labeler-pose does not label it" "$work/bc1.log" && grep -q "experiment.generated = false" "$work/bc1.log" ||
  { echo "exit $code5"; cat "$work/bc1.log"; exit 1; }
[ "$code6" -eq 2 ] && grep -q "leave nothing to train" "$work/bc2.log" || { echo "exit $code6"; cat "$work/bc2.log"; exit 1; }
[ ! -e "$work/cache-bc" ] || { echo "a stage ran although the experiment was refused"; ls "$work/cache-bc"; exit 1; }
# (the experiment configs' few_shot_data = "generated" has nothing to say without generated demos)
"$demogen" experiment "$work/tiny-bc.toml" --set experiment.generated=false --set 'experiment.few_shot_data="generated"' \
  --out "$work/bc3" > "$work/bc3.log" 2>&1 ||
  { cat "$work/bc3.log"; exit 1; }
grep -q "zero-shot drawer-close: experts only" "$work/bc3.log" || { cat "$work/bc3.log"; exit 1; }
grep -q "no generated demos (experiment.generated = false)" "$work/bc3/results.md" || { cat "$work/bc3/results.md"; exit 1; }
grep -q "no labeler (experiment.generated = false)" "$work/bc3/results.md" || { cat "$work/bc3/results.md"; exit 1; }
"$python" - "$work/bc3" <<'PY'
import json, sys
d = sys.argv[1]
r = json.load(open(d + "/results.json"))
stages = json.load(open(d + "/stages.json"))
assert [s["job"] for s in stages] == ["collect", "train", "eval", "eval"], [s["label"] for s in stages]
(split,) = r["splits"]
assert list(split["policies"]) == ["expert_only"] and split["generated"] == {} and split["labels"] == {}, split
assert split["policies"]["expert_only"]["zero_shot"]["tasks"]["drawer-close"]["episodes"] == 3, split
assert r["provenance"]["generated"] is False and "policy-bc" in r["provenance"]["policy"], r["provenance"]
# no policy learned from generated demos, whatever few_shot_data says: provenance and tables name none
assert r["provenance"]["generated_policy"] == "none (experiment.generated = false)", r["provenance"]
assert r["provenance"]["few_shot_data"] == "experts", r["provenance"]
md = open(d + "/results.md").read()
assert "generated demos only" not in md and "none (experiment.generated = false): not trained" in md, md
print("state policy: refused with generated demos, baseline alone OK")
PY

echo "experiment test OK"
