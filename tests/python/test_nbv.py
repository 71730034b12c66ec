"""binfuse.plan_views against `binfuse nbv` on the same small simulated scene (the same plan: views,
predicted and realised gains; the same mesh size), and its bad inputs (binfuse.Error naming the
argument)."""
import json

import binfuse
import pytest

from conftest import run_cli

QUICK = {"voxel_mm": 1.5, "truncation_mm": 4.5, "ray_stride_px": 4}


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    root = tmp_path_factory.mktemp("nbv")
    run_cli("simulate", "--out", root, "--object", "Gear", "--bin", "full", "--views", 5, "--scale", 0.25,
            "--seed", 21)
    return root / "Gear" / "Scene_1"


def test_plan_views_equals_the_cli(scene, tmp_path):
    plan = binfuse.plan_views(scene, budget=3, start="view_1", **QUICK)
    out = tmp_path / "plan.json"
    run_cli("nbv", scene, "--budget", 3, "--start", "view_1", "--out", out, "--voxel-mm", 1.5, "--truncation-mm", 4.5,
            "--ray-stride-px", 4)
    cli = json.loads(out.read_text())
    assert [s["view"] for s in plan["steps"]] == [s["view"] for s in cli["steps"]]
    assert plan["steps"][0]["view"] == "view_1"
    assert len({s["view"] for s in plan["steps"]}) == 3
    for a, b in zip(plan["steps"], cli["steps"]):
        assert a["predicted_bits"] == b["predicted_bits"]
        assert a["realised_bits"] == b["realised_bits"]
    assert plan["mesh"].vertices.shape == (cli["mesh_vertices"], 3)
    # The realised gains add up to the fall of the grid's uncertainty.
    total = plan["initial_uncertainty_bits"] - plan["steps"][-1]["uncertainty_bits"]
    assert sum(s["realised_bits"] for s in plan["steps"]) == pytest.approx(total, rel=1e-9)


def test_plan_views_tau_floor_equals_the_cli(scene, tmp_path):
    # min_tau_mm is `binfuse nbv --min-tau-mm`: the same plan from both, and a floor far above this
    # scene's sigmas (0.05-1 mm) changes what the PSDF believes, so the gains differ from no floor.
    plan = binfuse.plan_views(scene, budget=2, start="view_1", min_tau_mm=2.0, **QUICK)
    out = tmp_path / "plan.json"
    run_cli("nbv", scene, "--budget", 2, "--start", "view_1", "--out", out, "--voxel-mm", 1.5, "--truncation-mm", 4.5,
            "--ray-stride-px", 4, "--min-tau-mm", 2.0)
    cli = json.loads(out.read_text())
    assert [s["view"] for s in plan["steps"]] == [s["view"] for s in cli["steps"]]
    for a, b in zip(plan["steps"], cli["steps"]):
        assert a["predicted_bits"] == b["predicted_bits"]
        assert a["realised_bits"] == b["realised_bits"]
    plain = binfuse.plan_views(scene, budget=2, start="view_1", **QUICK)
    assert plain["steps"][1]["realised_bits"] != plan["steps"][1]["realised_bits"]


def test_plan_views_bad_inputs(scene):
    with pytest.raises(binfuse.Error, match="budget_views"):
        binfuse.plan_views(scene, budget=0, **QUICK)
    with pytest.raises(binfuse.Error, match="budget_views"):
        binfuse.plan_views(scene, budget=6, **QUICK)
    with pytest.raises(binfuse.Error, match="start_view"):
        binfuse.plan_views(scene, budget=2, start="view_9", **QUICK)
    with pytest.raises(binfuse.Error, match="min_tau_mm"):
        binfuse.plan_views(scene, budget=2, min_tau_mm=-1.0, **QUICK)
    with pytest.raises(binfuse.Error, match="roi_mm"):
        binfuse.plan_views(scene, budget=2, roi_mm=[0, 0, 0, 1, 1], **QUICK)
    with pytest.raises(binfuse.Error):
        binfuse.plan_views(scene.parent / "missing", budget=2, **QUICK)
