"""Checks a frames file written by `demogen generate`, as h5py sees it: frames only, no actions.

usage: check_frames_layout.py FILE HEIGHT WIDTH NUM_DEMOS TASK
Prints "frames layout OK" and exits 0, or prints what is wrong and exits 1.
"""
import sys

import h5py
import numpy as np

# what a generated demo may hold: anything a learner could take actions or success from is refused
ALLOWED = {"frames", "pose_frames", "sampled_frames"}


def fail(message):
    print("frames layout check failed: " + message)
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def main():
    path = sys.argv[1]
    height, width, num_demos = (int(v) for v in sys.argv[2:5])
    task = sys.argv[5]
    with h5py.File(path, "r") as f:
        check(int(f.attrs["complete"]) == 1, "root attr 'complete' is not 1")
        check(f.attrs["content"] == "frames", "root attr 'content' is %r" % f.attrs.get("content"))
        check(f.attrs["provenance"].startswith("generated+"), "provenance is %r" % f.attrs["provenance"])
        names = []
        f.visit(names.append)
        for forbidden in ("actions", "obs", "states", "rewards", "dones", "successes"):
            check(not any(n.split("/")[-1] == forbidden for n in names), "the file holds '%s': %r" % (forbidden, names))
        data = f["data"]
        demos = sorted(data.keys(), key=lambda name: int(name[5:]))
        check(demos == ["demo_%d" % i for i in range(num_demos)], "demo keys are %r" % demos)
        total = 0
        for name in demos:
            demo = data[name]
            check(set(demo.keys()) <= ALLOWED, "%s holds %r" % (name, sorted(demo.keys())))
            for key in ("instruction", "task", "seed", "provenance", "num_frames", "fps"):
                check(key in demo.attrs, "%s: attr '%s' missing" % (name, key))
            check(demo.attrs["task"] == task, "%s: task is %r" % (name, demo.attrs["task"]))
            frames = demo["frames"]
            n = int(demo.attrs["num_frames"])
            total += n
            check(frames.shape == (n, height, width, 3), "%s: frames shape %r" % (name, frames.shape))
            check(frames.dtype == np.uint8, "%s: frames dtype %s" % (name, frames.dtype))
            check(frames[n - 1].std() > 0, "%s: the last frame is blank" % name)
            if "pose_frames" in demo:
                check(demo["pose_frames"].shape == frames.shape, "%s: pose_frames shape" % name)
            sampled = demo["sampled_frames"][()]
            check(sampled.ndim == 1 and len(sampled) > 0, "%s: sampled_frames %r" % (name, sampled))
            check(np.all(np.diff(sampled) > 0) and sampled[0] >= 0 and sampled[-1] < n, "%s: sampled_frames out of order or range" % name)
        check(int(data.attrs["total"]) == total, "data.attrs['total'] is %r, frames sum to %d" % (data.attrs["total"], total))
    print("frames layout OK")


if __name__ == "__main__":
    main()
