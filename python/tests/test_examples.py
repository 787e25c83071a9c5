"""The example scripts run as a user runs them."""

import os
import subprocess
import sys

import numpy as np

from conftest import EXAMPLES


def run_example(name, *args):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, os.path.join(EXAMPLES, name), *map(str, args)],
                          capture_output=True, text=True, env=env, timeout=120)


def test_dataset_mds_writes_a_picture(seating, tmp_path):
    png = tmp_path / "seating.png"
    r = run_example("dataset_mds.py", seating, "-o", png)
    assert r.returncode == 0, r.stderr
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000
    import matplotlib.image

    pixels = matplotlib.image.imread(png)
    assert pixels.shape[0] > 400 and pixels.shape[1] > 500
    # Points in three colours besides the white page and black text.
    colours = {tuple(np.round(p[:3], 1)) for p in pixels.reshape(-1, pixels.shape[2])}
    assert len(colours) > 10


def test_dataset_mds_reports_errors_in_one_line(tmp_path):
    r = run_example("dataset_mds.py", tmp_path, "-o", tmp_path / "x.png")
    assert r.returncode == 1
    assert r.stderr.strip() == (f"dataset_mds: error: {tmp_path / 'index.jsonl'}: cannot open "
                                f"(is {tmp_path} a dataset?)")
    assert not (tmp_path / "x.png").exists()


def test_vortex_driver_example_runs(tmp_path):
    r = run_example("vortex_driver.py", "-o", tmp_path / "vortex")
    assert r.returncode == 0, r.stderr
    assert "run_pipeline:" in r.stdout and (tmp_path / "vortex" / "signature.sig").exists()
