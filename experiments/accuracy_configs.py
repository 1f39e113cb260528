#!/usr/bin/python3
"""Expands experiments/accuracy.toml for one scene (experiments/run accuracy).

  accuracy_configs.py [--quick] STUDY.toml settings [SCENE]
      prints the scene list and the sample and reference settings (SCENE's
      own where it has them) and the base configuration as shell
      assignments (scenes=(...), base_photons=..., samples_n=...,
      reference_paths=...).
  accuracy_configs.py [--quick] STUDY.toml configs NAME SCENE REFERENCE OUT_DIR
      writes OUT_DIR/accuracy_NAME_STUDY.toml for every study (SCENE: the
      spec pmlab loads, REFERENCE: the scene's reference CSV) and prints the
      config names, one a line.
  accuracy_configs.py join DIR NAME CONFIG...
      joins the sweeps' DIR/CONFIG.csv into DIR/NAME.csv with a `study`
      column (the part of CONFIG after its last _), removing them, and moves
      each DIR/CONFIG.json to DIR/NAME_STUDY.json."""
import csv
import os
import shlex
import sys
import tomllib

from quick_config import value  # TOML values, written as quick_config writes them

# The scene kind's build parameters (src/sweep_scene.cpp, scene_sweep_params):
# an axis of these goes to [build], any other to [query].
BUILD_PARAMS = {"repetitions", "scene", "photons", "seed", "maps", "alpha", "seams",
                "min_photons", "index", "threads"}


def merge(into, over):
    for key, v in over.items():
        if isinstance(v, dict) and isinstance(into.get(key), dict):
            merge(into[key], v)
        else:
            into[key] = v


def load(path, quick):
    with open(path, "rb") as f:
        study = tomllib.load(f)
    if quick:
        merge(study, study.get("quick", {}))
    return study


def settings(study, scene=None):
    """Shell assignments: the scene list, the [base] values, and the
    [samples] and [reference] values with the scene's own table (e.g.
    [reference.cornell]) over them."""
    lines = ["scenes=(" + " ".join(shlex.quote(s) for s in study["scenes"]) + ")"]
    for table in ("base", "samples", "reference"):
        values = {k: v for k, v in study[table].items() if not isinstance(v, dict)}
        values.update(study[table].get(scene, {}))
        for key, v in values.items():
            lines.append(f"{table}_{key}={shlex.quote(str(v))}")
    return "\n".join(lines)


def configs(study, name, scene, reference, out_dir):
    names = []
    for sname, axes in study["study"].items():
        axes = dict(axes)
        fixed = dict(study["base"])
        fixed.update(axes.pop("fixed", {}))
        for key in axes:
            fixed.pop(key, None)
        fixed.update(scene=scene, reference=reference)
        repetitions = fixed.pop("repetitions")
        build = {k: v for k, v in axes.items() if k in BUILD_PARAMS}
        query = {k: v for k, v in axes.items() if k not in BUILD_PARAMS}
        config = f"accuracy_{name}_{sname}"
        text = [f'name = "{config}"', 'kind = "scene"', f"repetitions = {repetitions}",
                f'description = "speed against error on {name}: {sname}"', "", "[fixed]"]
        text += [f"{k} = {value(v)}" for k, v in fixed.items()]
        for table, entries in (("build", build), ("query", query)):
            if entries:
                text += ["", f"[{table}]"] + [f"{k} = {value(v)}" for k, v in entries.items()]
        with open(os.path.join(out_dir, config + ".toml"), "w") as f:
            f.write("\n".join(text) + "\n")
        names.append(config)
    return names


def join(d, name, configs):
    path = os.path.join(d, name + ".csv")
    with open(path + ".tmp", "w", newline="") as f:
        w = None
        for config in configs:
            study = config.rsplit("_", 1)[-1]
            with open(os.path.join(d, config + ".csv"), newline="") as g:
                for row in csv.DictReader(g):
                    if w is None:
                        w = csv.DictWriter(f, ["study"] + list(row))
                        w.writeheader()
                    w.writerow(dict(row, study=study))
            os.replace(os.path.join(d, config + ".json"), os.path.join(d, f"{name}_{study}.json"))
    os.replace(path + ".tmp", path)
    for config in configs:
        os.remove(os.path.join(d, config + ".csv"))


def main():
    args = sys.argv[1:]
    if len(args) >= 3 and args[0] == "join":
        return join(args[1], args[2], args[3:])
    quick = bool(args) and args[0] == "--quick"
    if quick:
        args = args[1:]
    if len(args) in (2, 3) and args[1] == "settings":
        print(settings(load(args[0], quick), *args[2:]))
    elif len(args) == 6 and args[1] == "configs":
        print("\n".join(configs(load(args[0], quick), *args[2:])))
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()
