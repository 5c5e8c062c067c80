"""GMM + BIC clustering of designed scoops into a printable catalog (SPEC §2), on synthetic design runs."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import trimesh
from PIL import Image
from scoop_gym.agents.cluster import cluster_designs, read_designs, run_cluster, scoop_names

from scoop_gym.cli import main
from scoop_gym.design import DESIGN_FIELDS, load_catalog, resolve_scoop_list

# Three well-separated blobs inside DESIGN_BOUNDS, in mm and deg: (dx, dy, l, w, gamma_s); sizes differ so
# the weight order (largest first) is known.
CENTERS_MM_DEG = np.array([
    [60.0, 0.0, 100.0, 70.0, 0.0],
    [30.0, -20.0, 50.0, 40.0, -25.0],
    [75.0, 25.0, 120.0, 85.0, 30.0],
])
SIZES = (70, 50, 30)
SPREAD_MM_DEG = np.array([2.0, 2.0, 3.0, 3.0, 2.0])


def _to_si(mm_deg: np.ndarray) -> np.ndarray:
    out = np.array(mm_deg, dtype=np.float64) * 1e-3
    out[..., 4] = np.radians(np.asarray(mm_deg, dtype=np.float64)[..., 4])
    return out


def _blobs(centers=CENTERS_MM_DEG, sizes=SIZES, seed=1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    rows = [c + rng.normal(size=(n, 5)) * SPREAD_MM_DEG for c, n in zip(centers, sizes, strict=True)]
    return _to_si(np.vstack(rows))


def _row(x: np.ndarray, i: int, hand: str = "ssg", feasible: bool = True) -> dict:
    row = {"pair": i, "object": f"obj{i % 7}", "wall_angle": 0.1 * i, "gamma_h": 0.0, "objective": 1.2,
           "gii": 0.3, "alignment": 0.9, "feasible": feasible, "hand": hand, "seed": i}
    row.update({f: float(v) for f, v in zip(DESIGN_FIELDS, x, strict=True)})
    return row


def _write_run(path, X, hand="ssg", infeasible=None, torn=False, run_json=None):
    path.mkdir(parents=True, exist_ok=True)
    rows = [_row(x, i, hand) for i, x in enumerate(X)]
    if infeasible is not None:
        rows += [_row(x, len(rows) + i, hand, feasible=False) for i, x in enumerate(infeasible)]
        rows = [rows[i] for i in np.random.default_rng(0).permutation(len(rows))]
    text = "".join(json.dumps(r) + "\n" for r in rows)
    if torn:
        text += json.dumps(rows[0]) + "\n"  # the same pair twice: the first row counts
        text += json.dumps(_row(X[0], 999, hand))[:37]  # a kill mid-write leaves half a line
    (path / "designs.jsonl").write_text(text)
    if run_json is not None:
        (path / "run.json").write_text(json.dumps(run_json))
    return path


def test_bic_picks_three_clusters_and_recovers_the_means():
    result = cluster_designs(_blobs(), kmax=6, seed=0)
    assert result.k == 3 and result.k_bic == 3
    assert result.ks == (1, 2, 3, 4, 5, 6) and int(np.argmin(result.bic)) == 2
    # Sorted by weight: the 70-design blob first, then 50, then 30.
    np.testing.assert_array_equal(result.sizes, SIZES)
    np.testing.assert_allclose(result.weights, np.array(SIZES) / sum(SIZES), atol=1e-3)
    err = np.abs(result.means - _to_si(CENTERS_MM_DEG))
    assert np.all(err[:, :4] < 2e-3), err * 1e3  # within 2 mm
    assert np.all(err[:, 4] < math.radians(2.0)), np.degrees(err[:, 4])
    # labels follow the cluster order: rows of blob j carry label j
    np.testing.assert_array_equal(result.labels, np.repeat([0, 1, 2], SIZES))


def test_one_blob_gives_one_cluster():
    X = _blobs(CENTERS_MM_DEG[:1], (120,))
    result = cluster_designs(X, kmax=5, seed=3)
    assert result.k == 1 and result.sizes.tolist() == [120]
    np.testing.assert_allclose(result.means[0], X.mean(axis=0), atol=1e-9)


def test_forced_k_and_constant_column():
    X = _blobs()
    X[:, 4] = 0.1  # every design has the same gamma_s: zero variance must not break standardizing
    result = cluster_designs(X, kmax=4, seed=0, k=2)
    assert result.k == 2 and result.k_bic == 3
    np.testing.assert_allclose(result.means[:, 4], 0.1, atol=1e-12)
    with pytest.raises(ValueError, match="distinct designs"):
        cluster_designs(np.repeat(X[:1], 5, axis=0), k=2)
    with pytest.raises(ValueError, match="covariance_type"):
        cluster_designs(X, covariance_type="banana")
    with pytest.raises(ValueError, match="kmax"):
        cluster_designs(X, kmax=0)


def test_few_designs_cap_k_at_the_parameter_count():
    # 10 designs cannot pin down even two full-covariance 5-D Gaussians (21 free parameters each): without the
    # cap, components collapse onto single designs and BIC picks K ~ n.
    X = _blobs(sizes=(4, 3, 3))
    result = cluster_designs(X, kmax=8)
    assert result.ks == (1,) and result.k == 1 and "capped" in result.describe_k()
    assert cluster_designs(_blobs(), kmax=20).ks == tuple(range(1, 8))  # 21 K - 1 <= 150 designs: K <= 7
    forced = cluster_designs(X, kmax=8, k=3)
    assert forced.k == 3 and forced.forced and sorted(forced.sizes.tolist()) == [3, 3, 4]


def test_same_seed_same_clusters(tmp_path):
    X = _blobs(seed=7)
    a = cluster_designs(X, kmax=5, seed=11, covariance_type="diag")
    b = cluster_designs(X, kmax=5, seed=11, covariance_type="diag")
    np.testing.assert_array_equal(a.means, b.means)
    np.testing.assert_array_equal(a.bic, b.bic)
    np.testing.assert_array_equal(a.labels, b.labels)
    run = _write_run(tmp_path / "run", X)
    run_cluster(run, out=tmp_path / "c1", kmax=4, seed=5)
    run_cluster(run, out=tmp_path / "c2", kmax=4, seed=5)
    doc1 = json.loads((tmp_path / "c1" / "catalog.json").read_text())
    doc2 = json.loads((tmp_path / "c2" / "catalog.json").read_text())
    assert doc1["scoops"] == doc2["scoops"] and doc1["meta"]["bic"] == doc2["meta"]["bic"]


def test_infeasible_rows_and_torn_lines_are_skipped(tmp_path):
    X = _blobs(CENTERS_MM_DEG[:2], (40, 40))
    # A third, infeasible blob: clustered by mistake it would be a third scoop.
    bad = _blobs(CENTERS_MM_DEG[2:], (40,), seed=5)
    run = _write_run(tmp_path / "run", X, infeasible=bad, torn=True)
    rows = read_designs(run)
    assert (rows.n_rows, rows.n_infeasible, rows.n_skipped, rows.X.shape) == (120, 40, 1, (80, 5))
    assert rows.n_duplicates == 1
    out = run_cluster(run, kmax=5, seed=0)
    assert out.result.k == 2
    meta = json.loads((run / "catalog" / "catalog.json").read_text())["meta"]
    assert meta["n_infeasible"] == 40 and meta["n_skipped_lines"] == 1 and meta["n_clustered"] == 80
    for s in out.scoops:  # no scoop sits at the infeasible blob
        assert np.min(np.abs(s.to_vector() - _to_si(CENTERS_MM_DEG[2]))[:4]) > 5e-3


def test_run_cluster_writes_a_usable_catalog(tmp_path):
    run = _write_run(tmp_path / "run", _blobs(), run_json={"hand": "ssg"})
    out = run_cluster(run, kmax=5, seed=0)
    cat = run / "catalog"
    hand, scoops = load_catalog(cat / "catalog.json")
    assert hand == "ssg" and list(scoops) == ["ssg-1", "ssg-2", "ssg-3"]
    err = np.abs(scoops["ssg-1"].to_vector() - _to_si(CENTERS_MM_DEG[0]))
    assert np.all(err[:4] < 2e-3) and err[4] < math.radians(2.0), err
    listed = resolve_scoop_list("ssg", f"{cat / 'catalog.json'},OS,none")
    assert [n for n, _ in listed] == ["ssg-1", "ssg-2", "ssg-3", "OS", "none"]
    meta = json.loads((cat / "catalog.json").read_text())["meta"]
    assert meta["k"] == 3 and len(meta["bic"]) == 5 and meta["covariance_type"] == "full"
    assert meta["seed"] == 0 and meta["n_clustered"] == 150 and meta["n_infeasible"] == 0
    assert meta["weights"]["ssg-1"] == pytest.approx(70 / 150, abs=1e-3)
    for name in scoops:
        mesh = trimesh.load(cat / f"{name}.stl", file_type="stl", force="mesh")
        assert mesh.is_watertight and mesh.volume > 0
    for png in ("bic.png", "clusters.png"):
        with Image.open(cat / png) as img:
            assert img.format == "PNG" and min(img.size) > 200
    table = (cat / "clusters.md").read_text()
    assert "| name | weight | designs | δx mm | δy mm | l mm | w mm | γs deg |" in table
    first = next(line for line in table.splitlines() if line.startswith("| ssg-1 |"))
    cells = [float(v) for v in first.strip("|").split("|")[1:]]
    assert cells[:2] == [pytest.approx(70 / 150, abs=1e-3), 70]
    np.testing.assert_allclose(cells[2:], CENTERS_MM_DEG[0], atol=2.0)  # mm and deg
    assert out.files["catalog"] == cat / "catalog.json"
    # Re-clustering into the same folder replaces our STLs and leaves other files alone.
    (cat / "notes.txt").write_text("mine")
    run_cluster(run, k=2, seed=0)
    assert sorted(p.name for p in cat.glob("*.stl")) == ["ssg-1.stl", "ssg-2.stl"]
    assert (cat / "notes.txt").read_text() == "mine" and len(load_catalog(cat / "catalog.json")[1]) == 2


def test_means_outside_the_bounds_are_clipped_and_reported(tmp_path):
    X = _blobs(CENTERS_MM_DEG[:1], (30,))
    X[:, 0] = -0.005  # dx = -5 mm, below DESIGN_BOUNDS (0..90 mm)
    out = run_cluster(_write_run(tmp_path / "run", X), out=tmp_path / "out", kmax=2)
    assert out.clipped == {"ssg-1": ["dx"]} and out.scoops[0].dx == 0.0
    _, scoops = load_catalog(tmp_path / "out" / "catalog.json")
    assert scoops["ssg-1"].dx == 0.0


def test_bad_runs_raise(tmp_path):
    X = _blobs()
    with pytest.raises(ValueError, match="different hands"):
        rows = [_row(x, i, "ssg" if i % 2 else "softhand") for i, x in enumerate(X)]
        (tmp_path / "mixed").mkdir()
        (tmp_path / "mixed" / "designs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
        read_designs(tmp_path / "mixed")
    with pytest.raises(ValueError, match="run.json"):
        read_designs(_write_run(tmp_path / "decl", X, run_json={"hand": "softhand"}))
    with pytest.raises(ValueError, match="comma"):
        scoop_names("ssg", 2, prefix="a,b")
    assert scoop_names("softhand", 2) == ["softhand-1", "softhand-2"]


def test_cli_cluster(tmp_path, capsys):
    run = _write_run(tmp_path / "run", _blobs(CENTERS_MM_DEG[:2], (40, 30)), hand="softhand")
    assert main(["cluster", str(run), "--kmax", "4", "--prefix", "S", "--covariance", "diag"]) == 0
    printed = capsys.readouterr().out
    assert "K = 2" in printed and "| S1 |" in printed and "| S2 |" in printed
    assert load_catalog(run / "catalog" / "catalog.json")[0] == "softhand"


@pytest.mark.parametrize("case", ["missing", "empty", "infeasible", "kmax0"])
def test_cli_cluster_bad_input_exits_2(tmp_path, capsys, case):
    run = tmp_path / "run"
    if case == "empty":
        run.mkdir()
        (run / "designs.jsonl").write_text("")
    elif case == "infeasible":
        _write_run(run, np.empty((0, 5)), infeasible=_blobs(CENTERS_MM_DEG[:1], (5,)))
    elif case == "kmax0":
        _write_run(run, _blobs())
    argv = ["cluster", str(run)] + (["--kmax", "0"] if case == "kmax0" else [])
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("scoop-gym: error:") and "\n" not in err
    expected = {"missing": "not found", "empty": "no design rows", "infeasible": "infeasible",
                "kmax0": "--kmax"}[case]
    assert expected in err
    assert not (run / "catalog" / "catalog.json").exists()


def test_excluded_objects_are_left_out_of_the_catalog(tmp_path):
    X = _blobs()
    run = _write_run(tmp_path / "run", X)
    kept = run_cluster(run, out=tmp_path / "all")
    held = run_cluster(run, out=tmp_path / "held", exclude=["obj0", "obj3"])
    n_held_rows = sum(1 for i in range(len(X)) if i % 7 in (0, 3))
    assert held.rows.n_excluded == n_held_rows
    assert held.result.n == kept.result.n - n_held_rows
    meta = json.loads((tmp_path / "held" / "catalog.json").read_text())["meta"]
    assert meta["excluded_objects"] == ["obj0", "obj3"] and meta["n_excluded"] == n_held_rows


def test_row_order_does_not_change_the_catalog(tmp_path):
    # A design pool appends rows in the order pairs finish; the catalog must not depend on it.
    X = _blobs()
    rows = [_row(x, i) for i, x in enumerate(X)]
    for name, order in (("a", rows), ("b", rows[::-1])):
        (tmp_path / name).mkdir()
        (tmp_path / name / "designs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in order))
    a = run_cluster(tmp_path / "a", out=tmp_path / "a" / "catalog")
    b = run_cluster(tmp_path / "b", out=tmp_path / "b" / "catalog")
    assert a.result.k == b.result.k
    np.testing.assert_array_equal(a.result.means, b.result.means)
