"""Shared fixtures: the `landscape` CLI and the runs the tests compare the module with.

ctest sets IL_LANDSCAPE_BIN (the binary's target path), IL_SOURCE_DIR and IL_BUILD_DIR;
run by hand, they default to this checkout and its build/ folder. Everything is written
under pytest's tmp folders.
"""

import json
import os
import subprocess
import sys

import pytest

SOURCE_DIR = os.environ.get(
    "IL_SOURCE_DIR", os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
BUILD_DIR = os.environ.get("IL_BUILD_DIR", os.path.join(SOURCE_DIR, "build"))
LANDSCAPE = os.environ.get("IL_LANDSCAPE_BIN", os.path.join(BUILD_DIR, "bin", "landscape"))
EXAMPLES = os.path.join(SOURCE_DIR, "python", "examples")
if EXAMPLES not in sys.path:
    sys.path.insert(0, EXAMPLES)


def landscape(*args, check=True):
    """Runs the CLI; returns the CompletedProcess (text)."""
    r = subprocess.run([LANDSCAPE, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"landscape {' '.join(map(str, args))} failed: {r.stderr}")
    return r


def cli_error(*args):
    """The one-line message of a CLI error (without the `landscape: error: ` prefix)."""
    r = landscape(*args, check=False)
    assert r.returncode == 1, r.stderr
    line = r.stderr.strip().splitlines()[-1]
    prefix = "landscape: error: "
    assert line.startswith(prefix), line
    return line[len(prefix):]


@pytest.fixture(scope="session")
def cli_sweep(tmp_path_factory):
    """`landscape run sweep_chair --seed 3 --no-visuals` and `--seed 4`: their folders."""
    root = tmp_path_factory.mktemp("cli_sweep")
    out = {}
    for seed in (3, 4):
        out[seed] = root / f"seed{seed}"
        landscape("run", "sweep_chair", "-o", out[seed], "--seed", seed, "--no-visuals", "-q")
    return out


@pytest.fixture(scope="session")
def seating(tmp_path_factory):
    """The seating demo dataset (9 items, ~3 s) with the CLI's embed, retrieve and predict
    outputs under DS/analysis."""
    ds = tmp_path_factory.mktemp("datasets") / "seating"
    landscape("dataset", os.path.join(SOURCE_DIR, "scenes", "datasets", "seating.json"),
              "-o", ds, "-q")
    for command in ("embed", "retrieve", "predict"):
        landscape(command, ds, "-q")
    return ds


@pytest.fixture(scope="session")
def sweep_scene_dict():
    with open(os.path.join(SOURCE_DIR, "scenes", "library", "sweep_chair.json")) as f:
        return json.load(f)
