"""Shared fixtures: the checkout, the pmlab binary (PMLAB_BINARY, default
build/pmlab; tests that need it skip with a message when it is absent),
running it, and the recorded `pmlab sweep --describe --json`."""
import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
FIXTURES = pathlib.Path(__file__).resolve().parent / "fixtures"


def binary_path():
    p = pathlib.Path(os.environ.get("PMLAB_BINARY", "build/pmlab"))
    if not p.is_absolute() and not p.exists():
        p = ROOT / p
    return p.resolve()


@pytest.fixture(scope="session")
def pmlab():
    p = binary_path()
    if not p.exists():
        pytest.skip(f"{p} is absent (build pmlab, or set PMLAB_BINARY): skipping")
    return p


def run(cmd, check=True, **kw):
    """Runs cmd (a list) in the checkout, its output captured as text; a
    python3 -m pmlab... finds the package."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(ROOT / "plots")] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, cwd=ROOT, env=env,
                       **kw)
    if check:
        assert r.returncode == 0, f"{' '.join(map(str, cmd))}: exit {r.returncode}\n{r.stderr}"
    return r


@pytest.fixture
def pmlab_run(pmlab):
    return lambda *args, **kw: run([pmlab, *args], **kw)


MPIRUN = ROOT / "tests" / "mpirun"  # oversubscribed, unbound, root allowed


@pytest.fixture(scope="session")
def mpi(pmlab):
    """mpi(N, ARGS...): pmlab ARGS on N ranks under tests/mpirun. Open MPI is
    a required dependency (tests/install-deps installs it, CMake needs it),
    so a missing mpirun or pmlab-mpi.so fails the tests rather than skipping
    them."""
    assert shutil.which("mpirun"), "mpirun is absent: tests/install-deps installs openmpi-bin"
    assert (pmlab.parent / "pmlab-mpi.so").exists(), \
        f"{pmlab.parent}/pmlab-mpi.so is absent: build the pmlab-mpi target"
    return lambda n, *args, **kw: run([MPIRUN, "-np", str(n), pmlab, *args], **kw)


@pytest.fixture(scope="session")
def description():
    """The recorded description (tests/python/fixtures/describe.json)."""
    from pmlab import describe

    return describe.parse((FIXTURES / "describe.json").read_text())


@pytest.fixture(scope="session")
def live_description(pmlab):
    """pmlab's own description; skips where this build has no --describe yet."""
    from pmlab import describe

    try:
        return describe.load(pmlab)
    except describe.DescribeError as e:
        pytest.skip(f"no pmlab sweep --describe --json here: {e}")


def have_valgrind():
    return shutil.which("valgrind") is not None


def is_png(path):
    with open(path, "rb") as f:
        return f.read(8) == b"\x89PNG\r\n\x1a\n"


def sweep(pmlab, d, name, toml):
    """Runs a sweep config (its text) with its outputs in d."""
    config = pathlib.Path(d) / f"{name}.toml"
    config.write_text(toml)
    run([pmlab, "sweep", config, "--out", d])
