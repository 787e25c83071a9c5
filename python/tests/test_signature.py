"""Signatures from Python against the CLI's files and `landscape compare` on the same inputs."""

import json
import pickle

import numpy as np
import pytest

import interaction_landscapes as il
from conftest import cli_error, landscape


@pytest.fixture(scope="module")
def sweep3():
    return il.run_scene("sweep_chair", seed=3)


def test_run_scene_is_bit_identical_to_the_cli(sweep3, cli_sweep, tmp_path):
    sweep3.save(tmp_path / "py.sig")
    sweep3.save(tmp_path / "py.sig.json")
    assert (tmp_path / "py.sig").read_bytes() == (cli_sweep[3] / "signature.sig").read_bytes()
    assert (tmp_path / "py.sig.json").read_bytes() == \
        (cli_sweep[3] / "signature.sig.json").read_bytes()


def test_run_scene_writes_what_the_cli_writes(cli_sweep, tmp_path):
    sig = il.run_scene("sweep_chair", seed=3, out=tmp_path / "out", visuals=False)
    names = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert names == ["run.json", "signature.sig", "signature.sig.json"]
    assert (tmp_path / "out" / "signature.sig").read_bytes() == \
        (cli_sweep[3] / "signature.sig").read_bytes()
    run = json.loads((tmp_path / "out" / "run.json").read_text())
    assert run["samples"] == sig.run["samples"] > 0
    assert set(sig.run["timings_seconds"]) == {"sensors", "capture", "encode", "write"}


def test_histograms_are_attribute_span_bin(sweep3, cli_sweep):
    h = sweep3.histograms
    assert h.shape == (6, 8, 16) and h.dtype == np.float64 and not h.flags.writeable
    doc = json.loads((cli_sweep[3] / "signature.sig.json").read_text())
    for k, span in enumerate(doc["spans"]):
        for a, name in enumerate(il.ATTRIBUTES):
            assert h[a, k].tolist() == span["histograms"][name]
    full = h[:, -1, :].sum(axis=1)
    assert np.allclose(full, 1.0)
    assert sweep3.span_end_times[-1] == pytest.approx(doc["spans"][-1]["end_time_seconds"])
    assert sweep3.span_samples.tolist() == [s["samples"] for s in doc["spans"]]


def test_properties_are_the_files(sweep3, cli_sweep):
    doc = json.loads((cli_sweep[3] / "signature.sig.json").read_text())
    assert sweep3.name == "sweep_chair" == doc["scene"]["name"]
    assert sweep3.hash == doc["scene"]["hash"]
    assert sweep3.seed == 3
    assert sweep3.settings == doc["settings"]
    assert sweep3.stats == doc["stats"]
    assert sweep3.settings["bins"] == 16


def test_load_and_save_both_formats(sweep3, cli_sweep, tmp_path):
    binary = il.Signature.load(cli_sweep[3] / "signature.sig")
    text = il.Signature.load(str(cli_sweep[3] / "signature.sig.json"))
    assert binary == text == sweep3
    assert sweep3 != "sweep_chair" and not (sweep3 == 3)
    assert binary.run is None and sweep3.run is not None
    # The format is told by content on reading, chosen by name (or format=) on writing.
    sweep3.save(tmp_path / "binary.json", format="binary")
    assert (tmp_path / "binary.json").read_bytes()[:5] == b"ILSIG"
    assert il.Signature.load(tmp_path / "binary.json") == sweep3
    with pytest.raises(il.ConfigError, match="name a .sig.json"):
        sweep3.save(tmp_path / "signature.txt")
    assert il.Signature.from_json(sweep3.to_json()) == sweep3
    assert pickle.loads(pickle.dumps(sweep3)) == sweep3


def cli_distance(a, b, *options):
    return landscape("compare", a, b, *options).stdout.splitlines()


@pytest.mark.parametrize("weights,options,span", [
    (None, [], -1),
    ({"dilatation": 3, "orientation": 0.5}, ["--weights", "dilatation=3,orientation=0.5"], -1),
    (None, ["--span", "2"], 2),
])
def test_distance_agrees_with_landscape_compare(cli_sweep, weights, options, span):
    a, b = (il.Signature.load(cli_sweep[s] / "signature.sig") for s in (3, 4))
    lines = cli_distance(cli_sweep[3] / "signature.sig", cli_sweep[4] / "signature.sig",
                         *options, "--detail")
    d = il.distance(a, b, weights=weights, span=span)
    assert "%.9g" % d == lines[0]
    assert d > 0
    detail = il.distance_detail(a, b, span=span)
    assert list(detail) == list(il.ATTRIBUTES)
    for name, line in zip(il.ATTRIBUTES, lines[1:]):
        fields = line.split()
        assert fields[0] == name and fields[3] == "%.6f" % detail[name]
    w = dict(il.DEFAULT_WEIGHTS, **(weights or {}))
    assert d == pytest.approx(sum(w[n] * detail[n] for n in il.ATTRIBUTES) / 6, abs=1e-15)


def test_weights_as_sequence_and_file(cli_sweep, tmp_path):
    a, b = (il.Signature.load(cli_sweep[s] / "signature.sig") for s in (3, 4))
    w = [1, 2, 0.5, 1, 0.5, 2]
    assert il.distance(a, b, weights=w) == il.distance(a, b)
    file = tmp_path / "weights.json"
    file.write_text(json.dumps({"format": "il-attribute-weights", "version": 1,
                                "weights": dict(zip(il.ATTRIBUTES, [1, 1, 1, 1, 1, 3]))}))
    line = cli_distance(cli_sweep[3] / "signature.sig", cli_sweep[4] / "signature.sig",
                        "--weights-file", file)[0]
    assert "%.9g" % il.distance(a, b, weights=file) == line
    with pytest.raises(il.ConfigError, match="unknown attribute 'speed'"):
        il.distance(a, b, weights={"speed": 1})
    with pytest.raises(il.ConfigError, match="weights/dilatation must be finite and >= 0"):
        il.distance(a, b, weights={"dilatation": -1})
    with pytest.raises(il.ConfigError, match="6 values"):
        il.distance(a, b, weights=[1, 2])


def test_errors_carry_the_cli_messages(cli_sweep, sweep_scene_dict, tmp_path):
    a = il.Signature.load(cli_sweep[3] / "signature.sig")
    scene = dict(sweep_scene_dict)
    scene["landscape"] = {"encoder": {"bins": 8}}
    il.run_scene(scene, seed=3, out=tmp_path / "bins8", visuals=False)
    b = il.Signature.load(tmp_path / "bins8" / "signature.sig")
    message = cli_error("compare", cli_sweep[3] / "signature.sig", tmp_path / "bins8" / "signature.sig")
    with pytest.raises(il.IncompatibleError) as e:
        il.distance(a, b)
    assert str(e.value) == message
    assert isinstance(e.value, il.Error) and isinstance(e.value, ValueError)
    with pytest.raises(il.IncompatibleError):
        il.distance_detail(a, b)

    missing = tmp_path / "missing.sig"
    with pytest.raises(il.IoError) as e:
        il.Signature.load(missing)
    assert str(e.value) == cli_error("info", missing)
    assert isinstance(e.value, OSError)

    with pytest.raises(il.ConfigError) as e:
        il.distance(a, a, span=8)
    assert str(e.value) == cli_error("compare", cli_sweep[3] / "signature.sig",
                                     cli_sweep[3] / "signature.sig", "--span", "8")
