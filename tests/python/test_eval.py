"""binfuse.simulate, binfuse.PpfModel / binfuse.detect and binfuse.evaluate_mesh against the CLI on the
same inputs (simulate: byte-identical files; detect: the JSON's poses and scores; eval --mesh: the JSON's
Table-1 metrics) and against independent truth (the simulated images' size and the scene's ground-truth
poses read from the files; a known pose recovered from a moved copy of the model; the exact model at its
true poses lies on the truth surface, a copy 50 mm above it has no inlier), and their bad inputs."""
import json
import threading
import time

import numpy as np
import pytest

import binfuse
from conftest import run_cli

SIM = dict(object="Zigzag", bin="low", views=3, scale=0.25, seed=11)


def write_ply(path, points, normals=None, triangles=None):
    """A binary little-endian PLY written here with numpy (independent of binfuse's writer)."""
    points = np.asarray(points, np.float32)
    fields = [("x", "<f4"), ("y", "<f4"), ("z", "<f4")]
    if normals is not None:
        fields += [("nx", "<f4"), ("ny", "<f4"), ("nz", "<f4")]
    rows = np.zeros(len(points), dtype=fields)
    rows["x"], rows["y"], rows["z"] = points.T
    if normals is not None:
        rows["nx"], rows["ny"], rows["nz"] = np.asarray(normals, np.float32).T
    header = ["ply", "format binary_little_endian 1.0", f"element vertex {len(points)}"]
    header += [f"property float {name}" for name, _ in fields]
    faces = b""
    if triangles is not None:
        header += [f"element face {len(triangles)}", "property list uchar int vertex_indices"]
        face_rows = np.zeros(len(triangles), dtype=[("n", "u1"), ("i", "<i4", 3)])
        face_rows["n"], face_rows["i"] = 3, triangles
        faces = face_rows.tobytes()
    path.write_bytes(("\n".join(header + ["end_header"]) + "\n").encode() + rows.tobytes() + faces)


def read_stl(path):
    """(vertices (3 m, 3) float64, triangles (m, 3)) of a binary STL, parsed here with numpy."""
    data = path.read_bytes()
    count = int(np.frombuffer(data, "<u4", 1, 80)[0])
    facets = np.frombuffer(data, [("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")], count, 84)
    return facets["v"].reshape(-1, 3).astype(np.float64), np.arange(3 * count).reshape(count, 3)


def files_of(root):
    return {p.relative_to(root): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    """The same small scene from the CLI and from Python: (cli root, python root, python's return)."""
    root = tmp_path_factory.mktemp("sim")
    run_cli("simulate", "--out", root / "cli", "--object", SIM["object"], "--bin", SIM["bin"], "--views",
            SIM["views"], "--scale", SIM["scale"], "--seed", SIM["seed"])
    dirs = binfuse.simulate(root / "py", **SIM)
    return root / "cli", root / "py", dirs


def test_simulate_writes_the_cli_files_byte_for_byte(simulated):
    cli, py, dirs = simulated
    assert [str(d) for d in dirs] == [str(py / "Zigzag" / "Scene_1")]
    a, b = files_of(cli), files_of(py)
    assert len(a) > 10 and a.keys() == b.keys()
    for name in a:
        assert a[name] == b[name], name
    # Independent truth: the views listed, quarter-scale images (1280 x 1024 / 4), one pose per part.
    scene = binfuse.read_robi_scene(dirs[0])
    assert len(scene) == SIM["views"]
    assert scene.load_depth(0).shape == (256, 320) and scene.camera.width == 320
    truth = json.loads((dirs[0] / "GT_world2obj.json").read_text())
    assert len(scene.objects) == len(truth) >= 1
    # Another seed gives another pile.
    other = binfuse.simulate(py.parent / "seed12", **{**SIM, "seed": 12})
    assert (other[0] / "GT_world2obj.json").read_bytes() != (dirs[0] / "GT_world2obj.json").read_bytes()


def rigid(deg, axis, t):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    a = np.radians(deg)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    T = np.eye(4)
    T[:3, :3] = np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K
    T[:3, 3] = t
    return T


def rotation_error_deg(A, B):
    c = (np.trace(A[:3, :3].T @ B[:3, :3]) - 1) / 2
    return np.degrees(np.arccos(np.clip(c, -1, 1)))


def test_detect_matches_the_cli_and_finds_the_true_pose(simulated, tmp_path):
    _, py, _ = simulated
    stl = py / "Object_models" / "Zigzag.stl"
    model = binfuse.PpfModel.from_file(stl)
    assert model.num_samples > 100 and model.num_pairs > 1000
    # Independent truth: the diameter is the largest distance between two vertices of the STL.
    v, _ = read_stl(stl)
    v = np.unique(v, axis=0)
    assert model.diameter_mm == pytest.approx(max(np.linalg.norm(v - p, axis=1).max() for p in v), rel=1e-5)
    # The scene: the model's samples moved by a known pose, and clutter 150 mm away.
    T_true = rigid(35.0, [1.0, 2.0, 0.5], [20.0, -10.0, 400.0])
    R, t = T_true[:3, :3], T_true[:3, 3]
    points = (model.points @ R.T + t).astype(np.float32)
    normals = (model.normals @ R.T).astype(np.float32)
    rng = np.random.default_rng(3)
    clutter = (rng.uniform(-40, 40, (300, 3)) + t + [150.0, 0.0, 0.0]).astype(np.float32)
    clutter_normals = np.tile(np.float32([0, 0, -1]), (300, 1))
    points, normals = np.vstack([points, clutter]), np.vstack([normals, clutter_normals])
    write_ply(tmp_path / "scene.ply", points, normals)
    run_cli("detect", "--model", stl, "--scene", tmp_path / "scene.ply", "--out", tmp_path / "d.json", "--top", 5)
    cli = json.loads((tmp_path / "d.json").read_text())["hypotheses"]

    hypotheses = binfuse.detect(model, points, normals, top=5)
    assert len(hypotheses) == len(cli) >= 1
    for h, c in zip(hypotheses, cli):
        assert h.pose.dtype == np.float64 and h.pose.shape == (4, 4)
        np.testing.assert_allclose(h.pose.ravel(), c["T_world_object"], rtol=0, atol=1e-9)
        np.testing.assert_allclose(h.unrefined_pose.ravel(), c["T_world_object_unrefined"], rtol=0, atol=1e-9)
        assert h.score == c["score"] and h.cluster_size == c["cluster_size"]
    assert [h.score for h in hypotheses] == sorted((h.score for h in hypotheses), reverse=True)
    best = hypotheses[0].pose
    assert np.linalg.norm(best[:3, 3] - t) < 0.05 * model.diameter_mm
    assert rotation_error_deg(best, T_true) < 3.0

    # Trained from the arrays: the same diameter (the cloud's), and the pose is found as well.
    trained = binfuse.PpfModel.train(model.points, model.normals)
    assert trained.diameter_mm == pytest.approx(
        max(np.linalg.norm(model.points - p, axis=1).max() for p in model.points), rel=1e-5)
    best = binfuse.detect(trained, points, normals, top=1)[0].pose
    assert np.linalg.norm(best[:3, 3] - t) < 0.05 * model.diameter_mm and rotation_error_deg(best, T_true) < 3.0
    # A saved model loads back to the same detections.
    model.save(tmp_path / "m.ppf")
    again = binfuse.PpfModel.from_file(tmp_path / "m.ppf")
    assert again.num_pairs == model.num_pairs and again.diameter_mm == model.diameter_mm
    np.testing.assert_array_equal(binfuse.detect(again, points, normals, top=1)[0].pose, hypotheses[0].pose)


def model_at_truth(scene_dir, lift_mm=0.0):
    """The STL's triangles at every ground-truth pose (read here from GT_world2obj.json), lifted in z."""
    v, tri = read_stl(scene_dir.parent.parent / "Object_models" / "Zigzag.stl")
    truth = json.loads((scene_dir / "GT_world2obj.json").read_text())
    poses = list(truth.values()) if isinstance(truth, dict) else truth
    out_v, out_t = [], []
    for pose in poses:
        T = np.asarray(pose.get("T_world_obj", pose) if isinstance(pose, dict) else pose, float).reshape(4, 4)
        out_t.append(tri + sum(len(x) for x in out_v))
        out_v.append(v @ T[:3, :3].T + T[:3, 3] + [0.0, 0.0, lift_mm])
    return np.vstack(out_v), np.vstack(out_t)


def test_evaluate_mesh_matches_the_cli_and_the_truth(simulated, tmp_path):
    _, py, dirs = simulated
    scene = binfuse.read_robi_scene(dirs[0])
    # A TSDF of the raw depth, evaluated by the CLI and by the module.
    volume = binfuse.TsdfVolume(voxel_mm=1.0, truncation_mm=3.0)
    for view in range(len(scene)):
        volume.integrate(scene.load_depth(view), scene.camera, scene.pose(view))
    mesh = volume.extract_mesh()
    mesh.save_ply(tmp_path / "tsdf.ply")
    run_cli("eval", dirs[0], "--mesh", tmp_path / "tsdf.ply", "--json", tmp_path / "e.json")
    cli = json.loads((tmp_path / "e.json").read_text())
    metrics = binfuse.evaluate_mesh(scene, mesh)
    also = binfuse.evaluate_mesh(dirs[0], tmp_path / "tsdf.ply")  # paths work as well
    assert also["method"] == "tsdf" and metrics["method"] == "mesh"
    c = cli["methods"]["tsdf"]
    for key in ("mean_distance_mm", "outlier_pct", "outlier_pct_of_vertices", "completeness_pct",
                "reconstructed_vertices", "evaluated_vertices", "inliers", "outliers", "truth_samples",
                "truth_samples_reached"):
        assert metrics[key] == c[key] == also[key], key
    assert (metrics["scene"], metrics["bin"], metrics["views"]) == (cli["scene"], cli["bin"], cli["views"]) == \
        ("Zigzag/Scene_1", "low", SIM["views"])
    assert metrics["reconstructed_vertices"] == mesh.num_vertices
    assert 0 < metrics["mean_distance_mm"] < 2.0 and 0 < metrics["completeness_pct"] <= 100
    assert metrics["outlier_pct"] == pytest.approx(100.0 * metrics["outliers"] / metrics["truth_samples"])

    # Independent truth: the model's own triangles at the true poses lie on the truth surface ...
    v, tri = model_at_truth(dirs[0])
    write_ply(tmp_path / "exact.ply", v, triangles=tri)
    exact = binfuse.evaluate_mesh(scene, tmp_path / "exact.ply")
    assert exact["evaluated_vertices"] > 0.9 * len(v) and exact["outliers"] == 0
    assert exact["mean_distance_mm"] < 1e-3
    # ... and a copy 50 mm above them has no vertex within 2 mm of an object.
    v, tri = model_at_truth(dirs[0], lift_mm=50.0)
    write_ply(tmp_path / "lifted.ply", v, triangles=tri)
    lifted = binfuse.evaluate_mesh(scene, tmp_path / "lifted.ply")
    assert lifted["inliers"] == 0 and np.isnan(lifted["mean_distance_mm"])
    assert lifted["outliers"] == lifted["evaluated_vertices"] and lifted["truth_samples_reached"] == 0
    # The inlier distance is a parameter: at 60 mm the lifted copy is within it.
    assert binfuse.evaluate_mesh(scene, tmp_path / "lifted.ply", inlier_distance_mm=60.0)["inliers"] > 0


def test_long_calls_release_the_gil(simulated, tmp_path):
    """simulate and evaluate_mesh run without the GIL: a Python loop in another thread keeps running
    during the call (test_fusion.py's integrate check: a GIL-holding call leaves it about 1 % of its
    free-running count; asked here: 5 %)."""
    _, _, dirs = simulated
    scene = binfuse.read_robi_scene(dirs[0])
    v, tri = model_at_truth(dirs[0])
    write_ply(tmp_path / "exact.ply", v, triangles=tri)
    ticks, start = 0, time.perf_counter()
    while time.perf_counter() - start < 0.2:
        ticks += 1
    rate = ticks / (time.perf_counter() - start)
    # Each call repeated so that it lasts well over 0.2 s also on a fast, idle machine (one
    # evaluate_mesh of this scene takes about 0.15 s there).
    for call in (lambda: [binfuse.simulate(tmp_path / f"again{i}", **SIM) for i in range(3)],
                 lambda: [binfuse.evaluate_mesh(scene, tmp_path / "exact.ply") for _ in range(6)]):
        worker = threading.Thread(target=call)
        ticks, start = 0, time.perf_counter()
        worker.start()
        while worker.is_alive():
            ticks += 1
        worker.join()
        seconds = time.perf_counter() - start
        assert seconds > 0.2, "the call is too short to tell"
        assert ticks > 0.05 * rate * seconds, f"{ticks} loop iterations in {seconds:.2f} s (free: {rate:.0f}/s)"
    assert (tmp_path / "again0" / "Zigzag" / "Scene_1" / "GT_world2obj.json").read_bytes() == \
        (dirs[0] / "GT_world2obj.json").read_bytes()


def expect_error(fn, *fragments, where=None):
    with pytest.raises(binfuse.Error) as info:
        fn()
    for f in fragments:
        assert f in str(info.value), f"{f!r} not in {str(info.value)!r}"
    if where is not None:
        assert info.value.where == where
    assert info.value.problem and info.value.fix
    return info.value


def test_bad_inputs_of_detect_and_train(simulated):
    _, py, _ = simulated
    model = binfuse.PpfModel.from_file(py / "Object_models" / "Zigzag.stl")
    pts = np.ascontiguousarray(model.points)
    for bad, fragments in [
        (pts.astype(np.float64), ["float64", "float32"]),
        (np.ascontiguousarray(pts[:, :2]), ["(", "2)", "(n, 3)"]),
        (np.asfortranarray(pts), ["C-contiguous"]),
        (pts[::2], ["C-contiguous"]),
        (pts.tolist(), ["list", "not a numpy array"]),
        (np.zeros((0, 3), np.float32), ["no points"]),
        (np.vstack([pts, np.float32([[np.nan, 0, 0]])]), ["non-finite"]),
    ]:
        expect_error(lambda: binfuse.detect(model, bad), *fragments, where="points")
        expect_error(lambda: binfuse.PpfModel.train(bad), *fragments, where="points")
    expect_error(lambda: binfuse.detect(model, pts, pts[:10].copy()), "rows", where="normals")
    expect_error(lambda: binfuse.detect(model, pts, top=0), where="top")
    expect_error(lambda: binfuse.detect(model, pts, crop_min=(0, 0, 0)), "crop_max")
    expect_error(lambda: binfuse.detect(model, pts, viewpoint=(0, 0)), "3", where="viewpoint")
    expect_error(lambda: binfuse.detect(model, pts, viewpoint="abc"), where="viewpoint")
    # A crop box that leaves nothing: the detector's own error.
    expect_error(lambda: binfuse.detect(model, pts, crop_min=(1e5, 1e5, 1e5), crop_max=(1e5 + 1, 1e5 + 1, 1e5 + 1)))
    expect_error(lambda: binfuse.PpfModel.train(pts, sampling_ratio=0.0))
    # A voting ratio finer than the ICP's 0.01 takes the ICP's with it (it was refused naming
    # icp_sampling_ratio, which the module does not expose); finer samples, not fewer.
    fine = binfuse.PpfModel.train(pts, sampling_ratio=0.008)
    assert len(fine.points) >= len(binfuse.PpfModel.train(pts).points)
    expect_error(lambda: binfuse.PpfModel.train(pts, sampling_ratio=0.004), "sampling ratio", where="PpfModel.sampling_ratio")
    expect_error(lambda: binfuse.PpfModel.from_file(py / "nothing.stl"))
    # The pair table's limit (detect's --max-pair-table-mb): refused when not positive, and a table
    # over it is refused before it is built, naming the limit.
    expect_error(lambda: binfuse.PpfModel.train(pts, max_pair_table_mb=0.0), "memory limit",
                 where="PpfModel.max_pair_table_mb")
    expect_error(lambda: binfuse.PpfModel.train(pts, max_pair_table_mb=1e-4), "above the limit of 0.0001 MB")
    assert binfuse.PpfModel.train(pts, max_pair_table_mb=4096.0).num_pairs > 0


def test_bad_inputs_of_simulate_and_evaluate(simulated, tmp_path):
    _, py, dirs = simulated
    expect_error(lambda: binfuse.simulate(tmp_path / "a", object="Sprocket", views=1, scale=0.25), "Sprocket")
    expect_error(lambda: binfuse.simulate(tmp_path / "a", views=-1, scale=0.25), where="views")
    expect_error(lambda: binfuse.simulate(tmp_path / "a", views=1, scale=0.0), "scale")
    expect_error(lambda: binfuse.simulate(tmp_path / "a", bin="medium", views=1, scale=0.25), "bin")
    expect_error(lambda: binfuse.simulate(py, **SIM), "overwrite")  # the scene exists
    scene = binfuse.read_robi_scene(dirs[0])
    expect_error(lambda: binfuse.evaluate_mesh(scene, 42), "int", where="mesh")
    expect_error(lambda: binfuse.evaluate_mesh(3.5, tmp_path / "x.ply"), "float", where="scene")
    expect_error(lambda: binfuse.evaluate_mesh(scene, tmp_path / "missing.ply"), "missing.ply")
    write_ply(tmp_path / "empty.ply", np.zeros((0, 3), np.float32))
    expect_error(lambda: binfuse.evaluate_mesh(scene, tmp_path / "empty.ply"), "no vertex")
    write_ply(tmp_path / "one.ply", np.float32([[0, 0, 0], [1, 0, 0], [0, 1, 0]]), triangles=[[0, 1, 2]])
    expect_error(lambda: binfuse.evaluate_mesh(scene, tmp_path / "one.ply", views=[99]), "out of range", where="views")
    expect_error(lambda: binfuse.evaluate_mesh(scene, tmp_path / "one.ply", views=[]), where="views")
    expect_error(lambda: binfuse.evaluate_mesh(scene, tmp_path / "one.ply", truth_visibility="both"), "both")
    expect_error(lambda: binfuse.evaluate_mesh(scene, tmp_path / "one.ply", inlier_distance_mm=-1.0))
