"""The reports: results/<group>/report.md from what the group's experiments
wrote there. Each group module registers its opening (@head) and its
sections (@section, named by the experiment whose outputs it reads, in the
report's order); a section is written when its experiment's output is in
the folder (NAME.csv unless it says otherwise), whole, or not at all.

  python3 -m pmlab.reports GROUP DIR   writes DIR/report.md"""
import os
import sys

from ..markdown import write_report

_HEADS = {}  # group: head(d) -> [parts]
_SECTIONS = {}  # group: [(names, present(d), section(d) -> text)]


def head(group):
    def register(f):
        _HEADS[group] = f
        _SECTIONS.setdefault(group, [])
        return f
    return register


def section(group, name, needs=None, also=()):
    """Registers section(d) for experiment `name`. needs: a file name in DIR
    (default NAME.csv) or a function of DIR saying whether the section is
    there. also: the other experiments whose outputs the section reads when
    they are there."""
    if needs is None:
        needs = name + ".csv"
    present = needs if callable(needs) else (lambda d, f=needs: os.path.exists(os.path.join(d, f)))

    def register(f):
        _SECTIONS.setdefault(group, []).append(((name, *also), present, f))
        return f
    return register


def groups():
    """The groups with a report, in registration order."""
    return list(_HEADS)


def section_names(group):
    """The experiments the group's sections read, in the report's order."""
    return [name for names, _, _ in _SECTIONS.get(group, []) for name in names]


def write(group, d):
    """d/report.md for the group."""
    parts = list(_HEADS[group](d))
    for _, present, f in _SECTIONS[group]:
        if present(d):
            parts.append(f(d))
    write_report(d, parts)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2 or argv[0] not in _HEADS:
        sys.exit(__doc__.rstrip() + "\n  GROUP: " + " ".join(_HEADS))
    write(*argv)


# The groups, in the order their reports are written.
from . import paper, cache, accuracy, libraries, performance, scale  # noqa: E402,F401
