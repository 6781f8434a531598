#!/usr/bin/env python3
"""label_table.py: how well labelled datasets of generated demos match what the generator did.

For each `demogen label` run given, reads its label.json (which frames demo became which dataset
demo, and where the generate run's records are), the labelled actions and states from its
dataset.hdf5, and the generator's ground truth from the records: the executed actions
("oracle_actions") and the true hand trajectory ("oracle_hand"), which generator-render writes
only with record_oracle_actions = true. Prints per task and pooled:

  agreement   per dimension, the fraction of transitions whose labelled action falls in the same
              class as the executed one (< -0.1, |a| <= 0.1, > 0.1): x, y, z, grip, and their mean
  hand cm     mean distance of the labelled hand (obs/state[0:3]) from the true one, per frame,
              when the labeler labels states that start with the hand
  lateral cm  the part of that error across the camera's view (what the image shows), and
  depth cm    the part along the ray from the camera to the true hand (what one view sees least),
              from the camera the frames file records (MuJoCo's free camera: azimuth, elevation,
              distance, lookat)

  tools/label_table/label_table.py --label runs/label-door-open [runs/label-door-close ...]
      [--name NAME] [--json FILE]

The ground truth is read here, after labelling, to measure the labels; it never reaches a labeler.
"""
import argparse
import json
import os
import sys

import h5py
import numpy as np


def classes(a):
    return np.where(a < -0.1, 0, np.where(a > 0.1, 2, 1))


def camera_position(frames_file):
    """The free camera's position from the frames file's `camera` attribute, or None."""
    if not frames_file or not os.path.exists(frames_file):
        return None
    with h5py.File(frames_file, "r") as f:
        text = f.attrs.get("camera")
    if text is None:
        return None
    cam = json.loads(text.decode() if isinstance(text, bytes) else text)
    az, el = np.radians(cam["azimuth"]), np.radians(cam["elevation"])
    forward = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    return np.asarray(cam["lookat"], dtype=float) - cam["distance"] * forward


def load_run(run):
    with open(os.path.join(run, "label.json")) as f:
        summary = json.load(f)
    records = summary["records"]
    eye = camera_position(summary.get("frames") or os.path.join(os.path.dirname(records), "frames.hdf5"))
    rows = []
    with h5py.File(summary["dataset"], "r") as data:
        placeholder = data.attrs.get("labelled_states", "") in ("none", b"none")
        for demo in summary["demos"]:
            with open(os.path.join(records, demo["frames_demo"] + ".json")) as f:
                meta = json.load(f).get("generator_metadata") or {}
            if "oracle_actions" not in meta:
                sys.exit(f"label_table.py: {records}/{demo['frames_demo']}.json holds no oracle_actions: generate with "
                         "--set video_generator.config.record_oracle_actions=true to measure labels")
            g = data["data"][demo["dataset_demo"]]
            labelled = g["actions"][()]
            truth = np.asarray(meta["oracle_actions"], dtype=float)
            n = min(len(labelled), len(truth))
            row = {"task": demo["task"], "agree": classes(labelled[:n]) == classes(truth[:n])}
            states = g["obs/state"][()]
            if not placeholder and states.shape[1] >= 3 and "oracle_hand" in meta:
                hand = np.asarray(meta["oracle_hand"], dtype=float)[:, :3]
                # obs/state holds the frame before each action; the frame after the last one is next_obs
                labelled_hand = np.concatenate([states[:, :3], g["next_obs/state"][-1:, :3]])
                m = min(len(hand), len(labelled_hand))
                error = labelled_hand[:m] - hand[:m]
                row["hand_cm"] = np.linalg.norm(error, axis=1) * 100
                if eye is not None:
                    ray = hand[:m] - eye
                    ray /= np.linalg.norm(ray, axis=1, keepdims=True)
                    along = np.sum(error * ray, axis=1)
                    row["depth_cm"] = np.abs(along) * 100
                    row["lateral_cm"] = np.linalg.norm(error - along[:, None] * ray, axis=1) * 100
            rows.append(row)
    return summary, rows


def summarise(rows):
    agree = np.concatenate([r["agree"] for r in rows]).astype(float)
    out = {"transitions": int(len(agree)), "agreement": [float(v) for v in agree.mean(0)],
           "agreement_mean": float(agree.mean())}
    hands = [r["hand_cm"] for r in rows if "hand_cm" in r]
    if hands:
        out["hand_error_cm"] = float(np.concatenate(hands).mean())
    for key in ("lateral_cm", "depth_cm"):
        parts = [r[key] for r in rows if key in r]
        if parts:
            out[key] = float(np.concatenate(parts).mean())
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--label", nargs="+", required=True, help="label run directories")
    p.add_argument("--name", default="", help="the row's name (default: the labeler)")
    p.add_argument("--json", default="", help="also write the table as JSON")
    a = p.parse_args()
    rows, labeler = [], ""
    for run in a.label:
        summary, r = load_run(run)
        labeler = summary["labeler"]["plugin"] + (" (ORACLE)" if summary["labeler"].get("oracle") else "")
        rows += r
    tasks = sorted({r["task"] for r in rows})
    table = {"labeler": a.name or labeler, "tasks": {}, "pooled": summarise(rows)}
    print(f"labels of {a.name or labeler} against the generator's executed actions and true hand")
    print(f"{'task':28s} {'x':>5s} {'y':>5s} {'z':>5s} {'grip':>5s} {'mean':>5s} {'hand cm':>8s} {'lateral':>8s} "
          f"{'depth':>8s}")
    for task in tasks + ["pooled"]:
        s = table["pooled"] if task == "pooled" else summarise([r for r in rows if r["task"] == task])
        if task != "pooled":
            table["tasks"][task] = s
        hand = " ".join(f"{s[k]:8.2f}" if k in s else f"{'-':>8s}" for k in ("hand_error_cm", "lateral_cm", "depth_cm"))
        print(f"{task:28s} " + " ".join(f"{v:5.2f}" for v in s["agreement"]) + f" {s['agreement_mean']:5.2f} {hand}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(table, f, indent=2)


if __name__ == "__main__":
    main()
