"""The experiments, found by name: the sweep experiments are the files
experiments/NAME.toml that declare a `group` (pmlab sweep runs them; their
[quick] tables hold the --quick sizes), the others are functions of
pmlab.runs registered with @experiment(group). A group's experiments write
to results/<group>/; its report (pmlab.reports) puts their sections in its
own order, which is also the order they run in (experiments without a
section of their own follow, by name).

Adding an experiment is one TOML file (or one registered function), plus,
where it needs them, a figure (pmlab.figures, by the experiment's name) and
a report section (pmlab.reports, by the same name)."""
import dataclasses
import inspect
import pathlib
import tomllib
from typing import Callable, Optional

ROOT = pathlib.Path(__file__).resolve().parents[2]  # the checkout: plots/pmlab/ is two below
DEFAULT_GROUP = "paper"


@dataclasses.dataclass
class Experiment:
    name: str
    group: str
    doc: str  # one line
    config: Optional[pathlib.Path] = None  # a sweep experiment's TOML
    kind: Optional[str] = None  # its sweep kind
    run: Optional[Callable] = None  # a registered experiment: run(ctx)
    packages: tuple = ()  # Debian packages it needs beyond tests/install-deps' own

    @property
    def is_sweep(self):
        return self.config is not None


_REGISTERED = {}


_SWEEP_ENVIRONMENT = {}  # group: f(experiment) -> {variable: value}
_BEFORE_REPORT = {}  # group: f(ctx)


def experiment(group, packages=()):
    """Registers a function run(ctx) as the experiment of its name in a
    group; its docstring's first paragraph describes it. packages: the
    Debian packages it needs that tests/install-deps does not install."""
    def register(f):
        if f.__name__ in _REGISTERED:
            raise ValueError(f"experiment {f.__name__} registered twice")
        doc = " ".join((inspect.getdoc(f) or "").split("\n\n")[0].split())
        _REGISTERED[f.__name__] = Experiment(f.__name__, group, doc, run=f, packages=tuple(packages))
        return f
    return register


def sweep_environment(group):
    """Registers f(experiment) -> {variable: value}: the environment the
    group's sweeps run with (on top of the driver's)."""
    def register(f):
        _SWEEP_ENVIRONMENT[group] = f
        return f
    return register


def environment_of(e):
    f = _SWEEP_ENVIRONMENT.get(e.group)
    return f(e) if f else {}


def before_report(group):
    """Registers f(ctx), run before the group's report is written (ctx.out
    is results/<group>/)."""
    def register(f):
        _BEFORE_REPORT[group] = f
        return f
    return register


def prepare_report(ctx, group):
    f = _BEFORE_REPORT.get(group)
    if f:
        f(ctx)


def sweep_experiments(root=ROOT):
    """{name: Experiment} of root/experiments/*.toml that declare a group."""
    out = {}
    for path in sorted((pathlib.Path(root) / "experiments").glob("*.toml")):
        with open(path, "rb") as f:
            config = tomllib.load(f)
        if "group" not in config:
            continue  # an example config, or the accuracy study's own file
        if config.get("name") != path.stem:
            raise ValueError(f"{path}: name = {config.get('name')!r}, not {path.stem!r} "
                             "(a sweep experiment is named by its file)")
        out[path.stem] = Experiment(path.stem, config["group"], config.get("description", ""),
                                    config=path, kind=config.get("kind"))
    return out


def all_experiments(root=ROOT):
    """{name: Experiment}, sweeps and registered functions, grouped and in
    each group's order."""
    from . import reports, runs  # noqa: F401  (registers the functions and the report sections)

    found = sweep_experiments(root)
    for name, e in _REGISTERED.items():
        if name in found:
            raise ValueError(f"{name} is both experiments/{name}.toml and a registered function")
        found[name] = e
    out = {}
    for group in groups(found.values()):
        order = reports.section_names(group)
        members = [e for e in found.values() if e.group == group]
        members.sort(key=lambda e: (order.index(e.name) if e.name in order else len(order), e.name))
        out.update((e.name, e) for e in members)
    return out


def groups(experiments):
    """The groups of these experiments: those with a report in the reports'
    order (the default group first), then the others by name."""
    from . import reports

    named = {e.group for e in experiments}
    ordered = [g for g in reports.groups() if g in named]
    return ordered + sorted(named - set(ordered))


def in_group(experiments, group):
    return [e for e in experiments.values() if e.group == group]
