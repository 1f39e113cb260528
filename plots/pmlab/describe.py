"""What `pmlab sweep --describe --json` says about the sweep kinds: each
kind's parameters with their type, default, role (build or query) and doc,
and the parameters common to every kind. The Python side takes the sweep's
roles and defaults from here, never from a copy of its own.

The JSON: {"kinds": [{"name": "scene", "description": "...", "params":
[{"name": "photons", "type": "int", "default": 20000, "cli_default": 100000,
"role": "build", "doc": "..."}, ...]}, ...], "common": [{"name":
"repetitions", ...}, ...]} (cli_default only where the CLI's default
differs)."""
import json
import subprocess


class DescribeError(RuntimeError):
    pass


def load(pmlab):
    """The description from the pmlab binary at path `pmlab`."""
    cmd = [str(pmlab), "sweep", "--describe", "--json"]
    try:
        r = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as e:
        raise DescribeError(f"{' '.join(cmd)}: {e}") from e
    if r.returncode != 0:
        raise DescribeError(f"{' '.join(cmd)} failed (exit {r.returncode}): {r.stderr.strip()}")
    try:
        return parse(r.stdout)
    except ValueError as e:
        raise DescribeError(f"{' '.join(cmd)}: {e}") from e


def parse(text):
    """The description from its JSON text, checked for what this package reads."""
    d = json.loads(text)
    if not isinstance(d, dict) or not isinstance(d.get("kinds"), list):
        raise ValueError("no \"kinds\" list")
    for k in d["kinds"]:
        for p in k.get("params", []):
            if p.get("role") not in ("build", "query"):
                raise ValueError(f"kind {k.get('name')}: {p.get('name')}: role {p.get('role')!r}")
    return d


def kinds(description):
    return [k["name"] for k in description["kinds"]]


def params(description, kind):
    """{name: parameter} of a kind: the common parameters, then its own
    (which take precedence)."""
    for k in description["kinds"]:
        if k["name"] == kind:
            out = {p["name"]: p for p in description.get("common", [])}
            out.update({p["name"]: p for p in k.get("params", [])})
            return out
    raise KeyError(f"no sweep kind {kind!r} (known: {', '.join(kinds(description))})")


def roles(description, kind):
    """{name: "build" or "query"} of a kind's parameters."""
    return {name: p["role"] for name, p in params(description, kind).items()}


def build_params(description, kind):
    """The names of a kind's build parameters."""
    return {name for name, role in roles(description, kind).items() if role == "build"}
