"""Shared fixtures: the repository's paths and the paper's plant (Table I)."""

import json
import os
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

import invariance_control as ic

REPO = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "scenarios"

# Table I: M = 15 kg I3, gamma = -18 m/s^2; the three fixed planes and h1.
MASS = [15.0, 15.0, 15.0]
NORMALS = [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.86, 1.0, 0.0]]
OFFSETS = [0.57, 0.13, -0.70, -1.0]
GAMMA = -18.0


@pytest.fixture
def paper_model():
    return ic.cartesian_robot(MASS, NORMALS, OFFSETS, GAMMA)


@pytest.fixture
def fast_paper_scenario(tmp_path):
    """The paper's scenario with the circle run in 10 s instead of 60 s, so that
    every law corrects within a short run."""
    text = (SCENARIOS / "paper-fig3.toml").read_text()
    text = text.replace("end_time = 60.0 ", "end_time = 10.0 ")
    text = text.replace("duration = 60.0", "duration = 10.0")
    assert "end_time = 10.0" in text and "duration = 10.0" in text
    path = tmp_path / "paper-fig3-fast.toml"
    path.write_text(text)
    return path


@pytest.fixture
def invctl():
    """The `invctl` binary: $INVCTL, else the workspace's release or debug build
    in cargo's target directory (scripts/test-python builds the release one)."""
    candidates = [os.environ.get("INVCTL")] + [
        target_directory() / profile / "invctl" for profile in ("release", "debug")
    ]
    for candidate in candidates:
        if candidate and pathlib.Path(candidate).is_file():
            return pathlib.Path(candidate)
    found = shutil.which("invctl")
    if found:
        return pathlib.Path(found)
    pytest.fail("invctl not found: run `cargo build --release -p invctl` or set INVCTL")


def target_directory():
    """Where cargo builds the workspace: $CARGO_TARGET_DIR or a cargo
    configuration may put it outside the repository, so cargo is asked."""
    try:
        out = subprocess.run(
            ["cargo", "metadata", "--format-version", "1", "--no-deps"],
            cwd=REPO, capture_output=True, text=True, check=True,
        ).stdout
        return pathlib.Path(json.loads(out)["target_directory"])
    except (OSError, subprocess.CalledProcessError, ValueError, KeyError):
        return REPO / "target"


def states_near_the_corner(count, seed=7):
    """States around the upper right corner of the paper's workspace, moving
    outwards, where several constraints are active."""
    rng = np.random.default_rng(seed)
    q = rng.uniform([0.66, 0.38, -0.01], [0.70, 0.43, 0.01], size=(count, 3))
    v = rng.uniform([-0.1, -0.1, -0.05], [0.4, 0.4, 0.05], size=(count, 3))
    return np.hstack([q, v])
