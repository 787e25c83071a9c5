"""The installed package (cmake --install, component python) imports from its install folder
and finds the scene library installed beside it, wherever the prefix is."""

import os
import shutil
import subprocess
import sys

import pytest

from conftest import BUILD_DIR, SOURCE_DIR

CMAKE = os.environ.get("IL_CMAKE") or shutil.which("cmake")

PROBE = "import interaction_landscapes as il; print(il.__file__); print(il.scene_library_dir())"


def probe(prefix, cwd):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "IL_SCENE_LIBRARY")}
    env["PYTHONPATH"] = os.path.join(prefix, "lib", "python3", "dist-packages")
    r = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=env,
                       cwd=cwd)
    assert r.returncode == 0, r.stderr
    return r.stdout.splitlines()


@pytest.mark.skipif(not CMAKE or not os.path.exists(os.path.join(BUILD_DIR, "cmake_install.cmake")),
                    reason="needs cmake and the build folder")
def test_installed_package_finds_the_installed_scene_library(tmp_path):
    prefix = tmp_path / "prefix"
    subprocess.run([CMAKE, "--install", BUILD_DIR, "--component", "python", "--prefix", prefix],
                   check=True, capture_output=True)
    package = prefix / "lib" / "python3" / "dist-packages" / "interaction_landscapes"
    assert (package / "__init__.py").exists() and (package / "_installed.py").exists()

    # Without an installed library the module keeps the compiled-in source folder...
    module, library = probe(prefix, tmp_path)
    assert module == str(package / "__init__.py")
    assert library == os.path.join(SOURCE_DIR, "scenes", "library")

    # ...and uses the installed one once it exists, after the tree moved elsewhere.
    moved = tmp_path / "moved"
    shutil.move(prefix, moved)
    installed = moved / "share" / "interaction_landscapes" / "scenes" / "library"
    installed.mkdir(parents=True)
    shutil.copy(os.path.join(SOURCE_DIR, "scenes", "library", "sweep_chair.json"), installed)
    module, library = probe(moved, tmp_path)
    assert library == str(installed)
