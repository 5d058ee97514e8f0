"""Paths as YAML in the shape of a ROS ``nav_msgs/Path`` message.

Each pose has ``position`` (x, y, z = 0) and ``orientation``, the quaternion of the heading of
the segment leaving the point (the last point keeps the heading of the segment before it).
The file can be handed to ``ros2 topic pub`` or read back with :func:`read_path_yaml`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import IO, Any

import numpy as np
import yaml
from numpy.typing import ArrayLike, NDArray

from ..errors import IapfError
from .files import atomic_write
from .reading import load_yaml

__all__ = ["write_path_yaml", "read_path_yaml", "headings"]


def headings(xy: NDArray[np.float64]) -> NDArray[np.float64]:
    """Yaw (radians) at each point: the direction to the next point.

    The last point, and any repeated point, keeps the heading before it (0 at the start).

    Examples
    --------
    >>> headings(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])).tolist()
    [0.0, 1.5707963267948966, 1.5707963267948966]
    """
    yaw = np.zeros(len(xy))
    previous = 0.0
    for i in range(len(xy)):
        if i + 1 < len(xy):
            dx, dy = (float(v) for v in xy[i + 1] - xy[i])
            if dx != 0.0 or dy != 0.0:
                previous = math.atan2(dy, dx)
        yaw[i] = previous
    return yaw


def _as_path(xy: ArrayLike) -> NDArray[np.float64]:
    try:
        p = np.asarray(xy, dtype=np.float64)
    except (TypeError, ValueError):
        raise IapfError("path must be an (N, 2) array of numbers") from None
    if p.ndim != 2 or p.shape[1] != 2:
        raise IapfError(f"path must be an (N, 2) array, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise IapfError("path must hold finite numbers, got NaN or inf")
    return p


def write_path_yaml(path: str | Path, xy: ArrayLike, *, frame_id: str = "map") -> Path:
    """Write a path ``(N, 2)`` as ``nav_msgs/Path``-like YAML, atomically.

    Examples
    --------
    >>> import tempfile, os
    >>> f = write_path_yaml(os.path.join(tempfile.mkdtemp(), "p.yaml"), [[0, 0], [0, 2]])
    >>> print(f.read_text().splitlines()[1])
      frame_id: map
    >>> read_path_yaml(f).tolist()
    [[0.0, 0.0], [0.0, 2.0]]
    """
    if not isinstance(frame_id, str):
        raise IapfError(f"frame_id must be a string, got {frame_id!r}")
    p = _as_path(xy)
    poses = []
    for (x, y), yaw in zip(p, headings(p), strict=True):
        position = {"x": float(x), "y": float(y), "z": 0.0}
        orientation = {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2), "w": math.cos(yaw / 2)}
        poses.append({"pose": {"position": position, "orientation": orientation}})
    doc = {"header": {"frame_id": frame_id}, "poses": poses}

    def body(fh: IO[str]) -> None:
        yaml.safe_dump(doc, fh, sort_keys=False)

    return atomic_write(path, body)


def _position(path: Path, i: int, pose: Any) -> tuple[float, float]:
    try:
        position = pose["pose"]["position"]
        x, y = position["x"], position["y"]
    except (KeyError, TypeError):
        raise IapfError(f"{path}: poses[{i}] lacks pose.position.x / .y") from None
    for key, v in (("x", x), ("y", y)):
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise IapfError(
                f"{path}: poses[{i}].pose.position.{key} must be a finite number, got {v!r}"
            )
    return (float(x), float(y))


def read_path_yaml(path: str | Path) -> NDArray[np.float64]:
    """Read the positions of a path written by :func:`write_path_yaml`: ``(N, 2) float64``.

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "p.yaml")
    >>> _ = open(f, "w").write("poses:\\n- pose: {position: {x: 1.5, y: -2}}\\n")
    >>> read_path_yaml(f).tolist()
    [[1.5, -2.0]]
    """
    path = Path(path)
    doc = load_yaml(path, "path YAML", IapfError, invalid="cannot read path YAML")
    if not isinstance(doc, dict) or not isinstance(doc.get("poses"), list):
        raise IapfError(f"{path}: expected a mapping with a list under key 'poses'")
    xy = [_position(path, i, pose) for i, pose in enumerate(doc["poses"])]
    return np.array(xy, dtype=np.float64).reshape(-1, 2)
