"""Every array the module takes is checked: a wrong dtype, shape or layout, a non-rigid or NaN pose and
bad parameters raise binfuse.Error with the library's what / where / fix message, never a crash or a
silent copy."""
import os
import subprocess
import sys

import numpy as np
import pytest

import binfuse
from conftest import run_cli

CAM = binfuse.Camera(width=32, height=24, fx=30.0, fy=30.0, cx=15.5, cy=11.5)
DEPTH = np.full((24, 32), 400.0, dtype=np.float32)


def expect_error(fn, *fragments, where=None):
    with pytest.raises(binfuse.Error) as info:
        fn()
    message = str(info.value)
    for f in fragments:
        assert f in message, f"{f!r} not in {message!r}"
    if where is not None:
        assert info.value.where == where
    assert info.value.problem and info.value.fix  # what / where / fix
    assert isinstance(info.value, RuntimeError)
    return info.value


@pytest.mark.parametrize(
    "bad, fragments",
    [
        (DEPTH.astype(np.float64), ["float64", "float32"]),
        (DEPTH.astype(">f4"), ["float32", "byte order"]),
        (DEPTH.astype(np.uint16), ["uint16", "float32"]),
        (np.full((24, 64), 400.0, np.float32)[:, ::2], ["C-contiguous"]),
        (np.asfortranarray(DEPTH), ["C-contiguous"]),
        (np.full((32, 24), 400.0, np.float32).T, ["C-contiguous"]),
        (DEPTH[None], ["(1, 24, 32)", "2-D"]),
        (DEPTH.ravel(), ["(768,)", "2-D"]),
        (np.full((24, 31), 400.0, np.float32), ["(24, 31)", "32x24"]),
        (DEPTH.tolist(), ["list", "not a numpy array"]),
        (np.zeros((0, 0), np.float32), ["empty"]),
    ],
)
def test_depth_arrays_are_checked(bad, fragments):
    for volume in (binfuse.TsdfVolume(voxel_mm=4.0, truncation_mm=12.0),
                   binfuse.PsdfVolume(voxel_mm=4.0, truncation_mm=12.0)):
        kwargs = {} if isinstance(volume, binfuse.TsdfVolume) else {"inlier_probability": np.full_like(DEPTH, 0.5)}
        expect_error(lambda: volume.integrate(bad, CAM, np.eye(4), **kwargs), *fragments, where="depth_mm")
        assert volume.num_blocks == 0  # nothing was fused
    expect_error(lambda: binfuse.geometric_sigma(bad, CAM), *fragments, where="depth_mm")


def test_the_message_says_how_to_convert():
    e = expect_error(lambda: binfuse.TsdfVolume().integrate(DEPTH.astype(np.float64), CAM, np.eye(4)), "float32")
    assert "np.ascontiguousarray(depth_mm, dtype=np.float32)" in e.fix
    assert "never copies" in e.fix


def rotation_z(deg):
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


@pytest.mark.parametrize(
    "pose, fragments",
    [
        (np.full((4, 4), np.nan), ["non-finite"]),
        (np.diag([2.0, 2.0, 2.0, 1.0]), ["not rigid"]),
        (np.diag([1.0, 1.0, -1.0, 1.0]), ["not rigid"]),  # a reflection, det -1
        (np.vstack([np.eye(4)[:3], [0.0, 0.0, 1.0, 1.0]]), ["not rigid"]),
        (np.eye(3), ["(3, 3)", "(4, 4)"]),
        (np.eye(4).tolist(), ["list"]),
        (np.array([["a"] * 4] * 4), ["dtype"]),
    ],
)
def test_poses_are_checked(pose, fragments):
    volume = binfuse.TsdfVolume(voxel_mm=4.0, truncation_mm=12.0)
    expect_error(lambda: volume.integrate(DEPTH, CAM, pose), *fragments, where="T_world_camera")
    assert volume.num_blocks == 0
    T = rotation_z(30.0)
    T[0, 3] = np.inf
    expect_error(lambda: volume.integrate(DEPTH, CAM, T), "non-finite")
    volume.integrate(DEPTH, CAM, rotation_z(30.0))  # a rigid pose of any dtype is fine
    volume.integrate(DEPTH, CAM, rotation_z(30.0).astype(np.float32) * 1)
    assert volume.num_blocks > 0


def test_psdf_maps_are_checked():
    volume = binfuse.PsdfVolume(voxel_mm=4.0, truncation_mm=12.0)
    pi = np.full_like(DEPTH, 0.8)
    expect_error(lambda: volume.integrate(DEPTH, CAM, np.eye(4)), "inlier_probability is None", "psdf-const-pi")
    expect_error(lambda: volume.integrate(DEPTH, CAM, np.eye(4), inlier_probability=pi.astype(np.float64)),
                 "float64", where="inlier_probability")
    expect_error(lambda: volume.integrate(DEPTH, CAM, np.eye(4), inlier_probability=np.ascontiguousarray(pi[:, :16])), "(24, 16)")
    expect_error(lambda: volume.integrate(DEPTH, CAM, np.eye(4), inlier_probability=pi + 1.0), "outside [0, 1]")
    expect_error(lambda: volume.integrate(DEPTH, CAM, np.eye(4), inlier_probability=pi, sigma_mm=-pi),
                 "negative sigma")
    expect_error(lambda: volume.integrate(DEPTH, CAM, np.eye(4), inlier_probability=pi, sigma_mm=pi[::2]),
                 where="sigma_mm")
    assert volume.num_blocks == 0
    # NaN pi marks pixels without a probability: accepted, and those pixels are not fused.
    nan_pi = np.full_like(DEPTH, np.nan)
    assert volume.integrate(DEPTH, CAM, np.eye(4), inlier_probability=nan_pi)["valid_pixels"] == DEPTH.size
    assert volume.observed_voxels == 0
    # The const-pi variant needs no pi.
    const_pi = binfuse.PsdfVolume(voxel_mm=4.0, truncation_mm=12.0, variant="psdf-const-pi")
    const_pi.integrate(DEPTH, CAM, np.eye(4))
    assert const_pi.observed_voxels > 0
    # A TSDF volume refuses maps it would ignore.
    expect_error(lambda: binfuse.TsdfVolume().integrate(DEPTH, CAM, np.eye(4), inlier_probability=pi), "TSDF")


def test_stereo_images_are_checked():
    rig = binfuse.StereoRig(CAM, CAM, baseline_mm=100.0)
    left = np.zeros((24, 32), np.uint8)
    volume = binfuse.PsdfVolume(voxel_mm=4.0, truncation_mm=12.0)
    expect_error(lambda: volume.integrate_stereo(DEPTH, left.astype(np.float32), left, rig, np.eye(4)),
                 "uint8", where="left")
    expect_error(lambda: binfuse.confidence(left, np.zeros((24, 8), np.uint8), DEPTH, rig), "(24, 8)", where="right")
    expect_error(lambda: binfuse.observe_stereo(DEPTH, left, left.T.copy().T, rig, np.eye(4)), "C-contiguous")


def test_parameters_are_checked():
    expect_error(lambda: binfuse.Camera(width=32, height=24, fx=0.0, fy=30.0, cx=1.0, cy=1.0), "focal")
    expect_error(lambda: binfuse.Camera(width=0, height=24, fx=1.0, fy=30.0, cx=1.0, cy=1.0), "width")
    expect_error(lambda: binfuse.Camera(width=3, height=24, fx=np.nan, fy=30.0, cx=1.0, cy=1.0), "non-finite")
    other = binfuse.Camera(width=16, height=24, fx=30.0, fy=30.0, cx=15.5, cy=11.5)
    expect_error(lambda: binfuse.StereoRig(CAM, other), "same size")
    expect_error(lambda: binfuse.StereoRig(CAM, CAM, baseline_mm=-1.0), "baseline")
    expect_error(lambda: binfuse.TsdfVolume(voxel_mm=0.0), "voxel size")
    expect_error(lambda: binfuse.TsdfVolume(truncation_mm=-1.0), "truncation")
    # F11: a truncation thinner than one voxel, refused as binfuse fuse refuses it.
    for make in (binfuse.TsdfVolume, binfuse.PsdfVolume):
        expect_error(lambda: make(voxel_mm=20.0, truncation_mm=2.0),
                     "the truncation 2 mm is thinner than one voxel of 20 mm (0.1 voxels)", "60 mm here",
                     where="truncation_mm / voxel_size_mm")
    assert binfuse.TsdfVolume(voxel_mm=4.0, truncation_mm=4.0).truncation_mm == 4.0  # one voxel
    expect_error(lambda: binfuse.TsdfVolume(min_weight=0.5), "min_weight")
    expect_error(lambda: binfuse.PsdfVolume(variant="psdf-typo"))
    expect_error(lambda: binfuse.PsdfVolume(kappa=0.0), "kappa")
    expect_error(lambda: binfuse.PsdfVolume(inlier_threshold=1.5), "inlier_threshold")
    expect_error(lambda: binfuse.PsdfVolume().extract_mesh(sigma_threshold_mm=-1.0), "sigma_threshold_mm")


def test_files_are_checked(tmp_path):
    expect_error(lambda: binfuse.read_robi_scene(tmp_path / "nothing"))
    expect_error(lambda: binfuse.open_depth_sequence(tmp_path / "nothing.json"))
    garbage = tmp_path / "garbage.bfv"
    garbage.write_bytes(b"not a volume at all" * 10)
    expect_error(lambda: binfuse.TsdfVolume.load(garbage), where=str(garbage))
    tsdf = binfuse.TsdfVolume(voxel_mm=4.0, truncation_mm=12.0)
    tsdf.integrate(DEPTH, CAM, np.eye(4))
    tsdf.save(tmp_path / "t.bfv")
    expect_error(lambda: binfuse.PsdfVolume.load(tmp_path / "t.bfv"), "tsdf")
    truncated = tmp_path / "truncated.bfv"
    truncated.write_bytes((tmp_path / "t.bfv").read_bytes()[:-100])
    expect_error(lambda: binfuse.TsdfVolume.load(truncated))
    # A version-1 file records no settings, so load's max_weight is used as given: a negative or NaN
    # one is refused (it would have been saved and then refused as damaged on the next load).
    v1 = tmp_path / "v1.bfv"
    v1.write_bytes(version_one(tmp_path / "t.bfv"))
    assert binfuse.TsdfVolume.load(v1, max_weight=2.0).max_weight == 2.0
    for bad in (-1.0, float("nan")):
        expect_error(lambda: binfuse.TsdfVolume.load(v1, max_weight=bad), "max_weight must be >= 0", where="max_weight")


def version_one(path):
    """The version-1 layout of a saved volume (no parameter list), checksum (FNV-1a 64) redone."""
    b = bytearray(path.read_bytes()[:-8])
    method_length = int.from_bytes(b[12:16], "little")
    at = 16 + method_length + 4 + 4 + 8 + 8  # the parameter count
    end = at + 4
    for _ in range(int.from_bytes(b[at:at + 4], "little")):
        for _ in range(2):  # key, value
            end += 4 + int.from_bytes(b[end:end + 4], "little")
    del b[at:end]
    b[8:12] = (1).to_bytes(4, "little")
    h = 1469598103934665603
    for byte in b:
        h = ((h ^ byte) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return bytes(b) + h.to_bytes(8, "little")


def test_warnings_go_to_stderr(tmp_path):
    """A library warning (here: a ROBI camera folder without Ensenso_DEPTH.yml) reaches stderr, never the
    script's stdout, as the CLI's log lines do."""
    run_cli("analytic-scene", "--out", tmp_path, "--views", "1")
    (tmp_path / "cam" / "Ensenso_DEPTH.yml").unlink()
    script = f"import binfuse; binfuse.read_robi_scene({str(tmp_path / 'Analytic' / 'Scene_1')!r})"
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=os.environ.copy())
    assert result.returncode == 0, result.stderr
    assert result.stdout == ""
    assert "Ensenso_DEPTH.yml is missing" in result.stderr
