"""tests/check-layers: an include that goes up a layer, or names no layer,
fails; the repository's own tree passes."""
import os
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SCRIPT = os.path.join(ROOT, "tests", "check-layers")


def run(root):
    return subprocess.run([sys.executable, SCRIPT, str(root)], capture_output=True, text=True)


def tree(tmp_path, files):
    for path, text in files.items():
        p = tmp_path / path
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return tmp_path


def test_the_repository_keeps_its_layers():
    r = run(ROOT)
    assert r.returncode == 0, r.stderr


def test_downward_and_same_layer_includes_pass(tmp_path):
    root = tree(tmp_path, {
        "src/base/vec3.h": "",
        "indexes/index.h": '#include "base/vec3.h"\n',
        "src/photon/map.cpp": '#include "indexes/index.h"\n#include "photon/map.h"\n',
        "src/photon/map.h": '#include <vector>\n#include "base/vec3.h"\n',
    })
    assert run(root).returncode == 0


def test_an_upward_include_fails_naming_file_and_line(tmp_path):
    root = tree(tmp_path, {
        "src/base/csv.h": '#pragma once\n#include "indexes/index.h"\n',
        "indexes/index.h": "",
    })
    r = run(root)
    assert r.returncode == 1
    assert 'src/base/csv.h:2: base includes "indexes/index.h" from indexes' in r.stderr


def test_an_index_including_the_scene_fails(tmp_path):
    root = tree(tmp_path, {"indexes/embree.cpp": '#include "scene/embree_scene.h"\n'})
    r = run(root)
    assert r.returncode == 1 and "from scene, a higher layer" in r.stderr


def test_an_include_without_its_layer_fails(tmp_path):
    root = tree(tmp_path, {"src/scene/mesh.cpp": '#include "mesh.h"\n'})
    r = run(root)
    assert r.returncode == 1 and "does not name its layer" in r.stderr
