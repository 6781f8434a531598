"""Checks that an HDF5 file written by DemoGen has robomimic's layout, as h5py sees it.

usage: check_robomimic_layout.py FILE CAMERA HEIGHT WIDTH STATE_DIM ACTION_DIM NUM_DEMOS
Prints "layout OK" and exits 0, or prints what is wrong and exits 1.
"""
import json
import sys

import h5py
import numpy as np


def fail(message):
    print("robomimic layout check failed: " + message)
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def main():
    path, camera = sys.argv[1], sys.argv[2]
    height, width, state_dim, action_dim, num_demos = (int(v) for v in sys.argv[3:8])
    with h5py.File(path, "r") as f:
        # root attributes
        check(int(f.attrs["complete"]) == 1, "root attr 'complete' is not 1")
        for key in ("provenance", "demogen_version", "created"):
            check(key in f.attrs, "root attr '%s' missing" % key)
        check("data" in f, "no 'data' group")
        data = f["data"]

        # env_args as robomimic's EnvUtils reads it
        env_args = json.loads(data.attrs["env_args"])
        check(isinstance(env_args, dict), "env_args is not a JSON object")
        check(isinstance(env_args.get("env_name"), str), "env_args['env_name'] is not a string")
        check(env_args.get("type") == 2, "env_args['type'] is %r, not 2 (GYM_TYPE)" % env_args.get("type"))
        check(isinstance(env_args.get("env_kwargs"), dict), "env_args['env_kwargs'] is not a dict")

        # demos, sorted the way robomimic's scripts sort them
        demos = sorted(data.keys(), key=lambda name: int(name[5:]))
        check(demos == ["demo_%d" % i for i in range(num_demos)], "demo keys are %r" % demos)
        total = 0
        for name in demos:
            demo = data[name]
            n = int(demo.attrs["num_samples"])
            total += n
            for key in ("instruction", "task", "seed", "provenance"):
                check(key in demo.attrs, "%s: attr '%s' missing" % (name, key))
            check(isinstance(demo.attrs["instruction"], str), "%s: instruction is not a str" % name)
            check(demo["actions"].shape == (n, action_dim), "%s: actions shape %r" % (name, demo["actions"].shape))
            check(demo["actions"].dtype in (np.float32, np.float64), "%s: actions dtype %s" % (name, demo["actions"].dtype))
            actions = demo["actions"][()]
            check(np.all(np.abs(actions) <= 1.0), "%s: actions outside [-1, 1]" % name)
            check(demo["obs/state"].shape == (n, state_dim), "%s: obs/state shape %r" % (name, demo["obs/state"].shape))
            check(demo["next_obs/state"].shape == (n, state_dim), "%s: next_obs/state shape" % name)
            check(np.array_equal(demo["next_obs/state"][:-1], demo["obs/state"][1:]), "%s: next_obs is not obs shifted" % name)
            check(demo["states"].shape[0] == n, "%s: states rows" % name)
            image = demo["obs/%s_image" % camera]
            check(image.shape == (n, height, width, 3), "%s: image shape %r" % (name, image.shape))
            check(image.dtype == np.uint8, "%s: image dtype %s" % (name, image.dtype))
            check(image.chunks == (1, height, width, 3), "%s: image chunks %r" % (name, image.chunks))
            check(image.compression == "gzip" and image.shuffle, "%s: image not gzip+shuffle" % name)
            check(image[n - 1].shape == (height, width, 3), "%s: cannot read the last frame" % name)
            check(demo["rewards"].shape == (n,), "%s: rewards shape %r" % (name, demo["rewards"].shape))
            dones = demo["dones"][()]
            check(dones.shape == (n,) and dones.dtype == np.uint8, "%s: dones shape/dtype" % name)
            check(dones[-1] == 1 and dones.sum() == 1, "%s: dones is not 1 at the last step only" % name)
        check(int(data.attrs["total"]) == total, "data.attrs['total'] is %d, demos hold %d" % (int(data.attrs["total"]), total))

        # filter keys, decoded as robomimic's FileUtils does
        train = [elem.decode("utf-8") for elem in np.array(f["mask/train"][:])]
        valid = [elem.decode("utf-8") for elem in np.array(f["mask/valid"][:])]
        check(sorted(train + valid, key=lambda s: int(s[5:])) == demos, "mask/train + mask/valid != demos")
    print("layout OK: %d demos, %d samples" % (num_demos, total))


if __name__ == "__main__":
    main()
