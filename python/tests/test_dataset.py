"""Dataset analysis from Python against the CLI's embed, retrieve and predict files on the
same folder (printed with %.9g, so the strings match exactly when the doubles do)."""

import csv
import json
import math

import numpy as np
import pytest

import interaction_landscapes as il
from conftest import cli_error, landscape


def g9(v):
    return "%.9g" % v


def rows(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


@pytest.fixture(scope="module")
def ds(seating):
    return il.open_dataset(seating)


def test_items_labels_and_signatures(ds, seating):
    index = [json.loads(line) for line in (seating / "index.jsonl").read_text().splitlines()]
    assert ds.items == [e["item"] for e in index] and len(ds) == 9
    assert ds.labels == [e["label"] for e in index]
    assert ds.failed == 0
    assert ds.signature_paths == [str(seating / e["signature"]) for e in index]
    assert ds.mesh_paths == [str(seating / e["mesh"]) for e in index]
    assert ds.signatures[4] == il.Signature.load(ds.signature_paths[4])
    assert isinstance(il.Dataset(str(seating)), il.Dataset)


def test_distance_matrix_is_distances_csv(ds, seating):
    table = rows(seating / "analysis" / "distances.csv")
    assert table[0][1:] == ds.items
    d = ds.distance_matrix()
    assert d.shape == (9, 9) and d.dtype == np.float64
    assert [[g9(v) for v in row] for row in d] == [r[1:] for r in table[1:]]
    assert np.array_equal(d, d.T) and not d.diagonal().any()
    # seating.json compares its histograms with 4 adjacent bins merged (merge_bins), as the
    # CLI does; merge_bins=1 compares them as stored, as il.distance does.
    assert ds.merge_bins == 4
    raw = il.Dataset(str(seating), merge_bins=1)
    assert raw.merge_bins == 1
    assert not np.array_equal(raw.distance_matrix(), d)
    sig = ds.signatures
    assert raw.distance_matrix()[0, 5] == il.distance(sig[0], sig[5])
    weighted = raw.distance_matrix(weights={"orientation": 0})
    assert weighted[0, 5] == il.distance(sig[0], sig[5], weights={"orientation": 0})
    assert raw.distance_matrix(span=0)[0, 5] == il.distance(sig[0], sig[5], span=0)


def test_embedding_is_embedding_csv(ds, seating):
    e = ds.embedding()
    table = rows(seating / "analysis" / "embedding.csv")[1:]
    assert [[r[0], r[1]] for r in table] == [[i, l] for i, l in zip(ds.items, ds.labels)]
    assert [[g9(x), g9(y)] for x, y in e.coordinates] == [r[2:] for r in table]
    eig = rows(seating / "analysis" / "mds_eigenvalues.csv")[1:]
    assert [g9(v) for v in e.eigenvalues] == [r[1] for r in eig]
    assert 0 < e.explained <= 1
    assert ds.embedding(dims=3).coordinates.shape == (9, 3)


def test_class_ratios_are_class_ratio_csv(ds, seating):
    ratios = ds.class_ratios()
    for label, items, internal, external, ratio in rows(seating / "analysis" / "class_ratio.csv")[1:]:
        r = ratios[label]
        assert [str(r["items"]), g9(r["internal_mean"]), g9(r["external_mean"]), g9(r["ratio"])] \
            == [items, internal, external, ratio]


def test_retrieval_is_map_and_pr_curve_csv(ds, seating):
    r = ds.retrieval()
    table = rows(seating / "analysis" / "map.csv")[1:]
    items = [row for row in table if row[0] == "item"]
    assert [g9(v) for v in r.average_precision] == [row[3] for row in items]
    classes = {row[1]: row[3] for row in table if row[0] == "class"}
    assert {label: g9(c["map"]) for label, c in r.classes.items()} == classes
    assert g9(r.map) == table[-1][3]
    curve = [row for row in rows(seating / "analysis" / "pr_curve.csv")[1:] if row[0] == "all"]
    assert [[g9(a), g9(b)] for a, b in zip(r.recall_levels, r.precision_at)] == \
        [row[1:] for row in curve]
    assert r.queries == 9
    same = il.evaluate_retrieval(ds.distance_matrix(), ds.labels)
    assert np.array_equal(same.average_precision, r.average_precision)


def test_retrieval_needs_two_labelled_classes(ds):
    with pytest.raises(il.DataError, match="retrieval needs items of at least two labelled classes"):
        il.evaluate_retrieval(ds.distance_matrix(), [""] * len(ds.labels))
    with pytest.raises(il.DataError, match=r"1 class \('chair'\)"):
        il.evaluate_retrieval(ds.distance_matrix(), ["chair"] * len(ds.labels))


def test_prediction_is_predict_csv(ds, seating):
    p = ds.prediction()
    table = rows(seating / "analysis" / "predict.csv")
    assert p.spans.tolist() == [int(row[0]) for row in table[1:]] == list(range(1, 9))
    assert [g9(v) for v in p.map] == [row[-2] for row in table[1:]]
    assert [g9(v) for v in p.accuracy] == [row[-1] for row in table[1:]]
    assert [[g9(v) for v in row] for row in p.precision_at] == [row[1:-2] for row in table[1:]]
    assert p.precision_at.shape == (8, len(p.recall_levels))
    assert len(p.predicted) == 8 and all(len(k) == 9 for k in p.predicted)
    assert set(p.predicted[-1]) <= set(ds.labels)


def test_nearest_is_retrieve_query(ds, seating):
    out = landscape("retrieve", seating, "--query", ds.items[0], "-k", "3").stdout.splitlines()[1:]
    expected = [line.split() for line in out]
    got = ds.nearest(ds.items[0], k=3)
    assert [[str(n + 1), "%.9f" % d, label, item] for n, (item, label, d) in enumerate(got)] \
        == expected
    assert ds.nearest(ds.signature_paths[0], k=3)[1:] == got[:2]  # the file finds itself too
    assert ds.nearest(ds.signatures[0], k=1)[0][2] == 0.0


def test_errors_are_the_cli_messages(tmp_path):
    with pytest.raises(il.IoError) as e:
        il.Dataset(tmp_path)
    assert str(e.value) == cli_error("embed", tmp_path)
    (tmp_path / "index.jsonl").write_text('{"item": "a", "status": "maybe"}\n')
    with pytest.raises(il.IoError) as e:
        il.Dataset(tmp_path)
    assert str(e.value) == cli_error("embed", tmp_path)


def test_mds_of_points_on_a_line_recovers_them():
    x = np.array([0.0, 1.0, 3.0, 7.0])
    e = il.classical_mds(np.abs(x[:, None] - x[None, :]), dims=2)
    axis = e.coordinates[:, 0]
    assert np.allclose(np.abs(axis[:, None] - axis[None, :]), np.abs(x[:, None] - x[None, :]))
    assert np.allclose(e.coordinates[:, 1], 0.0) and math.isclose(e.explained, 1.0)
    with pytest.raises(il.DataError):
        il.classical_mds(np.ones((3, 3)))
