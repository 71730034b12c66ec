"""Shared fixtures of the Python module's tests (run by ctest with PYTHONPATH at the build's python folder)."""
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("BINFUSE_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
SHARED_DATA = pathlib.Path(os.environ.get("BINFUSE_SHARED_DATA", SOURCE_DIR.parent / "shared" / "data"))
BINARY = pathlib.Path(os.environ.get("BINFUSE_BINARY", SOURCE_DIR / "build" / "release" / "bin" / "binfuse"))
SEVEN_SCENES = SOURCE_DIR / "data" / "manifests" / "7scenes-frames-150-199.json"
ROBI_SAMPLE = SHARED_DATA / "robi-sample" / "Zigzag" / "Scene_1"


def require_shared(path):
    """Skips the test (with the reason) when a shared data folder is absent."""
    if not path.exists():
        pytest.skip(f"shared data {path} is absent (it lives in ../shared/data beside the checkout)")


def run_cli(*args):
    """Runs the binfuse CLI; fails the test with its output when it exits non-zero."""
    result = subprocess.run([str(BINARY), *map(str, args)], capture_output=True, text=True)
    assert result.returncode == 0, f"binfuse {' '.join(map(str, args))} failed:\n{result.stdout}\n{result.stderr}"
    return result.stdout
