"""What an experiment runs in: the checkout, the build, the results
folder's temporary directory, --quick, and the programs it calls (pmlab,
the benchmark programs, cmake), each a subprocess that fails the run when
it fails."""
import json
import os
import pathlib
import shutil
import subprocess
import sys

from . import figures

PACKAGE_PATH = pathlib.Path(__file__).resolve().parents[1]  # plots/, what PYTHONPATH names


class Failed(Exception):
    """The run stops: a message and the exit status to stop with."""

    def __init__(self, message, code=1):
        super().__init__(message)
        self.code = code


def environment(cmd, extra=None):
    """The environment of a child: the one experiments/run's bash gave its
    children. That is the driver's own without the package's entry the front
    puts first in PYTHONPATH, and with _ set to the command as invoked, as
    bash sets it: cachegrind's counts (the cachesim kind) depend on the
    environment's size, so any other variable would change them."""
    env = dict(os.environ)
    parts = env.get("PYTHONPATH", "").split(os.pathsep)
    if parts[0] == str(PACKAGE_PATH):
        if parts[1:]:
            env["PYTHONPATH"] = os.pathsep.join(parts[1:])
        else:
            del env["PYTHONPATH"]
    env.update(extra or {})
    env["_"] = str(cmd[0])
    return env


def cores():
    return len(os.sched_getaffinity(0))


def log(text):
    print(f"experiments/run: {text}", file=sys.stderr, flush=True)


class Context:
    def __init__(self, root, build, quick, tmp):
        self.root = pathlib.Path(root)
        self.build = pathlib.Path(build)
        self.quick = quick
        self.tmp = pathlib.Path(tmp)  # beside the results: renames stay atomic
        self.out = None  # results/<group>/ of the experiment running
        self.children = []  # running sweep shards, stopped when the run ends early

    def binary(self, name):
        return self.build / name

    @property
    def pmlab(self):
        return self.binary("pmlab")

    def run(self, cmd, stdout=None, stderr=None, env=None, check=True):
        """Runs cmd (a list); stdout and stderr: None (inherited),
        subprocess.DEVNULL, or a path to write; env: variables to add.
        Raises Failed when it fails (check)."""
        cmd = [str(c) for c in cmd]
        files = []
        try:
            if isinstance(stdout, (str, os.PathLike)):
                stdout = open(stdout, "w")
                files.append(stdout)
            if isinstance(stderr, (str, os.PathLike)):
                stderr = open(stderr, "w")
                files.append(stderr)
            r = subprocess.run(cmd, stdout=stdout, stderr=stderr, env=environment(cmd, env),
                               cwd=self.root)
        finally:
            for f in files:
                f.close()
        if check and r.returncode != 0:
            raise Failed(f"{' '.join(cmd)}: failed (exit {status(r.returncode)})", status(r.returncode))
        return r

    def pmlab_run(self, *args, **kw):
        return self.run([self.pmlab, *args], **kw)

    def pmlab_json(self, *args):
        """pmlab's --json output of a command (its stderr dropped)."""
        return self.pmlab_json_of([str(self.pmlab), *map(str, args)])

    def pmlab_json_of(self, cmd):
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                           env=environment(cmd), cwd=self.root)
        if r.returncode != 0:
            raise Failed(f"{' '.join(cmd)}: failed (exit {status(r.returncode)})", status(r.returncode))
        return json.loads(r.stdout)

    def launched_json(self, ranks, *args):
        """pmlab's --json output of a command run on RANKS MPI ranks by
        tests/mpirun (oversubscribed, unbound, as root where needed): rank 0
        prints it."""
        return self.pmlab_json_of([str(self.root / "tests" / "mpirun"), "-np", str(ranks),
                                   str(self.pmlab), *map(str, args)])

    def build_target(self, target):
        self.run(["cmake", "--build", self.build, f"-j{cores()}", "--target", target],
                 stdout=subprocess.DEVNULL)

    def sweep(self, name, config=None, shards=1, env=None):
        """A sweep through pmlab sweep: experiments/NAME.toml (its [quick]
        applied with --quick), or the CONFIG given, its CSV to OUT/NAME.csv,
        its config to OUT/NAME.json, and its figure when it has one. With
        SHARDS > 1 the grid runs as that many processes at once (for
        single-threaded valgrind runs), their CSVs joined by pmlab sweep --join."""
        quick = ["--quick"] if self.quick and config is None else []
        config = config or self.root / "experiments" / f"{name}.toml"
        dirs = [self.tmp / f"{name}.{i}" for i in range(shards)]
        for i, d in enumerate(dirs):
            shutil.rmtree(d, ignore_errors=True)
            cmd = [str(self.pmlab), "sweep", str(config), *quick, "--shard", f"{i}/{shards}",
                   "--out", str(d)]
            self.children.append(subprocess.Popen(cmd, env=environment(cmd, env), cwd=self.root))
        rc = 0
        for p in self.children:
            p.wait()
            if p.returncode != 0:
                rc = status(p.returncode)
        self.children = []
        if rc:
            raise Failed(f"{name}: pmlab sweep failed (exit {rc})", rc)
        # A shard with no points writes nothing (pmlab sweep writes with the first row).
        written = [d for d in dirs if (d / f"{name}.csv").exists()]
        if not written:
            raise Failed(f"{name}: no shard wrote a row")
        if len(written) == 1:
            joined = written[0] / f"{name}.csv"
        else:
            # pmlab sweep --join: every point in exactly one shard, rows in point order.
            shutil.rmtree(self.tmp / f"{name}.joined", ignore_errors=True)
            self.run([str(self.pmlab), "sweep", str(config), *quick, "--out",
                      str(self.tmp / f"{name}.joined"), "--join",
                      *[str(d / f"{name}.csv") for d in written]], stdout=subprocess.DEVNULL)
            joined = self.tmp / f"{name}.joined" / f"{name}.csv"
        os.replace(written[0] / f"{name}.json", self.out / f"{name}.json")
        os.replace(joined, self.out / f"{name}.csv")
        figures.plot(name, self.out / f"{name}.csv", self.out / f"{name}.png")

    def stop_children(self):
        for p in self.children:
            if p.poll() is None:
                p.terminate()
        for p in self.children:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
        self.children = []


def status(returncode):
    """A child's exit status as a shell reports it (128 + N when signal N killed it)."""
    return 128 - returncode if returncode < 0 else returncode
