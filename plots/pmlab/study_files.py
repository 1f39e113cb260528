"""What the studies that are not sweep configs share (experiments/accuracy.toml,
experiments/libraries.toml): reading one with its [quick] table, writing
the sweep configs they expand into, and the scenes beyond the built-ins
(experiments/scenes/NAME.toml over ../shared/scenes)."""
import os
import pathlib
import shutil
import sys
import tomllib


def merge(into, over):
    for key, v in over.items():
        if isinstance(v, dict) and isinstance(into.get(key), dict):
            merge(into[key], v)
        else:
            into[key] = v


def load(path, quick):
    """The study, its [quick] table merged over it when quick."""
    with open(path, "rb") as f:
        study = tomllib.load(f)
    if quick:
        merge(study, study.get("quick", {}))
    return study


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r}")


def shared_dir(ctx):
    """../shared beside the checkout, or PMLAB_SHARED."""
    return pathlib.Path(os.environ.get("PMLAB_SHARED") or (ctx.root.resolve().parent / "shared"))


def scene_spec(ctx, name):
    """What pmlab loads for a scene: experiments/scenes/NAME.toml written to
    OUT/scenes/ with @SHARED@ replaced (beside copies of the .obj and .mtl
    files it names), None when ../shared is absent; else the name, one of
    pmlab's built-ins."""
    scenes = ctx.root / "experiments" / "scenes"
    if not (scenes / f"{name}.toml").exists():
        return name
    shared = shared_dir(ctx)
    if not (shared / "scenes").is_dir():
        print(f"experiments/run: {shared}/scenes is absent: skipping the scene {name}",
              file=sys.stderr)
        return None
    os.makedirs(ctx.out / "scenes", exist_ok=True)
    for f in sorted(scenes.iterdir()):
        if f.suffix in (".obj", ".mtl"):
            shutil.copy(f, ctx.out / "scenes" / f.name)
    text = (scenes / f"{name}.toml").read_text().replace("@SHARED@", str(shared))
    (ctx.out / "scenes" / f"{name}.toml").write_text(text)
    return str(ctx.out / "scenes" / f"{name}.toml")


def write_sweep_config(path, name, kind, repetitions, description, fixed, axes, build_params):
    """PATH: a pmlab sweep config of KIND. An axis of a build parameter
    (build_params: the kind's, from pmlab sweep --describe's roles) goes to
    [build], any other to [query]."""
    build = {k: v for k, v in axes.items() if k in build_params}
    query = {k: v for k, v in axes.items() if k not in build_params}
    text = [f'name = "{name}"', f'kind = "{kind}"', f"repetitions = {repetitions}",
            f"description = {toml_value(description)}", "", "[fixed]"]
    text += [f"{k} = {toml_value(v)}" for k, v in fixed.items()]
    for table, entries in (("build", build), ("query", query)):
        if entries:
            text += ["", f"[{table}]"] + [f"{k} = {toml_value(v)}" for k, v in entries.items()]
    with open(path, "w") as f:
        f.write("\n".join(text) + "\n")
