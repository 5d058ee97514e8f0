"""A drive as a ROS 2 bag (MCAP, written with ``rosbags``): it opens in Foxglove or RViz.

Topics: ``/scan`` (``sensor_msgs/LaserScan``, frame ``base_link``), ``/odom``
(``nav_msgs/Odometry``, ``map`` to ``base_link``), ``/tf`` (the same transform),
``/cmd_vel`` (``geometry_msgs/Twist``), ``/plan`` (``nav_msgs/Path``, at each plan) and
``/map`` (``nav_msgs/OccupancyGrid``: the robot's own map, as recorded, when it changed),
``/people/markers`` (``visualization_msgs/MarkerArray``: a cylinder per person, stable ids,
when there are people), ``/people/tracks`` (the same, of the tracks the controller
received, when a step had one). ``/scan`` carries the laser's own ``range_min`` and ``range_max``.
Messages are made as they are written (a large map is megabytes a message). A path ending in
``.mcap`` gets a single MCAP file; any other path a rosbag2 folder (``ros2 bag play``).
Both are written beside the target and renamed into place: nothing is half-written.
"""

from __future__ import annotations

import heapq
import math
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from .core_world import ParameterError
from .result import DriveResult

__all__ = ["write_bag", "is_bag_folder", "check_bag_target"]


def _stamp(types: Any, t: float) -> Any:
    sec = int(math.floor(t))
    return types["builtin_interfaces/msg/Time"](
        sec=sec, nanosec=int(round((t - sec) * 1e9)) % 1_000_000_000
    )


def _pose(types: Any, x: float, y: float, yaw: float) -> Any:
    g = types
    return g["geometry_msgs/msg/Pose"](
        position=g["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=0.0),
        orientation=g["geometry_msgs/msg/Quaternion"](
            x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)
        ),
    )


def _steps(res: DriveResult, types: Any) -> Iterator[tuple[str, float, Any]]:
    """The messages of each control step, in time order."""
    g, tr = types, res.trajectory
    hdr = g["std_msgs/msg/Header"]
    vec = g["geometry_msgs/msg/Vector3"]
    cov = np.zeros(36)
    scan_time = float(tr.time[1] - tr.time[0]) if len(tr) > 1 else 0.05
    people, tracked = _people(g, tr), _tracked(tr)
    for i in range(len(tr)):
        t = float(tr.time[i])
        x, y, yaw = tr.pose[i]
        vx, vy, w = tr.velocity[i]
        twist = g["geometry_msgs/msg/Twist"](
            linear=vec(x=vx, y=vy, z=0.0), angular=vec(x=0.0, y=0.0, z=w)
        )
        yield (
            "/odom",
            t,
            g["nav_msgs/msg/Odometry"](
                header=hdr(stamp=_stamp(g, t), frame_id="map"),
                child_frame_id="base_link",
                pose=g["geometry_msgs/msg/PoseWithCovariance"](
                    pose=_pose(g, x, y, yaw), covariance=cov
                ),
                twist=g["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=cov),
            ),
        )
        tf = g["geometry_msgs/msg/TransformStamped"](
            header=hdr(stamp=_stamp(g, t), frame_id="map"),
            child_frame_id="base_link",
            transform=g["geometry_msgs/msg/Transform"](
                translation=vec(x=x, y=y, z=0.0), rotation=_pose(g, 0, 0, yaw).orientation
            ),
        )
        yield ("/tf", t, g["tf2_msgs/msg/TFMessage"](transforms=[tf]))
        cx, cy, cw = tr.command[i]
        yield (
            "/cmd_vel",
            t,
            g["geometry_msgs/msg/Twist"](
                linear=vec(x=cx, y=cy, z=0.0), angular=vec(x=0.0, y=0.0, z=cw)
            ),
        )
        if tr.scans is not None and tr.scan_angles is not None and i < len(tr.scans):
            a = tr.scan_angles
            yield (
                "/scan",
                t,
                g["sensor_msgs/msg/LaserScan"](
                    header=hdr(stamp=_stamp(g, t), frame_id="base_link"),
                    angle_min=float(a[0]),
                    angle_max=float(a[-1]),
                    angle_increment=float(a[1] - a[0]) if len(a) > 1 else 0.0,
                    time_increment=0.0,
                    scan_time=scan_time,
                    # the laser's own limits: readers drop readings outside them
                    range_min=float(tr.scan_range[0]),
                    range_max=float(tr.scan_range[1]),
                    ranges=np.asarray(tr.scans[i], dtype=np.float32),
                    intensities=np.zeros(0, np.float32),
                ),
            )
        if people is not None:
            yield (PEOPLE_TOPIC, t, people(i, t))
        if tracked and tr.tracks is not None and i < len(tr.tracks):
            yield (TRACKS_TOPIC, t, _tracks(g, tr.tracks[i], t))


PEOPLE_TOPIC = "/people/markers"
"""The people of the run as ``visualization_msgs/MarkerArray``: a cylinder per person (its
radius, :data:`PERSON_HEIGHT` tall), namespace ``people``, id the person's index (the same
in every frame, so a viewer moves each marker rather than adding one)."""

PERSON_HEIGHT = 1.7
"""Height of a person's cylinder, metres (only for the viewer)."""


TRACKS_TOPIC = "/people/tracks"
"""The people as the controller received them (the tracks), as
``visualization_msgs/MarkerArray``: a ``DELETEALL`` (tracks that were lost vanish), then a
cylinder of each track's radius, :data:`TRACK_HEIGHT` tall, namespace ``tracks``, id the
track's id."""

TRACK_HEIGHT = 1.0
"""Height of a track's cylinder, metres (only for the viewer)."""


def _marker(g: Any, t: float, ns: str, ident: int, action: int, kind: int) -> Any:
    """A marker of ``kind`` in the map frame with the empty fields filled."""
    empty = np.zeros(0, np.uint8)
    hdr = g["std_msgs/msg/Header"]
    vec = g["geometry_msgs/msg/Vector3"]
    return g["visualization_msgs/msg/Marker"](
        header=hdr(stamp=_stamp(g, t), frame_id="map"),
        ns=ns,
        id=ident,
        type=kind,
        action=action,
        pose=_pose(g, 0.0, 0.0, 0.0),
        scale=vec(x=1.0, y=1.0, z=1.0),
        color=g["std_msgs/msg/ColorRGBA"](r=0.0, g=0.0, b=0.0, a=0.0),
        lifetime=g["builtin_interfaces/msg/Duration"](sec=0, nanosec=0),
        frame_locked=False,
        points=[],
        colors=[],
        texture_resource="",
        texture=g["sensor_msgs/msg/CompressedImage"](
            header=hdr(stamp=_stamp(g, 0.0), frame_id=""), format="", data=empty
        ),
        uv_coordinates=[],
        text="",
        mesh_resource="",
        mesh_file=g["visualization_msgs/msg/MeshFile"](filename="", data=empty),
        mesh_use_embedded_materials=False,
    )


def _tracked(tr: Any) -> bool:
    """Whether a step of the trajectory ``tr`` handed the controller a track."""
    return tr.tracks is not None and any(len(t) for t in tr.tracks)


def _tracks(g: Any, tracks: Any, t: float) -> Any:
    m = g["visualization_msgs/msg/Marker"]
    out = [_marker(g, t, "tracks", 0, m.DELETEALL, m.CYLINDER)]
    for ident, (x, y), r in zip(tracks.ids, tracks.position, tracks.radius, strict=True):
        c = _marker(g, t, "tracks", int(ident), m.ADD, m.CYLINDER)
        c.pose.position.x, c.pose.position.y = float(x), float(y)
        c.pose.position.z = TRACK_HEIGHT / 2
        c.scale.x = c.scale.y = 2 * float(r)
        c.scale.z = TRACK_HEIGHT
        c.color.g, c.color.b, c.color.a = 0.6, 0.9, 0.6
        out.append(c)
    return g["visualization_msgs/msg/MarkerArray"](markers=out)


def _people(g: Any, tr: Any) -> Any:
    """A function of (step, time) giving the people's MarkerArray; None without people."""
    if tr.people.shape[1] == 0:
        return None
    m = g["visualization_msgs/msg/Marker"]

    def at(i: int, t: float) -> Any:
        out = []
        for k, r in enumerate(tr.people_radius):
            c = _marker(g, t, "people", k, m.ADD, m.CYLINDER)
            c.pose.position.x, c.pose.position.y = (float(v) for v in tr.people[i, k])
            c.pose.position.z = PERSON_HEIGHT / 2
            c.scale.x = c.scale.y = 2 * float(r)
            c.scale.z = PERSON_HEIGHT
            c.color.r, c.color.g, c.color.b, c.color.a = 0.85, 0.33, 0.1, 0.8
            out.append(c)
        return g["visualization_msgs/msg/MarkerArray"](markers=out)

    return at


def _plans(res: DriveResult, types: Any) -> Iterator[tuple[str, float, Any]]:
    g = types
    hdr = g["std_msgs/msg/Header"]
    for t, path in res.plans:
        poses = [
            g["geometry_msgs/msg/PoseStamped"](
                header=hdr(stamp=_stamp(g, t), frame_id="map"), pose=_pose(g, px, py, 0.0)
            )
            for px, py in path
        ]
        yield (
            "/plan",
            t,
            g["nav_msgs/msg/Path"](header=hdr(stamp=_stamp(g, t), frame_id="map"), poses=poses),
        )


def _maps(
    res: DriveResult, types: Any, resolution: float, origin: tuple[float, float]
) -> Iterator[tuple[str, float, Any]]:
    """The robot's map as recorded, one at a time (a large map is 16 MB a message), and only
    when it changed."""
    g, tr = types, res.trajectory
    if tr.maps is None:
        return
    hdr = g["std_msgs/msg/Header"]
    for k, cells in enumerate(tr.maps):
        if k and not tr.maps.changes(k):
            continue
        t = float(tr.time[min(k * tr.map_every, len(tr) - 1)])
        rows, cols = cells.shape
        info = g["nav_msgs/msg/MapMetaData"](
            map_load_time=_stamp(g, t),
            resolution=float(resolution),
            width=cols,
            height=rows,
            origin=_pose(g, origin[0], origin[1], 0.0),
        )
        yield (
            "/map",
            t,
            g["nav_msgs/msg/OccupancyGrid"](
                header=hdr(stamp=_stamp(g, t), frame_id="map"),
                info=info,
                data=np.ascontiguousarray(np.flipud(cells)).reshape(-1),
            ),
        )


def _messages(
    res: DriveResult, types: Any, resolution: float, origin: tuple[float, float]
) -> Iterator[tuple[str, float, Any]]:
    """Every message in time order (those of a step, then plans, then maps at a tie),
    made as they are written."""
    return heapq.merge(
        _steps(res, types),
        _plans(res, types),
        _maps(res, types, resolution, origin),
        key=lambda m: m[1],
    )


TOPICS = {
    "/odom": "nav_msgs/msg/Odometry",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/cmd_vel": "geometry_msgs/msg/Twist",
    "/scan": "sensor_msgs/msg/LaserScan",
    "/plan": "nav_msgs/msg/Path",
    "/map": "nav_msgs/msg/OccupancyGrid",
    PEOPLE_TOPIC: "visualization_msgs/msg/MarkerArray",
    TRACKS_TOPIC: "visualization_msgs/msg/MarkerArray",
}


BAG_FILES = (".mcap", ".db3")
"""Suffixes of the storage files of a rosbag2 folder (beside its ``metadata.yaml``)."""


def is_bag_folder(path: str | Path) -> bool:
    """True when ``path`` is a rosbag2 folder: a ``metadata.yaml`` and storage files only
    (what :func:`write_bag` writes; nothing else a replacement would lose).

    Examples
    --------
    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp())
    >>> is_bag_folder(d)  # empty: not a bag
    False
    >>> _ = (d / "metadata.yaml").write_text("rosbag2_bagfile_information: {}")
    >>> _ = (d / "bag_0.mcap").write_bytes(b"")
    >>> is_bag_folder(d)
    True
    >>> _ = (d / "notes.txt").write_text("mine")
    >>> is_bag_folder(d)
    False
    """
    p = Path(path)
    if not p.is_dir() or p.is_symlink():
        return False
    entries = list(p.iterdir())
    names = {e.name for e in entries}
    return "metadata.yaml" in names and all(
        e.is_file()
        and not e.is_symlink()
        and (e.name == "metadata.yaml" or e.suffix.lower() in BAG_FILES)
        for e in entries
    )


def check_bag_target(path: str | Path, option: str = "--bag") -> None:
    """Refuse a bag target whose writing would lose what is there: an existing folder that
    is not a bag (a folder of inputs, the working folder, an output's folder), a folder
    named as an ``.mcap`` file, or a path under a file.

    Examples
    --------
    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp())
    >>> check_bag_target(d / "run")  # new: fine
    >>> _ = (d / "run.toml").write_text("")
    >>> check_bag_target(d)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: --bag ...: an existing folder that is not a bag ...
    """
    p = Path(path)
    if p.suffix.lower() == ".mcap":
        if p.is_dir():
            raise ParameterError(f"{option} {path} is a folder, not a file to write")
        return
    if p.exists() or p.is_symlink():
        if not is_bag_folder(p):
            raise ParameterError(
                f"{option} {path}: an existing folder that is not a bag (a bag folder holds "
                "only metadata.yaml and .mcap or .db3 files); name a new folder or a .mcap file"
                if p.is_dir()
                else f"{option} {path}: exists and is not a bag folder"
            )


def write_bag(
    res: DriveResult, path: str | Path, *, resolution: float, origin: tuple[float, float]
) -> Path:
    """Write ``res`` (recorded with ``record=True`` for scans and maps) as a bag.

    ``resolution`` and ``origin`` are those of the robot's map. The bag is written into a
    temporary sibling of ``path`` and renamed into place at the end; what is at ``path``
    is replaced only when it is a bag (an ``.mcap`` file or a bag folder,
    :func:`is_bag_folder`); anything else is refused (:func:`check_bag_target`) before a
    byte is written.
    """
    check_bag_target(path)
    try:
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise ParameterError("--bag needs the rosbags package: pip install 'iapf[ros]'") from None
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    store = get_typestore(Stores.ROS2_HUMBLE)
    msgs = _messages(res, store.types, resolution, origin)
    tr = res.trajectory
    topics = {
        tp: ty
        for tp, ty in TOPICS.items()
        if (tp != PEOPLE_TOPIC or len(tr.people_radius)) and (tp != TRACKS_TOPIC or _tracked(tr))
    }
    work = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}."))
    try:
        folder = work / "bag"
        with Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
            conns = {
                tp: writer.add_connection(tp, ty, typestore=store) for tp, ty in topics.items()
            }
            for topic, t, msg in msgs:
                writer.write(
                    conns[topic], int(round(t * 1e9)), store.serialize_cdr(msg, TOPICS[topic])
                )
        if target.suffix.lower() == ".mcap":
            (mcap,) = folder.glob("*.mcap")
            mcap.replace(target)
        else:
            if target.exists():  # a bag (checked above): set aside, then removed
                check_bag_target(target)
                target.replace(work / "old")
            folder.replace(target)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return target
