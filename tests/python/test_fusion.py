"""The volumes against analytic truth: planes at known depths give vertices on the plane, and every
observed voxel holds the SPEC §6 running mean (TSDF) or the SPEC §7 posterior (PSDF) computed here in
plain numpy, independently of the C++ update code."""
import pathlib
import re
import threading
import time

import numpy as np
import pytest

import binfuse

W, H = 48, 40
CAM = binfuse.Camera(width=W, height=H, fx=40.0, fy=40.0, cx=(W - 1) / 2, cy=(H - 1) / 2)


def plane(z):
    return np.full((H, W), z, dtype=np.float32)


def look_down_tilted(deg, distance):
    """Camera at `distance` mm above the world plane z = 0, looking down (-z), rotated `deg` about x."""
    a = np.radians(deg)
    # Camera axes in the world: x right, y down (image), z forward = towards the plane.
    R_tilt = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    R_down = np.diag([1.0, -1.0, -1.0])  # camera z = world -z
    T = np.eye(4)
    T[:3, :3] = R_down @ R_tilt
    T[:3, 3] = [3.0, -5.0, distance]
    return T


def test_module_version_is_the_project_version():
    cmake = (pathlib.Path(__file__).resolve().parents[2] / "CMakeLists.txt").read_text()
    assert re.search(r"project\(binfuse VERSION ([0-9.]+)", cmake).group(1) == binfuse.__version__


def test_an_observation_fuses_like_the_arrays_it_came_from():
    depth = plane(500.0)
    depth[10:20, 5:30] = 480.0  # a step, so that the geometric sigma is not uniform
    pi = np.full((H, W), 0.7, np.float32)
    obs = binfuse.observe(depth, CAM, np.eye(4), inlier_probability=pi, name="f0")
    assert obs.name == "f0" and obs.depth_mm is depth and obs.inlier_probability is pi
    for make in (lambda: binfuse.TsdfVolume(voxel_mm=2.0, truncation_mm=6.0),
                 lambda: binfuse.PsdfVolume(voxel_mm=2.0, truncation_mm=6.0)):
        direct, via = make(), make()
        kwargs = {} if isinstance(direct, binfuse.TsdfVolume) else {"inlier_probability": pi}
        direct.integrate(depth, CAM, np.eye(4), **kwargs)
        via.integrate_observation(obs)
        a, b = direct.voxels(), via.voxels()
        assert a.keys() == b.keys() and len(a["centres"]) > 1000
        for key in a:
            np.testing.assert_array_equal(a[key], b[key])


def test_camera_and_rig_round_trip():
    assert CAM.width == W and CAM.height == H and CAM.fx == 40.0 and CAM.cx == pytest.approx(23.5)
    assert CAM == binfuse.Camera(width=W, height=H, fx=40.0, fy=40.0, cx=23.5, cy=19.5)
    assert CAM.scaled(0.5).width == 24
    rig = binfuse.StereoRig.ensenso_default()
    assert (rig.left.width, rig.left.height) == (1280, 1024)
    assert rig.baseline_mm == pytest.approx(101.1839)
    assert binfuse.StereoRig(CAM, CAM, baseline_mm=50.0).baseline_mm == 50.0


def test_tsdf_plane_vertices_lie_at_the_depth():
    volume = binfuse.TsdfVolume(voxel_mm=2.0, truncation_mm=6.0)
    stats = volume.integrate(plane(500.0), CAM, np.eye(4))
    assert stats["valid_pixels"] == W * H
    mesh = volume.extract_mesh()
    assert mesh.num_vertices > 1000 and mesh.num_triangles > 1000
    v = mesh.vertices
    assert v.dtype == np.float32 and v.shape == (mesh.num_vertices, 3) and mesh.triangles.dtype == np.uint32
    np.testing.assert_allclose(v[:, 2], 500.0, atol=1e-3)
    # Inside the frustum at 500 mm (half-width (W/2) / fx * 500 = 300 mm), plus one voxel.
    assert np.abs(v[:, 0]).max() <= 0.5 * W / CAM.fx * 500.0 + 2.0
    assert np.abs(v[:, 0]).max() >= 0.5 * W / CAM.fx * 500.0 - 6.0
    np.testing.assert_allclose(mesh.normals, np.tile([0.0, 0.0, -1.0], (mesh.num_vertices, 1)), atol=1e-5)
    assert mesh.triangles.max() < mesh.num_vertices
    np.testing.assert_array_equal(mesh.attributes["weight"], 1.0)
    # Area of the meshed plane ~ the frustum's footprint (the border cubes are cut off).
    assert 0.8 * (W / CAM.fx * 500.0) * (H / CAM.fy * 500.0) < mesh.surface_area() <= (W / 40 * 500) * (H / 40 * 500)


def test_tsdf_tilted_plane_in_world_coordinates():
    # A narrow camera: a pixel covers 1 mm at 400 mm. The integrator reads the depth of the nearest
    # pixel, so on a plane tilted by up to theta (view tilt plus ray angle) a voxel's F is off by up
    # to half a pixel's footprint x tan(theta): 0.5 mm x tan(15 + 11 deg) = 0.25 mm.
    cam = binfuse.Camera(width=160, height=120, fx=400.0, fy=400.0, cx=79.5, cy=59.5)
    volume = binfuse.TsdfVolume(voxel_mm=1.0, truncation_mm=3.0)
    for deg in (0.0, 10.0, -15.0):
        T = look_down_tilted(deg, 400.0)
        # Depth of the world plane z = 0 along each pixel's optical axis: z_cam of the ray's hit.
        u, v = np.meshgrid(np.arange(cam.width), np.arange(cam.height))
        rays = np.stack([(u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, np.ones_like(u, dtype=float)], -1)
        d_world = rays @ T[:3, :3].T
        depth = (-T[2, 3] / d_world[..., 2]).astype(np.float32)
        volume.integrate(depth, cam, T)
    mesh = volume.extract_mesh()
    assert mesh.num_vertices > 1000
    assert np.abs(mesh.vertices[:, 2]).max() < 0.25
    assert np.median(np.abs(mesh.vertices[:, 2])) < 0.05
    assert np.median(mesh.normals[:, 2]) > 0.99  # towards the cameras (+z)


def test_counts_and_voxel_export():
    volume = binfuse.TsdfVolume(voxel_mm=2.0, truncation_mm=6.0, block_size=4)
    assert (volume.num_blocks, volume.num_voxels, volume.observed_voxels) == (0, 0, 0)
    volume.integrate(plane(500.0), CAM, np.eye(4))
    assert volume.block_size == 4 and volume.voxel_mm == 2.0 and volume.truncation_mm == 6.0
    assert volume.num_voxels == volume.num_blocks * 4**3
    vox = volume.voxels()
    assert len(vox["sdf"]) == volume.observed_voxels and vox["centres"].shape == (volume.observed_voxels, 3)
    # Voxel centres are at (i + 0.5) * voxel size; every observed voxel projects into the image.
    np.testing.assert_allclose(np.mod(vox["centres"], 2.0), 1.0, atol=1e-4)
    c = vox["centres"]
    u = CAM.fx * c[:, 0] / c[:, 2] + CAM.cx
    assert u.min() >= -0.5 and u.max() < W - 0.5


def tsdf_reference(depths, z, t):
    """SPEC §6: the mean of the clamped projective SDF over the views that reached the voxel."""
    F = np.clip(np.array(depths)[:, None] - z[None, :], None, t)
    return F.mean(axis=0)


def test_tsdf_voxels_hold_the_running_mean():
    depths, t = [500.0, 501.3, 499.1], 6.0
    volume = binfuse.TsdfVolume(voxel_mm=2.0, truncation_mm=t)
    for d in depths:
        volume.integrate(plane(d), CAM, np.eye(4))
    vox = volume.voxels()
    every = vox["weight"] == len(depths)  # voxels every view updated (in order)
    assert every.sum() > 1000
    np.testing.assert_allclose(vox["sdf"][every], tsdf_reference(depths, vox["centres"][every, 2], t), atol=2e-5)
    # And W_thr: only voxels seen 3 times are meshed at min_weight 3, on the mean surface.
    mesh = volume.extract_mesh(min_weight=3)
    np.testing.assert_allclose(mesh.vertices[:, 2], np.mean(depths), atol=1e-3)


def psdf_reference(F, tau, pi, kappa, t, eps=1e-4):
    """SPEC §7 in float64, textbook form (Vogiatzis & Hernandez): Gaussian x Beta posterior per voxel."""
    pi = np.clip(pi, eps, 1 - eps)
    mu, s2 = F[0].copy(), np.full_like(F[0], tau[0] ** 2)
    a, b = kappa * pi[0], kappa * (1 - pi[0])
    for k in range(1, len(F)):
        tau2 = tau[k] ** 2
        var = s2 + tau2
        m = (mu * tau2 + F[k] * s2) / var
        s = s2 * tau2 / var
        c1 = pi[k] * np.exp(-0.5 * (F[k] - mu) ** 2 / var) / np.sqrt(2 * np.pi * var)
        c2 = (1 - pi[k]) / (2 * t)
        C1, C2 = c1 / (c1 + c2), c2 / (c1 + c2)
        mu_new = C1 * m + C2 * mu
        s2 = C1 * (s + m * m) + C2 * (s2 + mu * mu) - mu_new**2
        mu = mu_new
        f = C1 * (a + 1) / (a + b + 1) + C2 * a / (a + b + 1)
        e = C1 * (a + 1) * (a + 2) / ((a + b + 1) * (a + b + 2)) + C2 * a * (a + 1) / ((a + b + 1) * (a + b + 2))
        a = (e - f) / (f - e / f)
        b = a * (1 - f) / f
    return mu, np.sqrt(s2), a / (a + b)


def fuse_planes(volume, depths, taus, pis, t):
    """Fuses one fronto-parallel plane per (depth, tau, pi); returns the voxels observed by every
    view and their F per view (clamped at t, as the engine clamps)."""
    for d, tau, p in zip(depths, taus, pis):
        volume.integrate(plane(d), CAM, np.eye(4), sigma_mm=np.full((H, W), tau, np.float32),
                         inlier_probability=np.full((H, W), p, np.float32))
    vox = volume.voxels()
    every = vox["count"] == len(depths)
    assert every.sum() > 1000
    z = vox["centres"][every, 2].astype(np.float64)
    return vox, every, np.clip(np.array(depths)[:, None] - z[None, :], None, t)


def test_psdf_voxels_hold_the_posterior():
    depths, taus, pis, t, kappa = [500.0, 500.6, 499.7, 500.2], [0.4, 0.3, 0.5, 0.35], [0.9, 0.6, 0.8, 0.3], 3.0, 5.0
    volume = binfuse.PsdfVolume(voxel_mm=1.0, truncation_mm=t, kappa=kappa)
    assert volume.kappa == kappa and volume.variant == "psdf"
    vox, every, F = fuse_planes(volume, depths, taus, pis, t)
    mu, sigma, pi = psdf_reference(F, np.array(taus), np.array(pis), kappa, t)
    np.testing.assert_allclose(vox["mu"][every], mu, rtol=1e-4, atol=1e-4)
    np.testing.assert_allclose(vox["sigma"][every], sigma, rtol=1e-3, atol=1e-5)
    np.testing.assert_allclose(vox["inlier_probability"][every], pi, rtol=1e-4, atol=1e-5)
    # The surface: converged voxels near the depths, vertices where mu crosses 0 (between the depths).
    mesh = volume.extract_mesh(sigma_threshold_mm=1.0, inlier_threshold=0.3)
    assert mesh.num_vertices > 500
    assert np.abs(mesh.vertices[:, 2] - 500.15).max() < 0.5
    assert set(mesh.attributes) == {"sigma", "inlier_probability"}
    assert mesh.attributes["sigma"].max() < 1.0 and mesh.attributes["inlier_probability"].min() > 0.3
    # A strict gate removes everything: no voxel has pi above 0.99.
    assert volume.extract_mesh(inlier_threshold=0.99).num_vertices == 0


def test_psdf_tau_floor_is_the_posterior_of_the_floored_taus():
    # taus below the 0.45 mm floor fuse as 0.45 mm (the reference gets the floored taus by hand).
    depths, taus, pis, t, kappa = [500.0, 500.6, 499.7, 500.2], [0.1, 0.3, 0.5, 0.05], [0.9, 0.6, 0.8, 0.7], 3.0, 5.0
    volume = binfuse.PsdfVolume(voxel_mm=1.0, truncation_mm=t, kappa=kappa, min_tau_mm=0.45)
    assert volume.min_tau_mm == 0.45
    vox, every, F = fuse_planes(volume, depths, taus, pis, t)
    mu, sigma, pi = psdf_reference(F, np.array([0.45, 0.45, 0.5, 0.45]), np.array(pis), kappa, t)
    np.testing.assert_allclose(vox["mu"][every], mu, rtol=1e-4, atol=1e-4)
    np.testing.assert_allclose(vox["sigma"][every], sigma, rtol=1e-3, atol=1e-5)
    np.testing.assert_allclose(vox["inlier_probability"][every], pi, rtol=1e-4, atol=1e-5)
    unfloored = psdf_reference(F, np.array(taus), np.array(pis), kappa, t)[0]
    assert np.abs(unfloored - mu).max() > 0.01  # the floor changed the result
    with pytest.raises(binfuse.Error, match="min_tau_mm"):
        binfuse.PsdfVolume(min_tau_mm=-1.0)


def test_geometric_sigma_of_a_plane_is_small_and_grows_with_noise():
    rng = np.random.default_rng(3)
    flat = binfuse.geometric_sigma(plane(500.0), CAM)
    assert flat.shape == (H, W) and flat.dtype == np.float32
    noisy_depth = (plane(500.0) + rng.normal(0, 2.0, (H, W))).astype(np.float32)
    noisy = binfuse.geometric_sigma(noisy_depth, CAM)
    assert np.nanmedian(noisy) > 5 * np.nanmedian(flat)
    # The PSDF computes the same sigma itself when sigma_mm is None.
    obs = binfuse.observe(noisy_depth, CAM, np.eye(4))
    np.testing.assert_array_equal(obs.sigma_mm, noisy)
    assert obs.inlier_probability is None and obs.depth_mm is noisy_depth  # the caller's array, not a copy


def test_save_and_load_round_trip(tmp_path):
    volume = binfuse.PsdfVolume(voxel_mm=1.0, truncation_mm=3.0)
    pi = np.full((H, W), 0.8, np.float32)
    volume.integrate(plane(500.0), CAM, np.eye(4), inlier_probability=pi)
    volume.save(tmp_path / "a.bfv")
    loaded = binfuse.PsdfVolume.load(tmp_path / "a.bfv")
    assert (loaded.voxel_mm, loaded.truncation_mm, loaded.num_blocks) == (1.0, 3.0, volume.num_blocks)
    # Fusing more views into the loaded volume = fusing them all at once.
    for v in (volume, loaded):
        v.integrate(plane(500.4), CAM, np.eye(4), inlier_probability=pi)
    volume.save(tmp_path / "b.bfv")
    loaded.save(tmp_path / "c.bfv")
    assert (tmp_path / "b.bfv").read_bytes() == (tmp_path / "c.bfv").read_bytes()
    tsdf = binfuse.TsdfVolume(voxel_mm=2.0, truncation_mm=6.0)
    tsdf.integrate(plane(450.0), CAM, np.eye(4))
    tsdf.save(tmp_path / "t.bfv")
    again = binfuse.TsdfVolume.load(tmp_path / "t.bfv")
    np.testing.assert_array_equal(again.extract_mesh().vertices, tsdf.extract_mesh().vertices)
    # Meshes to PLY and back.
    mesh = tsdf.extract_mesh()
    mesh.save_ply(tmp_path / "m.ply")
    back = binfuse.Mesh.load_ply(tmp_path / "m.ply")
    np.testing.assert_array_equal(back.vertices, mesh.vertices)
    np.testing.assert_array_equal(back.triangles, mesh.triangles)


def test_a_loaded_volume_goes_on_with_its_recorded_settings(tmp_path):
    # The file records kappa and the tau floor (TSDF: the weight cap): a load without them goes on
    # with them, bit for bit as the volume that was saved; a different value is refused, naming it.
    pi = np.full((H, W), 0.8, np.float32)
    volume = binfuse.PsdfVolume(voxel_mm=1.0, truncation_mm=3.0, kappa=5.0, min_tau_mm=0.3)
    volume.integrate(plane(500.0), CAM, np.eye(4), inlier_probability=pi)
    volume.save(tmp_path / "k.bfv")
    loaded = binfuse.PsdfVolume.load(tmp_path / "k.bfv")
    assert (loaded.kappa, loaded.min_tau_mm) == (5.0, 0.3)
    for v in (volume, loaded):
        v.integrate(plane(500.6), CAM, np.eye(4), inlier_probability=pi)
    volume.save(tmp_path / "k2.bfv")
    loaded.save(tmp_path / "l2.bfv")
    assert (tmp_path / "k2.bfv").read_bytes() == (tmp_path / "l2.bfv").read_bytes()
    assert binfuse.PsdfVolume.load(tmp_path / "k.bfv", kappa=5.0).kappa == 5.0  # the same value: fine
    with pytest.raises(binfuse.Error, match="kappa = 10 differs from the loaded volume's 5") as e:
        binfuse.PsdfVolume.load(tmp_path / "k.bfv", kappa=10.0)
    assert e.value.where == "kappa"
    with pytest.raises(binfuse.Error, match="min_tau_mm"):
        binfuse.PsdfVolume.load(tmp_path / "k.bfv", min_tau_mm=0.0)
    capped = binfuse.TsdfVolume(voxel_mm=2.0, truncation_mm=6.0, max_weight=2.0)
    capped.integrate(plane(450.0), CAM, np.eye(4))
    capped.save(tmp_path / "c.bfv")
    assert binfuse.TsdfVolume.load(tmp_path / "c.bfv").max_weight == 2.0
    with pytest.raises(binfuse.Error, match="max_weight = 0 differs"):
        binfuse.TsdfVolume.load(tmp_path / "c.bfv", max_weight=0.0)


def test_mesh_arrays_outlive_the_mesh_and_volume():
    volume = binfuse.TsdfVolume(voxel_mm=2.0, truncation_mm=6.0)
    volume.integrate(plane(500.0), CAM, np.eye(4))
    vertices = volume.extract_mesh().vertices  # the mesh object itself is gone after this line
    del volume
    np.testing.assert_allclose(vertices[:, 2], 500.0, atol=1e-3)


def test_threads_fuse_into_one_volume_as_in_one_thread():
    """integrate releases the GIL and locks the volume: four threads give the sequential result."""
    depths = [500.0, 500.5, 499.5, 500.25]
    sequential = binfuse.TsdfVolume(voxel_mm=2.0, truncation_mm=6.0)
    for d in depths:
        sequential.integrate(plane(d), CAM, np.eye(4))
    parallel = binfuse.TsdfVolume(voxel_mm=2.0, truncation_mm=6.0)
    threads = [threading.Thread(target=parallel.integrate, args=(plane(d), CAM, np.eye(4))) for d in depths]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    a, b = sequential.voxels(), parallel.voxels()
    # Blocks are allocated in the order the views came: compare voxel by voxel, sorted by centre.
    for v in (a, b):
        order = np.lexsort(v["centres"].T)
        for key in v:
            v[key] = v[key][order]
    np.testing.assert_array_equal(a["centres"], b["centres"])
    np.testing.assert_array_equal(a["weight"], b["weight"])
    # The running mean depends on the order only through rounding.
    np.testing.assert_allclose(a["sdf"], b["sdf"], atol=1e-5)


def test_long_calls_release_the_gil():
    """While one thread integrates (or meshes) a 640 x 512 view, Python code in another thread keeps
    running. With the GIL held the loop below only runs outside the call (a few 5 ms switch
    intervals): 1 % of its free-running count during a GIL-holding 2.3 s Mesh.save_ply, measured.
    Released, it ran at 33 % of that count beside the integrator's threads on 2 cores; the test
    asks for 5 %."""
    cam = binfuse.StereoRig.ensenso_default().scaled(0.5).left  # 640 x 512
    depth = np.full((cam.height, cam.width), 600.0, np.float32)
    pi = np.full_like(depth, 0.8)
    volume = binfuse.PsdfVolume(voxel_mm=1.0, truncation_mm=3.0)
    ticks, start = 0, time.perf_counter()
    while time.perf_counter() - start < 0.2:
        ticks += 1
    rate = ticks / (time.perf_counter() - start)  # loop iterations per second, free running
    # Each call repeated so that it lasts well over 0.2 s also on a fast, idle machine.
    for call in (lambda: [volume.integrate(depth, cam, np.eye(4), inlier_probability=pi) for _ in range(3)],
                 lambda: [volume.extract_mesh() for _ in range(3)]):
        worker = threading.Thread(target=call)
        ticks = 0
        start = time.perf_counter()
        worker.start()
        while worker.is_alive():
            ticks += 1
        worker.join()
        seconds = time.perf_counter() - start
        assert seconds > 0.2, "the call is too short to tell"
        assert ticks > 0.05 * rate * seconds, f"{ticks} loop iterations in {seconds:.2f} s (free: {rate:.0f}/s)"
    assert volume.observed_voxels > 0
