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


def probe(site, cwd, **extra):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "IL_SCENE_LIBRARY")}
    env["PYTHONPATH"] = str(site)
    env.update(extra)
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
    # <prefix>/lib/python3/dist-packages/interaction_landscapes by default (the glob also
    # finds it where IL_PYTHON_INSTALL_DIR put it under the prefix)
    found = list(prefix.glob("**/python3/dist-packages/interaction_landscapes/_installed.py"))
    assert len(found) == 1, found
    package = found[0].parent
    assert (package / "__init__.py").exists()
    site = package.parent

    # Without an installed library the module keeps the compiled-in source folder...
    module, library = probe(site, tmp_path)
    assert module == str(package / "__init__.py")
    assert library == os.path.join(SOURCE_DIR, "scenes", "library")

    # ...and uses the installed one once it exists, after the tree moved elsewhere.
    moved = tmp_path / "moved"
    shutil.move(prefix, moved)
    installed = moved / "share" / "interaction_landscapes" / "scenes" / "library"
    installed.mkdir(parents=True)
    shutil.copy(os.path.join(SOURCE_DIR, "scenes", "library", "sweep_chair.json"), installed)
    module, library = probe(moved / site.relative_to(prefix), tmp_path)
    assert library == str(installed)
    # A library named by the user wins.
    module, library = probe(moved / site.relative_to(prefix), tmp_path,
                            IL_SCENE_LIBRARY=str(tmp_path))
    assert library == str(tmp_path)
