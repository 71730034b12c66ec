"""The Python module against the CLI on the shared real data: the same frames pushed from numpy arrays
give the CLI's volume file byte for byte and its mesh vertex for vertex (TSDF on 7-Scenes, PSDF on
the ROBI sample, three ways of giving the PSDF its maps), and the example script runs, reports
the true plane of the ROBI sample and the CLI's Table-1 metrics of a simulated scene."""
import json
import subprocess
import sys

import numpy as np

import binfuse
from conftest import ROBI_SAMPLE, SEVEN_SCENES, SHARED_DATA, SOURCE_DIR, require_shared, run_cli

SEVEN_SCENES_DATA = SHARED_DATA / "rgbd" / "7scenes-frames-150-199"


def assert_same_mesh(a, b):
    assert a.num_vertices == b.num_vertices > 0
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.triangles, b.triangles)


def test_tsdf_on_7scenes_matches_the_cli(tmp_path):
    require_shared(SEVEN_SCENES_DATA)
    frames = 8
    run_cli("fuse", SEVEN_SCENES, "--method", "tsdf", "--voxel-mm", 20, "--truncation-mm", 60, "--views", frames,
            "--out", tmp_path / "cli.ply", "--save-volume", tmp_path / "cli.bfv")
    sequence = binfuse.open_depth_sequence(SEVEN_SCENES)
    assert len(sequence) == 50 and sequence.camera.fx == 585.0
    volume = binfuse.TsdfVolume(voxel_mm=20.0, truncation_mm=60.0)
    for i in range(frames):
        name, depth, T = sequence.load(i)
        assert depth.dtype == np.float32 and depth.shape == (480, 640) and depth.flags.c_contiguous
        # Independent of the reader: the pose file is camera-to-world in metres.
        T_file = np.loadtxt(SEVEN_SCENES_DATA / f"{name}.pose.txt")
        T_file[:3, 3] *= 1000.0
        np.testing.assert_allclose(T, T_file, atol=2e-3)
        volume.integrate(depth, sequence.camera, T)
    volume.save(tmp_path / "py.bfv")
    assert (tmp_path / "py.bfv").read_bytes() == (tmp_path / "cli.bfv").read_bytes()
    assert_same_mesh(volume.extract_mesh(), binfuse.Mesh.load_ply(tmp_path / "cli.ply"))


def test_psdf_on_the_robi_sample_matches_the_cli(tmp_path):
    require_shared(ROBI_SAMPLE)
    run_cli("fuse", ROBI_SAMPLE, "--method", "psdf", "--voxel-mm", 1, "--truncation-mm", 3,
            "--out", tmp_path / "cli.ply", "--save-volume", tmp_path / "cli.bfv")
    cli_volume = (tmp_path / "cli.bfv").read_bytes()
    cli_mesh = binfuse.Mesh.load_ply(tmp_path / "cli.ply")
    scene = binfuse.read_robi_scene(ROBI_SAMPLE)
    assert len(scene) == 2 and scene.camera.width == 160 and scene.camera.height == 128

    def fused(how):
        volume = binfuse.PsdfVolume(voxel_mm=1.0, truncation_mm=3.0)
        for view in range(len(scene)):
            depth = scene.load_depth(view)
            left, right = scene.load_pattern_pair(view)
            T = scene.pose(view)
            if how == "stereo":
                volume.integrate_stereo(depth, left, right, scene.rig, T)
            elif how == "maps":
                _, pi = binfuse.confidence(left, right, depth, scene.rig)
                sigma = binfuse.geometric_sigma(depth, scene.camera)
                volume.integrate(depth, scene.camera, T, sigma_mm=sigma, inlier_probability=pi)
            else:
                volume.integrate_observation(scene.observation(view))
        return volume

    for how in ("stereo", "maps", "observation"):
        volume = fused(how)
        volume.save(tmp_path / f"{how}.bfv")
        assert (tmp_path / f"{how}.bfv").read_bytes() == cli_volume, how
        mesh = volume.extract_mesh()
        assert_same_mesh(mesh, cli_mesh)
        np.testing.assert_array_equal(mesh.attributes["sigma"], cli_mesh.attributes["sigma"])
    # Independent truth: the sample shows the plane z_world = 0.
    z = np.abs(cli_mesh.vertices[:, 2])
    assert np.median(z) < 0.5 and np.mean(z) < 0.5


def test_observation_maps_match_the_functions():
    require_shared(ROBI_SAMPLE)
    scene = binfuse.read_robi_scene(ROBI_SAMPLE)
    depth = scene.load_depth(0)
    left, right = scene.load_pattern_pair(0)
    obs = scene.observation(0)
    confidence, pi = binfuse.confidence(left, right, depth, scene.rig)
    np.testing.assert_array_equal(obs.confidence, confidence)
    np.testing.assert_array_equal(obs.inlier_probability, pi)
    np.testing.assert_array_equal(obs.sigma_mm, binfuse.geometric_sigma(depth, scene.camera))
    pushed = binfuse.observe_stereo(depth, left, right, scene.rig, scene.pose(0), name="view_0")
    np.testing.assert_array_equal(pushed.inlier_probability, pi)
    np.testing.assert_array_equal(pushed.T_world_camera, obs.T_world_camera)
    assert obs.name == pushed.name == "view_0"
    # Independent checks: pi and C are probabilities; the textured plane is mostly confident.
    finite = np.isfinite(pi)
    assert finite.mean() > 0.5
    assert pi[finite].min() >= 0.0 and pi[finite].max() <= 1.0
    assert np.median(confidence[finite]) > 0.5
    # Pixels without depth have no confidence.
    assert not np.isfinite(pi[depth == 0]).any()


def test_example_script_runs(tmp_path):
    require_shared(SEVEN_SCENES_DATA)
    require_shared(ROBI_SAMPLE)
    out = tmp_path / "numbers.json"
    result = subprocess.run([sys.executable, str(SOURCE_DIR / "examples/python/fuse_frames.py"), "--frames", "6",
                             "--sim-out", str(tmp_path / "sim"), "--json", str(out)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert "7-Scenes TSDF: 6 frames" in result.stdout and "ROBI sample PSDF" in result.stdout
    numbers = json.loads(out.read_text())
    # The example's 7-Scenes mesh is the CLI's for the same settings.
    run_cli("fuse", SEVEN_SCENES, "--method", "tsdf", "--voxel-mm", 20, "--truncation-mm", 60, "--views", 6,
            "--out", tmp_path / "cli.ply")
    assert numbers["7scenes_tsdf"]["vertices"] == binfuse.Mesh.load_ply(tmp_path / "cli.ply").num_vertices
    assert numbers["7scenes_tsdf"]["vertices_wthr3"] < numbers["7scenes_tsdf"]["vertices"]
    robi = numbers["robi_sample"]
    assert robi["psdf"]["vertices"] > 1000 and robi["psdf"]["plane_error_mean_mm"] < 0.5
    # The simulated scene's Table-1 metrics are those `binfuse eval --methods` gives on the same scene.
    assert "Simulated Zigzag low bin PSDF" in result.stdout
    sim = numbers["simulated"]
    run_cli("eval", sim["scene"], "--methods", "tsdf,tsdf-wthr,psdf", "--voxel-mm", 1, "--truncation-mm", 3,
            "--json", tmp_path / "eval.json")
    cli = json.loads((tmp_path / "eval.json").read_text())["methods"]
    for method in ("tsdf", "tsdf-wthr", "psdf"):
        for key in ("mean_distance_mm", "outlier_pct", "completeness_pct", "vertices"):
            assert sim[method][key] == cli[method][key], (method, key)
    # W_thr only drops surface of the same volume: never more complete than plain TSDF.
    assert sim["tsdf-wthr"]["completeness_pct"] <= sim["tsdf"]["completeness_pct"]
    assert 0 < sim["psdf"]["mean_distance_mm"] < 1.0
