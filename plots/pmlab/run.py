"""The main job's driver (experiments/run is its front): builds pmlab, runs
the experiments asked for and writes results/<group>/ (one <experiment>.csv
each, its PNGs, report.md).

  python3 -m pmlab.run [--quick] [NAME...]   (PYTHONPATH=plots, from the checkout)

The experiments and groups are those of pmlab.experiments: the sweep
configs experiments/*.toml that name a group and the functions of
pmlab.runs. Outputs are written beside the results in a temporary
directory and renamed into place; it is removed when the run ends, however
it ends."""
import argparse
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import tempfile
import textwrap

from . import describe, experiments, reports
from .context import Context, Failed, cores, log


def listing(exps):
    """The help text's list of groups and experiments."""
    lines = ["NAME: an experiment, or a group of them (default: "
             f"{experiments.DEFAULT_GROUP}); each group writes to results/<group>/."]
    for group in experiments.groups(exps.values()):
        members = experiments.in_group(exps, group)
        lines.append("")
        lines.append(f"{group}{' (the default)' if group == experiments.DEFAULT_GROUP else ''}: "
                     + " ".join(e.name for e in members))
        for e in members:
            what = e.doc or ("sweep " + e.config.name if e.is_sweep else "")
            lines += textwrap.wrap(what, 78, initial_indent=f"  {e.name:<17} ",
                                   subsequent_indent=" " * 20)
    return "\n".join(lines)


def parser(exps):
    ap = argparse.ArgumentParser(
        prog="experiments/run", formatter_class=argparse.RawDescriptionHelpFormatter,
        description=textwrap.fill("Installs what is missing, builds, runs experiments and "
                                  "writes results/<group>/ (one <experiment>.csv each, its "
                                  "PNGs, report.md).", 78),
        epilog=listing(exps))
    ap.add_argument("--quick", action="store_true",
                    help="smaller sizes (a sweep's [quick] tables, pmlab sweep --quick)")
    ap.add_argument("--build", default="build", help="the CMake build directory (default: build)")
    ap.add_argument("names", nargs="*", metavar="NAME", help="experiments or groups")
    return ap


def selected(exps, names):
    """The experiments the names ask for, in order (a group: its members)."""
    groups = experiments.groups(exps.values())
    out = []
    for name in names or [experiments.DEFAULT_GROUP]:
        if name in groups:
            out += experiments.in_group(exps, name)
        elif name in exps:
            out.append(exps[name])
        else:
            print(f"experiments/run: unknown experiment '{name}' (known: "
                  + " ".join(groups + list(exps)) + ")", file=sys.stderr)
            sys.exit(2)
    return out


def run_experiment(ctx, e):
    if e.is_sweep:
        shards = 1
        if e.kind == "cachesim":  # the kind runs pmlab-cache-kernel under valgrind, one a core
            ctx.build_target("pmlab-cache-kernel")
            shards = cores()
        ctx.sweep(e.name, shards=shards, env=experiments.environment_of(e))
    else:
        e.run(ctx)


def main(argv=None):
    os.chdir(experiments.ROOT)
    exps = experiments.all_experiments()
    a = parser(exps).parse_args(argv)
    todo = selected(exps, a.names)

    packages = sorted({p for e in todo for p in e.packages})
    try:
        subprocess.run(["tests/install-deps", *packages], check=True)
        subprocess.run(["cmake", "-S", ".", "-B", a.build, "-DCMAKE_BUILD_TYPE=Release"],
                       stdout=subprocess.DEVNULL, check=True)
        subprocess.run(["cmake", "--build", a.build, f"-j{cores()}", "--target", "pmlab"], check=True)
    except subprocess.CalledProcessError as e:
        sys.exit(e.returncode)

    os.makedirs("results", exist_ok=True)
    tmp = os.path.relpath(tempfile.mkdtemp(prefix=".tmp.", dir="results"))
    ctx = Context(".", a.build, a.quick, tmp)
    # A terminated run ends as an interrupted one does: its shards stopped, tmp removed.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(128 + signal.SIGTERM))
    try:
        for e in todo:
            log(e.name)
            ctx.out = pathlib.Path("results") / e.group
            os.makedirs(ctx.out, exist_ok=True)
            run_experiment(ctx, e)
        done = {e.group for e in todo}
        for group in experiments.groups(exps.values()):
            if group in done and group in reports.groups():
                ctx.out = pathlib.Path("results") / group
                experiments.prepare_report(ctx, group)
                reports.write(group, str(ctx.out))
                log(f"wrote results/{group}/report.md")
    except Failed as e:
        log(str(e))
        sys.exit(e.code)
    except describe.DescribeError as e:
        log(str(e))
        sys.exit(1)
    except KeyboardInterrupt:
        sys.exit(130)
    finally:
        ctx.stop_children()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
