"""Figures of online drives: an animation of the run and a figure of its path, v and omega.

A leaf: matplotlib is imported only inside the functions. The animation shows, frame by
frame, the true obstacles (dark grey), the robot's own map (blue where it believes an
obstacle, white where it has seen free floor, light grey where it has seen nothing),
the laser's hits (red), the people with arrows of their velocity, the tracks the
controller received (green: each track's disc, its path predicted over
:data:`TRACK_HORIZON` seconds at constant velocity, and the 2-sigma ellipses of its
position now and at the horizon, grown by the velocity's covariance), the global plan in
force (dashed) and the controller's current target (green triangle), and the robot's
footprint with its heading.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..online.drive import belief_geometry
from ..online.result import DriveResult
from ..online.scenarios import OnlineScenario
from .style import DPI, TARGET_COLOR, axis_labels, print_style, save_figure
from .world import draw_world

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["drive_figure", "drive_animation", "track_outlines"]

Vec = NDArray[np.float64]
ROBOT, PLAN, HITS, PEOPLE, TRACKS = "#1f5fb4", "#6a3d9a", "#e31a1c", "#ff7f00", "#1b9e77"
TRACK_HORIZON = 1.5
"""Seconds ahead that the animation draws each track's predicted path and ellipse."""


def track_outlines(
    tracks: Any, horizon: float = TRACK_HORIZON, sigmas: float = 2.0, points: int = 24
) -> tuple[list[Vec], list[Vec], list[Vec]]:
    """Polylines of each track of a :class:`~iapf.online.messages.Tracks`: its disc, its
    path predicted ``horizon`` seconds ahead at constant velocity, and the ``sigmas``
    ellipses of its position now and at the horizon (``P_xx + h (P_xv + P_vx) + h^2
    P_vv``; none where the covariance is zero, as the oracle's).

    Examples
    --------
    >>> from iapf.online.messages import Tracks
    >>> cov = np.diag([0.01, 0.04, 0.0, 0.0])[None]
    >>> t = Tracks(np.array([1]), np.array([[1.0, 2.0]]), np.array([[1.0, 0.0]]), cov,
    ...            np.array([0.3]))
    >>> discs, paths, ellipses = track_outlines(t, horizon=2.0)
    >>> paths[0].tolist(), len(ellipses)
    ([[1.0, 2.0], [3.0, 2.0]], 2)
    >>> round(float(ellipses[0][:, 0].max()), 6), round(float(ellipses[0][:, 1].max()), 6)
    (1.2, 2.4)
    """
    theta = np.linspace(0.0, 2.0 * np.pi, points + 1)
    circle = np.column_stack([np.cos(theta), np.sin(theta)])
    discs, paths, ellipses = [], [], []
    for k in range(len(tracks)):
        p, v, c = tracks.position[k], tracks.velocity[k], tracks.covariance[k]
        discs.append(p + tracks.radius[k] * circle)
        paths.append(np.array([p, p + horizon * v]))
        for h in (0.0, horizon):
            s = c[:2, :2] + h * (c[:2, 2:] + c[2:, :2]) + h * h * c[2:, 2:]
            w, vec = np.linalg.eigh(0.5 * (s + s.T))
            if w.max() <= 1e-12:
                continue
            ellipses.append(p + h * v + sigmas * (circle * np.sqrt(np.maximum(w, 0.0))) @ vec.T)
    return discs, paths, ellipses


def _belief_image(ax: Axes, cells: NDArray[np.int8], sc: OnlineScenario) -> Any:
    res, (ox, oy) = belief_geometry(sc)
    rows, cols = cells.shape
    return ax.imshow(
        _rgba(cells),
        extent=(ox, ox + cols * res, oy, oy + rows * res),
        origin="upper",
        interpolation="nearest",
        zorder=1,
    )


def _plan_at(res: DriveResult, t: float) -> Vec | None:
    current = None
    for when, path in res.plans:
        if when <= t + 1e-9:
            current = path
    return current


def drive_figure(sc: OnlineScenario, res: DriveResult, path: str | os.PathLike[str]) -> Path:
    """The run over the true world (its plans dashed, the people's tracks faint), beside
    v and omega over time.

    Examples
    --------
    >>> import tempfile
    >>> from iapf.online import online_builtin
    >>> from iapf.online.drive import drive
    >>> sc = online_builtin("corridor-people")
    >>> out = Path(tempfile.mkdtemp()) / "run.png"
    >>> drive_figure(sc, drive(sc, time_limit=1.0), out).stat().st_size > 0
    True
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    tr = res.trajectory
    with print_style():
        fig = Figure(figsize=(12.0, 5.0), layout="constrained")
        FigureCanvasAgg(fig)
        grid = fig.add_gridspec(2, 2, width_ratios=(1.4, 1.0))
        ax = fig.add_subplot(grid[:, 0])
        av, aw = fig.add_subplot(grid[0, 1]), fig.add_subplot(grid[1, 1])
        draw_world(ax, sc.truth)
        for p in range(tr.people.shape[1]):
            ax.plot(tr.people[:, p, 0], tr.people[:, p, 1], color=PEOPLE, lw=0.6, alpha=0.35)
        for k, (_, plan) in enumerate(res.plans):
            ax.plot(
                plan[:, 0],
                plan[:, 1],
                "--",
                color=PLAN,
                lw=0.9,
                alpha=0.8,
                label="plans" if k == 0 else None,
            )
        ax.plot(tr.pose[:, 0], tr.pose[:, 1], color=ROBOT, lw=1.8, label=f"{res.controller}")
        ax.plot(*sc.start[:2], "o", color="black", ms=5)
        ax.plot(*sc.goal, "*", color=TARGET_COLOR, ms=13, label="goal")
        m = res.measures
        ax.set_title(
            f"“{sc.name}” — {res.controller}: {res.status.value}"
            f"{' (' + res.collided_with + ')' if res.collided_with else ''}, "
            f"{m.time_s:.1f} s, {m.replans} replans",
            fontweight="bold",
        )
        ax.set_aspect("equal")
        axis_labels(ax)
        ax.legend(loc="best", fontsize=8)
        speed = np.hypot(tr.velocity[:, 0], tr.velocity[:, 1])
        av.plot(tr.time, speed, color=ROBOT, label="v (achieved)")
        av.plot(
            tr.time,
            np.hypot(tr.command[:, 0], tr.command[:, 1]),
            color="grey",
            lw=0.8,
            label="command",
        )
        av.set_ylabel("v (m/s)")
        av.legend(fontsize=8)
        aw.plot(tr.time, tr.velocity[:, 2], color=ROBOT, label="omega (achieved)")
        aw.plot(tr.time, tr.command[:, 2], color="grey", lw=0.8, label="command")
        aw.set_ylabel("omega (rad/s)")
        aw.set_xlabel("time (s)")
        aw.legend(fontsize=8)
        return save_figure(fig, path)


def _frames(count: int, most: int) -> NDArray[np.int64]:
    if count <= most:
        return np.arange(count)
    return np.unique(np.linspace(0, count - 1, most).round().astype(np.int64))


def drive_animation(
    sc: OnlineScenario,
    res: DriveResult,
    path: str | os.PathLike[str],
    *,
    fps: int = 10,
    max_frames: int = 200,
) -> Path:
    """An animation of a recorded drive (``drive(..., record=True)``): ``.gif`` or ``.mp4``.

    Written to a temporary name and renamed. See the module docstring for what it shows.

    Examples
    --------
    >>> import tempfile
    >>> from iapf.online import online_builtin
    >>> from iapf.online.drive import drive
    >>> sc = online_builtin("corridor-people")
    >>> out = Path(tempfile.mkdtemp()) / "run.gif"
    >>> res = drive(sc, time_limit=0.5, record=True)
    >>> drive_animation(sc, res, out, max_frames=3).stat().st_size > 0
    True
    """
    from .animation import movie_writer

    tr = res.trajectory
    if tr.scans is None or tr.maps is None or tr.scan_angles is None:
        raise ValueError("an animation needs a drive recorded with record=True")
    out = Path(path)
    writer = movie_writer(out.suffix.lower(), fps)
    with print_style():
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        x0, y0, x1, y1 = sc.truth.bounds
        width = 7.0
        fig = Figure(
            figsize=(width, max(width * (y1 - y0) / (x1 - x0), 2.0) + 1.0), layout="constrained"
        )
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        draw_world(ax, sc.truth)
        ax.plot(*sc.goal, "*", color=TARGET_COLOR, ms=13, zorder=6)
        axis_labels(ax)
        ax.set_aspect("equal")
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        update = drive_animator(ax, sc, res)
        # lay the figure out once: the constrained layout of every frame cost more than its
        # drawing, and the frames only move artists inside the axes
        fig.canvas.draw()
        fig.set_layout_engine("none")
        from ..io.files import atomic_path

        with atomic_path(out, suffix=out.suffix) as tmp:  # an error names out
            # one draw a frame: FuncAnimation.save draws each frame and then grabs it, a
            # second draw
            with writer.saving(fig, str(tmp), dpi=min(DPI, 100)):
                for frame in _frames(len(tr) - 1, max_frames).tolist():
                    update(frame)
                    writer.grab_frame()
    return out


def drive_animator(ax: Axes, sc: OnlineScenario, res: DriveResult) -> Any:
    """Draw the first frame of a recorded drive on ``ax`` and return ``update(i)``, which
    moves every artist to frame ``i`` (the robot, its scan, its map, plan, target, people);
    :func:`drive_animation` makes the movie of it.

    Examples
    --------
    >>> from iapf.online import online_builtin
    >>> from iapf.online.drive import drive
    >>> from iapf.plots.experiments import bare_figure
    >>> sc = online_builtin("corridor-people")
    >>> res = drive(sc, "iapf", time_limit=0.5, record=True)
    >>> update = drive_animator(bare_figure(3.0, 2.0).add_subplot(), sc, res)
    >>> len(update(len(res.trajectory) - 1)) > 0
    True
    """
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Circle

    tr = res.trajectory
    assert tr.maps is not None and tr.scans is not None and tr.scan_angles is not None
    image = _belief_image(ax, tr.maps[0], sc)
    radius = float(sc.robot.radius) if sc.robot else 0.3
    body = Circle((0, 0), max(radius, 0.05), fc="white", ec=ROBOT, lw=1.6, zorder=8)
    ax.add_patch(body)
    (heading,) = ax.plot([], [], color=ROBOT, lw=1.6, zorder=9)
    (trail,) = ax.plot([], [], color=ROBOT, lw=1.0, alpha=0.7, zorder=5)
    (hits,) = ax.plot([], [], ".", color=HITS, ms=1.5, zorder=7)
    (plan,) = ax.plot([], [], "--", color=PLAN, lw=1.0, zorder=4)
    (target,) = ax.plot([], [], "^", color=TARGET_COLOR, ms=9, zorder=9)
    people = [
        Circle((0, 0), r, fc=PEOPLE, ec="black", lw=0.5, alpha=0.9, zorder=8)
        for r in tr.people_radius
    ]
    for c in people:
        ax.add_patch(c)
    arrows = (
        ax.quiver(
            np.zeros(len(people)),
            np.zeros(len(people)),
            np.zeros(len(people)),
            np.zeros(len(people)),
            color=PEOPLE,
            angles="xy",
            scale_units="xy",
            scale=1.0,
            width=0.004,
            zorder=9,
        )
        if people
        else None
    )
    title = ax.set_title("")
    track_discs = LineCollection([], colors=TRACKS, linewidths=1.2, zorder=10)
    track_paths = LineCollection([], colors=TRACKS, linewidths=1.0, linestyles=":", zorder=10)
    track_ellipses = LineCollection([], colors=TRACKS, linewidths=0.7, alpha=0.8, zorder=10)
    for artist in (track_discs, track_paths, track_ellipses):
        ax.add_collection(artist, autolim=False)

    scans, maps, angles = tr.scans, tr.maps, tr.scan_angles

    def update(i: int) -> tuple[Any, ...]:
        x, y, yaw = tr.pose[i]
        body.center = (x, y)
        heading.set_data(
            [x, x + 1.6 * max(radius, 0.2) * np.cos(yaw)],
            [y, y + 1.6 * max(radius, 0.2) * np.sin(yaw)],
        )
        trail.set_data(tr.pose[: i + 1, 0], tr.pose[: i + 1, 1])
        r = scans[i]
        a = angles + yaw
        ok = np.isfinite(r)
        hits.set_data(x + r[ok] * np.cos(a[ok]), y + r[ok] * np.sin(a[ok]))
        image.set_data(_rgba(maps[min(i // max(tr.map_every, 1), len(maps) - 1)]))
        p = _plan_at(res, float(tr.time[i]))
        plan.set_data(*(p.T if p is not None else ([], [])))
        t = tr.target[i]
        target.set_data(*(([t[0]], [t[1]]) if np.all(np.isfinite(t)) else ([], [])))
        for k, c in enumerate(people):
            c.center = tuple(tr.people[i, k])
        if arrows is not None:
            arrows.set_offsets(tr.people[i])
            arrows.set_UVC(tr.people_velocity[i, :, 0], tr.people_velocity[i, :, 1])
        if tr.tracks is not None and i < len(tr.tracks):
            discs, paths, ellipses = track_outlines(tr.tracks[i])
            track_discs.set_segments(discs)
            track_paths.set_segments(paths)
            track_ellipses.set_segments(ellipses)
        v = float(np.hypot(*tr.velocity[i, :2]))
        title.set_text(
            f"“{sc.name}” — {res.controller}   t = {tr.time[i]:5.1f} s   "
            f"v = {v:4.2f} m/s   omega = {tr.velocity[i, 2]:+5.2f} rad/s"
        )
        return (
            body, heading, trail, hits, plan, target, image, title,
            track_discs, track_paths, track_ellipses,
        )  # fmt: skip

    return update


def _rgba(cells: NDArray[np.int8]) -> Vec:
    rgba = np.zeros((*cells.shape, 4))
    rgba[cells == -1] = (0.85, 0.85, 0.85, 0.55)
    rgba[cells == 100] = (0.12, 0.35, 0.75, 0.75)
    return rgba
