#!/bin/bash
# judge_table.sh: how well `demogen validate`'s judge (the prompt and the scene only) tells
# demos that accomplish their task from those that do not, measured on the actions the
# generator executed (labeler-oracle), so that the labeler's errors are not in the figure. For
# each task of the sets given, demos are generated from its sentence (the planner shown the
# examples given), their executed actions replayed and judged; the task's success predicate on
# the same replay is the truth. Prints a row per task and the pooled precision and recall.
#
#   tools/judge_table.sh --tasks fold1 --examples fold1 --out runs/judge-fold1 [--demos 10] [--first-seed 300]
#       [--set validate.KEY=VALUE ...]
#
# Every stage's run directory is under --out and a finished stage is not run again.
set -euo pipefail

here="$(cd "$(dirname "$0")/.." && pwd)"
demogen="$here/build/bin/demogen"
tasks="" examples="" out="" demos=10 first_seed=300
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --tasks) tasks="$2" ;;
    --examples) examples="$2" ;;
    --out) out="$2" ;;
    --demos) demos="$2" ;;
    --first-seed) first_seed="$2" ;;
    --set) extra+=(--set "$2") ;;
    *) echo "judge_table.sh: unknown option $1 (see the comment at the top of $0)" >&2; exit 2 ;;
  esac
  shift 2
done
[ -n "$tasks" ] && [ -n "$examples" ] && [ -n "$out" ] || {
  echo "judge_table.sh: --tasks, --examples and --out are required (see the comment at the top of $0)" >&2; exit 2; }
mkdir -p "$out"
export OPENBLAS_NUM_THREADS=1

# labeler-oracle needs a "checkpoint" (it learns nothing): one reach expert demo
if [ ! -f "$out/oracle/checkpoint" ] && [ ! -d "$out/oracle/checkpoint" ]; then
  rm -rf "$out/collect" "$out/oracle"
  "$demogen" collect --tasks reach --episodes 1 --width 32 --height 32 --set collect.videos=false \
    --out "$out/collect" > "$out/collect.log" 2>&1
  "$demogen" train --labeler labeler-oracle --datasets "$out/collect/datasets" --out "$out/oracle" > "$out/oracle.log" 2>&1
fi

names=$(/usr/bin/python3 - "$here/configs/tasks" "$tasks" <<'PY'
import glob, os, sys, tomllib
folder, wanted = sys.argv[1], sys.argv[2].split(",")
sets = tomllib.load(open(os.path.join(folder, "sets.toml"), "rb"))
chosen = []
for w in wanted:
    chosen += sets.get(w, [w])
for name in chosen:
    path = os.path.join(folder, name + ".toml")
    if os.path.exists(path):
        print(name + "\t" + tomllib.load(open(path, "rb"))["instruction"])
PY
)
[ -n "$names" ] || { echo "judge_table.sh: no task matches --tasks $tasks" >&2; exit 2; }

while IFS=$'\t' read -r task sentence; do
  g="$out/generate-$task" l="$out/label-$task" v="$out/validate-$task"
  if [ ! -f "$g/summary.json" ]; then
    rm -rf "$g"
    "$demogen" generate "$sentence" --n "$demos" --width 64 --height 64 --set generate.first_seed="$first_seed" \
      --set "generate.examples=[\"$examples\"]" --set video_generator.config.record_oracle_actions=true \
      --out "$g" > "$g.log" 2>&1 || { cat "$g.log"; exit 1; }
  fi
  if [ ! -f "$l/label.json" ]; then
    rm -rf "$l"
    "$demogen" label --labeler labeler-oracle --oracle --missing-states placeholder --checkpoint "$out/oracle/checkpoint" \
      --frames "$g/frames.hdf5" --set label.images=false --out "$l" > "$l.log" 2>&1 || { cat "$l.log"; exit 1; }
  fi
  rm -rf "$v"
  "$demogen" validate --dataset "$l/dataset.hdf5" --set validate.images=false "${extra[@]}" --out "$v" > "$v.log" 2>&1 ||
    { cat "$v.log"; exit 1; }
done <<< "$names"

/usr/bin/python3 - "$out" <<'PY'
import glob, json, sys
out = sys.argv[1]
print("| task | demos | predicate on replay | physical | consistent | accomplished | accepted | precision | recall |")
print("|---|---|---|---|---|---|---|---|---|")
n = truth = phys = cons = acc = accepted = both = 0
for path in sorted(glob.glob(out + "/validate-*/validation.json")):
    v = json.load(open(path))
    t = v["total"]
    task = path.split("/validate-")[1].split("/")[0]
    fmt = lambda x: "–" if x is None else "%.2f" % x
    print(f"| {task} | {t['demos']} | {t['predicate_on_replay']} | {t['physical']} | {t['consistent']} | "
          f"{t['accomplished']} | {t['accepted']} | {fmt(t['precision'])} | {fmt(t['recall'])} |")
    n += t["demos"]; truth += t["predicate_on_replay"]; phys += t["physical"]; cons += t["consistent"]
    acc += t["accomplished"]; accepted += t["accepted"]; both += t["accepted_and_predicate"]
print(f"| **all** | {n} | {truth} | {phys} | {cons} | {acc} | {accepted} | "
      f"{both / accepted if accepted else float('nan'):.2f} | {both / truth if truth else float('nan'):.2f} |")
PY
