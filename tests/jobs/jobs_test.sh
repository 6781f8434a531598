#!/usr/bin/env bash
# End-to-end jobs through the CLI: the experts job writes its table, the collect job writes
# robomimic datasets that h5py reads and mp4s, and a failing job leaves no dataset behind.
set -euo pipefail
demogen=$1
source_dir=$2
python=$3
simulator=${4:-simulator-mujoco}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# experts: two tasks, two episodes, results in JSON/CSV/markdown
"$demogen" experts --simulator "$simulator" --tasks reach,drawer-close --episodes 2 --out "$work/experts" > "$work/experts.log" 2>&1 \
  || { cat "$work/experts.log"; exit 1; }
for f in results.json results.csv results.md config.resolved.toml run.log metrics.jsonl; do
  [ -s "$work/experts/$f" ] || { echo "experts: $f missing"; exit 1; }
done
"$python" - "$work/experts/results.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert set(r["tasks"]) == {"reach", "drawer-close"}, r["tasks"].keys()
for name, t in r["tasks"].items():
    assert t["episodes"] == 2 and 0 <= t["successes"] <= 2, (name, t)
    assert 0.0 <= t["wilson95"][0] <= t["rate"] <= t["wilson95"][1] <= 1.0, (name, t)
print("experts results OK")
PY
grep -q "config_hash = " "$work/experts/config.resolved.toml"

# collect: a small robomimic dataset per task, read back with h5py
"$demogen" collect --simulator "$simulator" --tasks reach --episodes 2 --width 64 --height 48 \
  --set collect.max_steps=40 --out "$work/collect" > "$work/collect.log" 2>&1 || { cat "$work/collect.log"; exit 1; }
"$python" "$source_dir/tests/data/check_robomimic_layout.py" "$work/collect/datasets/reach.hdf5" agentview 48 64 39 4 2
[ -s "$work/collect/videos/reach/demo_0.mp4" ] && [ -s "$work/collect/videos/reach/demo_1.mp4" ]

# held noise: every step noisy, each random action kept 5 steps, and the dataset says so
"$demogen" collect --simulator "$simulator" --tasks reach --episodes 1 --epsilon 1 --noise-hold 5 \
  --set collect.max_steps=20 --set collect.images=false --set collect.videos=false --out "$work/held" \
  > "$work/held.log" 2>&1 || { cat "$work/held.log"; exit 1; }
"$python" - "$work/held/datasets/reach.hdf5" <<'PY'
import json, sys
import h5py
import numpy as np
with h5py.File(sys.argv[1], "r") as f:
    kwargs = json.loads(f["data"].attrs["env_args"])["env_kwargs"]
    assert kwargs["noise_hold"] == 5 and kwargs["epsilon"] == 1.0, kwargs
    a = f["data/demo_0/actions"][:]
assert len(a) == 20, a.shape
for start in range(0, 20, 5):
    assert np.all(a[start:start + 5] == a[start]), (start, a[start:start + 5])
    assert start == 0 or np.any(a[start] != a[start - 1]), start
print("held noise OK")
PY

# robot play: provenance "play" on the file and every demo, the policy in env_args, the hand
# roams beyond where reach's expert takes it; a policy that does not exist is refused by name
"$demogen" collect --simulator "$simulator" --tasks reach --episodes 2 --set 'collect.policy="play"' \
  --set collect.play_prefix=0 --set collect.max_steps=200 --set collect.images=false --set collect.videos=false \
  --out "$work/play" > "$work/play.log" 2>&1 || { cat "$work/play.log"; exit 1; }
"$python" - "$work/play/datasets/reach.hdf5" <<'PY'
import json, sys
import h5py
import numpy as np
with h5py.File(sys.argv[1], "r") as f:
    kwargs = json.loads(f["data"].attrs["env_args"])["env_kwargs"]
    assert kwargs["policy"] == "play", kwargs
    for name in ("demo_0", "demo_1"):
        g = f["data"][name]
        provenance = g.attrs["provenance"]
        provenance = provenance.decode() if isinstance(provenance, bytes) else provenance
        assert provenance == "play", (name, provenance)
        hand = g["obs/state"][:, :3] if "obs/state" in g else g["obs/robot0_eef_pos"][:]
        spread = hand.max(0) - hand.min(0)
        assert spread[0] > 0.1 and spread[2] > 0.05, (name, spread)
        a = g["actions"][:]
        assert np.all(np.abs(a) <= 1.0), a
print("play OK")
PY
set +e
"$demogen" collect --simulator "$simulator" --tasks reach --episodes 1 --set 'collect.policy="dance"' \
  --set collect.images=false --set collect.videos=false --out "$work/dance" > "$work/dance.log" 2>&1
code=$?
set -e
[ "$code" -ne 0 ] && grep -q "collect.policy" "$work/dance.log" && grep -q "dance" "$work/dance.log" \
  && grep -q "expert, play" "$work/dance.log" \
  || { echo "an unknown collect.policy was not refused by name"; cat "$work/dance.log"; exit 1; }

# robot play in scenes assembled from the asset library: one dataset of task "play-scene", every
# demo play, the scenes listed in collect.json (a fixture and an object of common/, seeds in order);
# with the expert as policy it is refused, naming both keys
"$demogen" collect --simulator "$simulator" --tasks reach --episodes 3 --set 'collect.policy="play"' --set 'collect.scenes="random"' \
  --set collect.max_steps=60 --width 32 --height 32 --set collect.videos=false --out "$work/scenes" \
  > "$work/scenes.log" 2>&1 || { cat "$work/scenes.log"; exit 1; }
[ "$(ls "$work/scenes/datasets")" = "play-scene.hdf5" ] || { ls "$work/scenes/datasets"; exit 1; }
grep -q 'collect.tasks (reach) is not read with collect.scenes = "random"' "$work/scenes.log" \
  || { echo "a task list beside random scenes was not warned about"; cat "$work/scenes.log"; exit 1; }
"$python" - "$work/scenes/datasets/play-scene.hdf5" "$work/scenes/collect.json" <<'PY'
import json, sys
import h5py
with h5py.File(sys.argv[1], "r") as f:
    env_args = json.loads(f["data"].attrs["env_args"])
    assert env_args["env_name"] == "play-scene", env_args
    kwargs = env_args["env_kwargs"]
    assert kwargs["scenes"] == "random" and kwargs["policy"] == "play" and "camera" in kwargs, kwargs
    assert "task_file" not in kwargs, kwargs
    assert sorted(f["data"].keys()) == ["demo_0", "demo_1", "demo_2"], list(f["data"].keys())
    for name in f["data"]:
        g = f["data"][name]
        provenance = g.attrs["provenance"]
        provenance = provenance.decode() if isinstance(provenance, bytes) else provenance
        assert provenance == "play", (name, provenance)
        assert g["actions"].shape == (60, 4), g["actions"].shape
        assert g["obs/agentview_image"].shape == (60, 32, 32, 3), g["obs/agentview_image"].shape
scenes = json.load(open(sys.argv[2]))["tasks"]["play-scene"]["scenes"]
assert [s["demo"] for s in scenes] == ["demo_0", "demo_1", "demo_2"], scenes
assert scenes[0]["seed"] >= 0 and scenes[0]["seed"] < scenes[1]["seed"] < scenes[2]["seed"], scenes
for s in scenes:
    assert s["fixture"].startswith("common/") and s["object"].startswith("common/"), s
print("play scenes OK")
PY
set +e
"$demogen" collect --simulator "$simulator" --episodes 1 --set 'collect.scenes="random"' \
  --set collect.images=false --set collect.videos=false --out "$work/scenes-expert" > "$work/scenes-expert.log" 2>&1
code=$?
set -e
[ "$code" -ne 0 ] && grep -q 'collect.scenes = "random" needs collect.policy = "play"' "$work/scenes-expert.log" \
  || { echo "random scenes with the expert were not refused"; cat "$work/scenes-expert.log"; exit 1; }
if ls "$work/scenes-expert/datasets/"*.hdf5 > /dev/null 2>&1; then echo "a refused collect left a dataset"; exit 1; fi

# a run that fails part-way leaves no dataset that looks complete
set +e
"$demogen" collect --simulator "$simulator" --tasks reach,no-such-task --episodes 1 --out "$work/bad" > "$work/bad.log" 2>&1
code=$?
set -e
[ "$code" -eq 1 ] || [ "$code" -eq 2 ] || { echo "collect with an unknown task exited $code"; cat "$work/bad.log"; exit 1; }
grep -q "no-such-task" "$work/bad.log" || { cat "$work/bad.log"; exit 1; }
grep -q "reach" "$work/bad.log" || { echo "the known tasks are not listed"; cat "$work/bad.log"; exit 1; }
if ls "$work/bad/datasets/"*.hdf5 > /dev/null 2>&1; then echo "a failed collect left a dataset"; exit 1; fi
echo "jobs OK"
