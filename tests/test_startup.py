"""What a cold `texlab shot` loads: the one technique asked for and the GPU renderer, nothing
that other techniques, the CPU reference or the window need (their imports are most of a
cold start's time beyond numpy, Pillow and moderngl; `texlab bench --only startup` times
it). Each check runs in a fresh process, as a user's command would."""

from __future__ import annotations

import json
import os
import subprocess
import sys

from app.techniques import NAMES, TECHNIQUES, get

from conftest import ROOT

SHOWN = "minification"
# Packages a single shot never needs: the reference renderer, the other layers' tools, the
# window and the optional extras.
NOT_LOADED = ("app.cpu", "app.meshfile", "app.tools", "app.lightmap", "app.split", "app.ui",
              "app.studio", "app.bench", "app.compare", "app.probe", "app.gallery",
              "glfw", "imgui_bundle", "trimesh", "jsonschema", "scipy", "xatlas", "embreex")


def _modules_after(code: str) -> set[str]:
    """sys.modules at the end of `code`, run in a fresh interpreter."""
    script = f"{code}\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                            env=dict(os.environ, PYTHONPATH=str(ROOT)), cwd=ROOT)
    assert result.returncode == 0, result.stderr
    return set(json.loads(result.stdout.strip().splitlines()[-1]))


def _loaded(modules: set[str], package: str) -> list[str]:
    return sorted(m for m in modules if m == package or m.startswith(package + "."))


def test_a_shot_imports_its_own_technique_and_no_other(gl, tmp_path):
    out = tmp_path / "shot.png"
    modules = _modules_after("from app.cli import main\nassert main(['shot', '--technique', "
                             f"'{SHOWN}', '--size', '32x20', '-o', {str(out)!r}]) == 0")
    assert out.exists()
    assert f"app.techniques.{SHOWN}" in modules and "app.gpu.renderer" in modules
    others = [f"app.techniques.{name.replace('-', '_')}" for name in NAMES if name != SHOWN]
    assert [m for m in others if m in modules] == []
    assert [m for package in NOT_LOADED for m in _loaded(modules, package)] == []


def test_the_registry_names_its_techniques_without_importing_them():
    modules = _modules_after("from app.techniques import TECHNIQUES, get\n"
                             "names = TECHNIQUES.names\nassert len(TECHNIQUES) == len(names)\n"
                             f"get('{SHOWN}'); get('5')")
    assert [m for m in modules if m.startswith("app.techniques.")
            and m.removeprefix("app.techniques.") not in ("base", "tolerances", SHOWN)] == []
    assert _loaded(modules, "app.cpu") == []


def test_names_get_and_iteration_agree():
    assert TECHNIQUES.names == NAMES == tuple(t.name for t in TECHNIQUES)
    for number, technique in enumerate(TECHNIQUES, start=1):
        assert get(technique.name) is technique is get(str(number))
