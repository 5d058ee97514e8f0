"""Tests of iapf.io.paths: paths as nav_msgs/Path-like YAML."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from iapf.errors import IapfError
from iapf.io.paths import headings, read_path_yaml, write_path_yaml


def _quaternions(path: Path) -> list[tuple[float, float, float, float]]:
    doc = yaml.safe_load(path.read_text())
    out = []
    for pose in doc["poses"]:
        q = pose["pose"]["orientation"]
        out.append((q["x"], q["y"], q["z"], q["w"]))
    return out


def test_round_trip_is_exact(tmp_path: Path) -> None:
    xy = np.random.default_rng(3).normal(scale=10.0, size=(25, 2))
    path = write_path_yaml(tmp_path / "path.yaml", xy)
    assert path == tmp_path / "path.yaml"
    back = read_path_yaml(path)
    assert back.dtype == np.float64 and back.shape == (25, 2)
    np.testing.assert_array_equal(back, xy)
    assert [p.name for p in tmp_path.iterdir()] == ["path.yaml"]


def test_layout(tmp_path: Path) -> None:
    path = write_path_yaml(tmp_path / "p.yaml", [[1.0, 2.0], [2.0, 2.0]], frame_id="odom")
    doc = yaml.safe_load(path.read_text())
    assert doc == {
        "header": {"frame_id": "odom"},
        "poses": [
            {
                "pose": {
                    "position": {"x": 1.0, "y": 2.0, "z": 0.0},
                    "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
                }
            },
            {
                "pose": {
                    "position": {"x": 2.0, "y": 2.0, "z": 0.0},
                    "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
                }
            },
        ],
    }


def test_quaternion_of_a_90_degree_segment(tmp_path: Path) -> None:
    path = write_path_yaml(tmp_path / "p.yaml", [[0.0, 0.0], [0.0, 1.0]])
    q = (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))
    assert _quaternions(path) == [q, q]  # the last point keeps the previous heading


def test_headings_follow_each_segment(tmp_path: Path) -> None:
    # east, north, west, repeated point (keeps west), south; last keeps south
    xy = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 1], [0, 0]], dtype=float)
    yaw = headings(xy)
    assert yaw.tolist() == [0.0, math.pi / 2, math.pi, math.pi, -math.pi / 2, -math.pi / 2]
    quats = _quaternions(write_path_yaml(tmp_path / "p.yaml", xy))
    assert [q[2] for q in quats] == [math.sin(a / 2) for a in yaw]
    assert [q[3] for q in quats] == [math.cos(a / 2) for a in yaw]


def test_single_point_and_empty_path(tmp_path: Path) -> None:
    one = write_path_yaml(tmp_path / "one.yaml", [[3.0, 4.0]])
    assert _quaternions(one) == [(0.0, 0.0, 0.0, 1.0)]
    assert read_path_yaml(one).tolist() == [[3.0, 4.0]]
    empty = write_path_yaml(tmp_path / "empty.yaml", np.zeros((0, 2)))
    assert read_path_yaml(empty).shape == (0, 2)


@pytest.mark.parametrize(
    ("xy", "message"),
    [
        ([1.0, 2.0], r"path must be an \(N, 2\) array, got shape \(2,\)"),
        ([[1.0, 2.0, 3.0]], r"path must be an \(N, 2\) array, got shape \(1, 3\)"),
        ([[1.0, float("nan")]], r"path must hold finite numbers"),
        ([["a", "b"]], r"path must be an \(N, 2\) array of numbers"),
    ],
)
def test_bad_paths_write_nothing(tmp_path: Path, xy: object, message: str) -> None:
    with pytest.raises(IapfError, match=message):
        write_path_yaml(tmp_path / "p.yaml", xy)  # type: ignore[arg-type]
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[1, 2]\n", r"expected a mapping with a list under key 'poses'"),
        ("poses: 3\n", r"expected a mapping with a list under key 'poses'"),
        ("poses:\n- pose: {position: {x: 1.0}}\n", r"poses\[0\] lacks pose.position.x / .y"),
        ("poses:\n- {}\n", r"poses\[0\] lacks pose.position.x / .y"),
        (
            "poses:\n- pose: {position: {x: 1.0, y: .nan}}\n",
            r"poses\[0\].pose.position.y must be a finite number, got nan",
        ),
        (
            "poses:\n- pose: {position: {x: '1', y: 0}}\n",
            r"poses\[0\].pose.position.x must be a finite number, got '1'",
        ),
        ("poses: [unclosed\n", r"cannot read path YAML"),
    ],
)
def test_bad_files(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "p.yaml"
    path.write_text(text)
    with pytest.raises(IapfError, match=re.escape(f"{path}: ") + message):
        read_path_yaml(path)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(IapfError, match=r"cannot read path YAML"):
        read_path_yaml(tmp_path / "none.yaml")
