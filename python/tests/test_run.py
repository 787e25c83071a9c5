"""run_scene: scene files, library names and dicts; threads, progress, the GIL, errors."""

import json
import threading
import time

import pytest

import interaction_landscapes as il
from conftest import cli_error


@pytest.fixture(scope="module")
def sweep3():
    return il.run_scene("sweep_chair", seed=3)


def test_a_dict_runs_as_the_file_does(sweep3, sweep_scene_dict):
    assert il.run_scene(sweep_scene_dict, seed=3) == sweep3  # hash included


def test_thread_count_does_not_change_the_bits(sweep3):
    assert il.run_scene("sweep_chair", seed=3, threads=1) == sweep3
    with pytest.raises(il.ConfigError, match="threads must be >= 1"):
        il.run_scene("sweep_chair", threads=0)


def test_scene_seed_is_the_default(sweep_scene_dict):
    sig = il.run_scene(il.resolve_scene("sweep_chair"))
    assert sig.seed == sweep_scene_dict["seed"] == 1


def test_dict_paths_resolve_against_the_current_folder(tmp_path, monkeypatch, sweep_scene_dict):
    # A box as an OBJ file next to the working folder, named relatively.
    (tmp_path / "box.obj").write_text(
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
        "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n"
        "f 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n")
    monkeypatch.chdir(tmp_path)
    scene = dict(sweep_scene_dict, name="box_sweep", object={"mesh": "box.obj"})
    scene["capture"] = {"dt_seconds": 0.025, "duration_seconds": 1.0}
    sig = il.run_scene(scene)
    assert sig.name == "box_sweep" and sig.stats["frames"] == 41
    scene["object"] = {"mesh": "nope.obj"}
    with pytest.raises(il.IoError) as e:
        il.run_scene(scene)
    assert str(e.value) == f"<dict>: /object/mesh: {tmp_path / 'nope.obj'}: no such file"


def test_progress_reports_each_stage():
    seen = []
    il.run_scene("sweep_chair", progress=lambda stage, fraction: seen.append((stage, fraction)))
    stages = [s for i, (s, _) in enumerate(seen) if i == 0 or seen[i - 1][0] != s]
    assert stages == ["sensors", "capture", "encode"]
    assert all(0.0 <= f <= 1.0 for _, f in seen)
    assert seen[-1] == ("encode", 1.0)
    assert sum(1 for s, _ in seen if s == "capture") > 100  # once per capture step


def test_an_exception_in_progress_stops_the_run():
    class Stop(Exception):
        pass

    def progress(stage, fraction):
        if stage == "capture" and fraction > 0.5:
            raise Stop(stage)

    with pytest.raises(Stop):
        il.run_scene("sweep_chair", progress=progress)


def test_the_gil_is_released_while_cpp_runs():
    done = threading.Event()
    result = {}

    def work():
        start = time.perf_counter()
        result["sig"] = il.run_scene("sweep_chair", seed=3)
        result["seconds"] = time.perf_counter() - start
        done.set()

    thread = threading.Thread(target=work)
    stamps = [time.perf_counter()]
    thread.start()
    ticks = 0
    while not done.is_set():  # runs only while the other thread does not hold the GIL
        ticks += 1
        if ticks % 1000 == 0:
            stamps.append(time.perf_counter())
    thread.join()
    stamps.append(time.perf_counter())
    assert result["sig"].stats["frames"] == 161
    # A run that kept the GIL would stop this loop for the whole run (~0.5 s); released, the
    # loop only waits for the progress callbacks' brief turns with the GIL.
    longest_gap = max(b - a for a, b in zip(stamps, stamps[1:]))
    assert longest_gap < 0.5 * result["seconds"], (longest_gap, result["seconds"])


def test_errors_are_the_cli_messages(tmp_path, sweep_scene_dict):
    bad = dict(sweep_scene_dict)
    bad["capture"] = {"dt_seconds": -1, "duration_seconds": 4.0}
    file = tmp_path / "bad.json"
    file.write_text(json.dumps(bad))
    with pytest.raises(il.ConfigError) as e:
        il.run_scene(file)
    assert str(e.value) == cli_error("run", file, "-o", tmp_path / "out")
    assert isinstance(e.value, ValueError)

    with pytest.raises(il.IoError) as e:
        il.run_scene("no_such_scene")
    assert str(e.value) == cli_error("run", "no_such_scene", "-o", tmp_path / "out")

    (tmp_path / "broken.json").write_text("{ not json")
    with pytest.raises(il.IoError) as e:
        il.run_scene(tmp_path / "broken.json")
    assert str(e.value) == cli_error("run", tmp_path / "broken.json", "-o", tmp_path / "out")

    unknown = dict(sweep_scene_dict, drivers=[{"type": "vortex"}])
    with pytest.raises(il.ConfigError, match=r"<dict>: /drivers/0/type is 'vortex' \(valid: "
                                             r"rigid, replay, sph, skinned\)"):
        il.run_scene(unknown)
    with pytest.raises(TypeError):
        il.run_scene(42)
    with pytest.raises(ValueError):  # NaN is not JSON
        il.run_scene(dict(sweep_scene_dict, seed=float("nan")))


def test_library_helpers():
    assert il.resolve_scene("sweep_chair").endswith("scenes/library/sweep_chair.json")
    assert il.scene_library_dir().endswith("scenes/library")
