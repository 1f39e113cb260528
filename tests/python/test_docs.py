"""docs/: the generated blocks (--help, --describe) are what the binary
prints now, and every relative link and anchor resolves."""
from conftest import ROOT, run


def test_generated_blocks_are_current(pmlab):
    r = run(["/usr/bin/python3", ROOT / "docs" / "generate", "--check", pmlab], check=False)
    assert r.returncode == 0, r.stdout + r.stderr + "\n(run docs/generate to refresh them)"


def test_links_resolve():
    run(["/usr/bin/python3", ROOT / "docs" / "check-links", ROOT])
