#!/usr/bin/python3
"""idm-bound: how well any labeler that recovers the hand's motion could label expert actions.

A video labeler sees the hand move; it cannot see a push against a contact that does not move
the hand, or a gripper command that does not change the fingers yet. This tool measures that
ceiling on the same episodes as idm-table: it trains a small MLP on the *true* trajectory (the
hand's per-step displacement and the finger opening, obs/state[0:4], in a window of steps
before and after each transition, as labeler-idm's window sees frames on both sides) of the
training tasks' expert episodes, and reports per-dimension 3-bin accuracy on the held-out
episodes of those tasks (few-shot: the last --held-out of each) and on every episode of the
other tasks (zero-shot), in idm-table's layout.

    tools/idm_bound/idm_bound.py --train runs/collect-fold1/datasets \\
        --zero-shot runs/collect-fold2/datasets [--held-out 2] [--before 4] [--after 8] [--objects]

Needs python3-h5py, python3-numpy and python3-torch (installed by tools/setup).
"""
import argparse
import glob
import os
import sys

import h5py
import numpy as np
import torch

BINS = 3  # uniform on [-1, 1], as labeler-idm and idm-table bin actions


def action_bins(actions):
    return np.clip(np.floor((actions + 1.0) / 2.0 * BINS), 0, BINS - 1).astype(np.int64)


def demo_names(data):
    # demo_0, demo_1, ... in numeric order (the order idm-table's held-out split uses)
    return sorted(data.keys(), key=lambda k: int(k.split("_")[-1]))


def episode_features(states, before, after, objects):
    """Per transition t: hand displacement (cm) and finger opening at steps t-before..t+after
    (with objects: the displacement of the first object, obs/state[4:7], too)."""
    moving = np.diff(states[:, 0:3] if not objects else np.c_[states[:, 0:3], states[:, 4:7]], axis=0) * 100.0
    fingers = states[:-1, 3:4]
    n = len(moving)
    per_step = np.concatenate([moving, fingers], axis=1)
    padded = np.pad(per_step, ((before, after), (0, 0)), mode="edge")
    return np.concatenate([padded[k:k + n] for k in range(before + after + 1)], axis=1)


def read_folder(folder, before, after, objects):
    """{task: [(features, bins), ...]} for every demo of every *.hdf5 in folder."""
    files = sorted(glob.glob(os.path.join(folder, "*.hdf5")))
    if not files:
        sys.exit(f"idm-bound: {folder} holds no *.hdf5 dataset")
    tasks = {}
    for path in files:
        with h5py.File(path, "r") as f:
            if "data" not in f:
                sys.exit(f"idm-bound: {path} has no 'data' group (not a robomimic dataset)")
            data = f["data"]
            for demo in demo_names(data):
                group = data[demo]
                for key in ("actions", "obs/state"):
                    if key not in group:
                        sys.exit(f"idm-bound: {path}: {demo} has no '{key}'")
                actions = group["actions"][:]
                states = group["obs/state"][:]
                if len(states) != len(actions) or states.shape[1] < 4:
                    sys.exit(f"idm-bound: {path}: {demo}: {len(states)} states of {states.shape[1]} dims for "
                             f"{len(actions)} actions; expected one state of >= 4 dims per action")
                task = group.attrs.get("task", os.path.splitext(os.path.basename(path))[0])
                task = task.decode() if isinstance(task, bytes) else str(task)
                x = episode_features(states, before, after, objects)
                tasks.setdefault(task, []).append((x, action_bins(actions[:len(x)])))
    return tasks


def accuracy_rows(net, episodes, mean, std):
    with torch.no_grad():
        x = (torch.tensor(np.concatenate([e[0] for e in episodes]), dtype=torch.float32) - mean) / std
        y = torch.tensor(np.concatenate([e[1] for e in episodes]))
        predicted = net(x).view(len(x), -1, BINS).argmax(-1)
        return (predicted == y).float().mean(0).numpy(), len(x)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--train", required=True, help="folder of the training tasks' datasets (few-shot)")
    parser.add_argument("--zero-shot", required=True, help="folder of the other tasks' datasets")
    parser.add_argument("--held-out", type=int, default=2, help="last episodes of each training task held out")
    parser.add_argument("--before", type=int, default=4, help="steps before a transition the model sees")
    parser.add_argument("--after", type=int, default=8, help="steps after a transition the model sees")
    parser.add_argument("--objects", action="store_true",
                        help="also give the model the first object's displacement (obs/state[4:7])")
    parser.add_argument("--epochs", type=int, default=60)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)

    train_tasks = read_folder(args.train, args.before, args.after, args.objects)
    zero_tasks = read_folder(args.zero_shot, args.before, args.after, args.objects)
    fit, few = [], {}
    for task, episodes in train_tasks.items():
        if len(episodes) <= args.held_out:
            sys.exit(f"idm-bound: {task} has {len(episodes)} episodes; more than --held-out {args.held_out} needed")
        fit += episodes[:-args.held_out]
        few[task] = episodes[-args.held_out:]
    x = torch.tensor(np.concatenate([e[0] for e in fit]), dtype=torch.float32)
    y = torch.tensor(np.concatenate([e[1] for e in fit]))
    dims = y.shape[1]
    # standardised inputs: displacements of a few millimetres and finger openings near 1 on one scale
    mean, std = x.mean(0), x.std(0) + 1e-6
    x = (x - mean) / std
    net = torch.nn.Sequential(torch.nn.Linear(x.shape[1], 512), torch.nn.ReLU(), torch.nn.Linear(512, 512),
                              torch.nn.ReLU(), torch.nn.Linear(512, dims * BINS))
    optimizer = torch.optim.Adam(net.parameters(), 1e-3)
    for _ in range(args.epochs):
        order = torch.randperm(len(x))
        for i in range(0, len(x), 256):
            batch = order[i:i + 256]
            loss = torch.nn.functional.cross_entropy(net(x[batch]).view(-1, BINS), y[batch].view(-1))
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()

    names = ["x", "y", "z", "grip"][:dims] if dims <= 4 else [f"a{i}" for i in range(dims)]
    what = "hand and object displacement" if args.objects else "hand displacement"
    print(f"idm-bound: an MLP on the true {what} and finger opening, steps t-{args.before}..t+"
          f"{args.after}, trained on {len(fit)} episodes of {len(train_tasks)} tasks ({len(x)} transitions)")
    print(f"{'task':<26} {'mode':<10} {'eps':>4} {'trans':>7} | " + " ".join(f"{n:>6}" for n in names) + "   mean")
    for mode, table in (("few-shot", few), ("zero-shot", zero_tasks)):
        pooled, weights = [], []
        for task in sorted(table):
            acc, n = accuracy_rows(net, table[task], mean, std)
            pooled.append(acc * n)
            weights.append(n)
            print(f"{task:<26} {mode:<10} {len(table[task]):>4} {n:>7} | " + " ".join(f"{a:6.3f}" for a in acc) +
                  f" {acc.mean():6.3f}")
        acc = np.sum(pooled, 0) / np.sum(weights)
        episodes = sum(len(v) for v in table.values())
        print(f"{'pooled':<26} {mode:<10} {episodes:>4} {int(np.sum(weights)):>7} | " +
              " ".join(f"{a:6.3f}" for a in acc) + f" {acc.mean():6.3f}")


if __name__ == "__main__":
    main()
