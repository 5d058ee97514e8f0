"""A run as a movie: the robot moving, its current target and the force that drives it."""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError
from ..result import PlanResult
from ..scenario import Scenario
from .runs import draw_reference
from .style import TARGET_COLOR, Vec, axis_labels, method_label, print_style, world_figure
from .world import draw_endpoints, draw_world

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


ANIMATION_DPI = 100
ROBOT_COLOR = "#1f5fb4"
FORCE_COLOR = "#e6550d"
ARROW_FRACTION = 0.07  # the force arrow's length, as a fraction of the map's longer side


def animate(
    scenario: Scenario,
    result: PlanResult,
    path: str | os.PathLike[str],
    *,
    fps: int = 15,
    max_frames: int = 300,
) -> Path:
    """A movie of a run: the robot moving, its current target and the force that drives it.

    Every frame shows the world, the path so far, the robot as a disc of its radius (a
    dot when the radius is 0), the target it is attracted to (a large green triangle;
    the goal when the run has none) and the direction of the resultant force as an
    arrow of fixed length. Long runs are subsampled to ``max_frames`` frames, the first
    and last position always included.

    Parameters
    ----------
    scenario : Scenario
    result : PlanResult
        A run of ``scenario``.
    path : path-like
        ``.gif`` (Pillow) or ``.mp4`` (needs ``ffmpeg`` on the PATH). Written atomically.
    fps : int
        Frames per second.
    max_frames : int
        Most frames to write.

    Returns
    -------
    pathlib.Path
        ``path``.

    Examples
    --------
    >>> import tempfile
    >>> from iapf import plan
    >>> from iapf.scenarios.builtin import builtin
    >>> sc = builtin("gnron")
    >>> out = Path(tempfile.mkdtemp()) / "run.gif"
    >>> animate(sc, plan(sc, "iapf"), out, max_frames=5).stat().st_size > 0
    True
    """
    out = Path(path)
    writer = movie_writer(out.suffix.lower(), fps)
    if isinstance(max_frames, bool) or not isinstance(max_frames, int) or max_frames < 1:
        raise ParameterError(f"max_frames must be an integer >= 1, got {max_frames!r}")
    from matplotlib.animation import FuncAnimation

    with print_style():
        fig = world_figure(scenario.world, 1, 6.0)
        w, h = fig.get_size_inches()
        fig.set_size_inches(w, 2 * round(h * ANIMATION_DPI / 2) / ANIMATION_DPI)  # even pixels
        ax = fig.add_subplot()
        update, moving = _movie_frame(ax, scenario, result)
        axis_labels(ax)
        ax.set_title(f"“{scenario.name}” — {method_label(result.method)}", fontweight="bold")
        _movie_legend(fig, ax)
        _freeze_background(fig, moving)
        frames = frame_indices(len(result.path), max_frames)
        movie = FuncAnimation(fig, update, frames=frames.tolist(), blit=False, repeat=False)
        return _save_movie(movie, writer, out)


def movie_writer(suffix: str, fps: int) -> Any:
    """The matplotlib writer for ``suffix``; ParameterError when it cannot be written.

    Examples
    --------
    >>> type(movie_writer(".gif", 15)).__name__
    'PillowWriter'
    """
    from matplotlib.animation import FFMpegWriter, PillowWriter

    if isinstance(fps, bool) or not isinstance(fps, int) or fps < 1:
        raise ParameterError(f"fps must be an integer >= 1, got {fps!r}")
    if suffix == ".gif":
        return PillowWriter(fps=fps)
    if suffix == ".mp4":
        if shutil.which("ffmpeg") is None:
            raise ParameterError(
                "writing an .mp4 needs ffmpeg, which is not on the PATH; install it or "
                "write a .gif instead"
            )
        return FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
    raise ParameterError(f"animation path must end in '.gif' or '.mp4', got {suffix!r}")


def frame_indices(count: int, max_frames: int) -> NDArray[np.int64]:
    """At most ``max_frames`` evenly spread indices of ``0 .. count - 1``, both ends kept.

    Examples
    --------
    >>> frame_indices(10, 4).tolist()
    [0, 3, 6, 9]
    """
    picked = np.linspace(0, count - 1, min(count, max_frames)).round().astype(np.int64)
    return np.unique(picked)


def step_targets(scenario: Scenario, result: PlanResult) -> Vec:
    """``(N, 2)``: the point the robot was attracted to at each position (the goal if unknown).

    Examples
    --------
    >>> from iapf import plan
    >>> from iapf.scenarios.builtin import builtin
    >>> sc = builtin("gnron")
    >>> res = plan(sc, "apf")
    >>> aims = step_targets(sc, res)
    >>> aims.shape == res.path.shape, aims[-1].tolist() == list(sc.goal)
    (True, True)
    """
    n = len(result.path)
    aims = np.tile(np.asarray(scenario.goal, np.float64), (n, 1))
    index = getattr(result, "target_index", None)
    if index is not None and len(index) and len(result.targets):
        index = np.asarray(index[: n - 1], dtype=np.int64)
        known = (index >= 0) & (index < len(result.targets))
        head = aims[: len(index)]  # a view: writing it writes aims
        head[known] = result.targets[index[known]]
        aims[len(index) :] = aims[len(index) - 1]  # the last position keeps the last target
    return aims


def _step_forces(result: PlanResult, count: int) -> Vec:
    """``(N, 2)``: the force applied at each position; zero where none was recorded."""
    forces = np.zeros((count, 2))
    if result.forces is not None and len(result.forces):
        m = min(len(result.forces), count)
        forces[:m] = result.forces[:m]
    return forces


def _movie_frame(ax: Axes, scenario: Scenario, result: PlanResult) -> tuple[Any, tuple[Any, ...]]:
    """Draw the static layers and the moving artists; return the frame update function
    and the moving artists."""
    _movie_static(ax, scenario, result)
    path = result.path
    aims, forces = step_targets(scenario, result), _step_forces(result, len(path))
    x0, y0, x1, y1 = scenario.world.bounds
    length = ARROW_FRACTION * max(x1 - x0, y1 - y0)
    moving = _movie_artists(ax, path[0], float(scenario.robot.radius))
    trail, disc, dot, aim, arrow, clock = moving

    def update(i: int) -> tuple[Any, ...]:
        trail.set_data(path[: i + 1, 0], path[: i + 1, 1])
        disc.set_center((float(path[i, 0]), float(path[i, 1])))
        dot.set_data([path[i, 0]], [path[i, 1]])
        aim.set_data([aims[i, 0]], [aims[i, 1]])
        norm = float(np.hypot(*forces[i]))
        arrow.set_offsets(path[i : i + 1])
        arrow.set_UVC(*(forces[i] / norm * length if norm > 0 else np.zeros(2)))
        arrow.set_visible(norm > 0)
        last = f" — {result.status.value}" if i == len(path) - 1 else ""
        clock.set_text(f"step {i} / {len(path) - 1}{last}")
        return moving

    return update, moving


def _movie_static(ax: Axes, scenario: Scenario, result: PlanResult) -> None:
    """What does not move: the world, the A* path, every target, start and goal."""
    rho0 = getattr(result.config, "rho0", None) if result.method != "astar" else None
    draw_world(ax, scenario.world, influence=rho0)
    draw_reference(ax, result)
    if len(result.targets):
        t = result.targets
        ax.plot(
            t[:, 0],
            t[:, 1],
            "^",
            ms=6,
            mfc="none",
            mec="#0b4d1e",
            mew=0.9,
            zorder=6,
            label="Intermediate targets",
        )
    draw_endpoints(ax, scenario)


def _movie_artists(ax: Axes, start: Vec, radius: float) -> tuple[Any, ...]:
    """Trail, robot disc, robot dot, current target, force arrow and step counter."""
    from matplotlib.patches import Circle

    (trail,) = ax.plot([], [], "-", color=ROBOT_COLOR, lw=1.6, zorder=5, label="Path so far")
    disc = Circle(
        (float(start[0]), float(start[1])),
        radius,
        facecolor=ROBOT_COLOR,
        edgecolor="black",
        alpha=0.45,
        zorder=8,
    )
    ax.add_patch(disc)
    disc.set_visible(radius > 0)
    (dot,) = ax.plot([], [], "o", ms=7, color=ROBOT_COLOR, mec="black", zorder=9, label="Robot")
    (aim,) = ax.plot(
        [], [], "^", ms=12, mfc=TARGET_COLOR, mec="black", mew=1.3, zorder=9, label="Current target"
    )
    arrow = ax.quiver(
        [start[0]],
        [start[1]],
        [0.0],
        [0.0],
        angles="xy",
        scale_units="xy",
        scale=1.0,
        color=FORCE_COLOR,
        width=0.007,
        zorder=10,
    )
    box = {"facecolor": "white", "alpha": 0.85, "edgecolor": "none"}
    clock = ax.text(
        0.015, 0.985, "", transform=ax.transAxes, va="top", ha="left", zorder=11, bbox=box
    )
    return trail, disc, dot, aim, arrow, clock


def _freeze_background(fig: Figure, moving: tuple[Any, ...]) -> None:
    """Render everything but the ``moving`` artists once and show it as a raster.

    Each frame then draws one image and a few artists instead of the whole figure (the
    world's patches, the ticks, the legend): several times faster.
    """
    shown = [a.get_visible() for a in moving]
    for a in moving:
        a.set_visible(False)
    fig.set_dpi(ANIMATION_DPI)
    fig.canvas.draw()
    background = np.asarray(fig.canvas.buffer_rgba()).copy()  # type: ignore[attr-defined]
    fig.set_layout_engine("none")  # keep the axes where the background has them
    for ax in fig.axes:
        for child in ax.get_children():
            child.set_visible(False)
    for legend in fig.legends:
        legend.set_visible(False)
    fig.add_artist(_raster(background))
    for a, visible in zip(moving, shown, strict=True):
        a.set_visible(visible)


def _raster(rgba: NDArray[np.uint8]) -> Any:
    """An artist that paints ``rgba`` (a whole canvas, row 0 on top) pixel for pixel.

    Cheaper than :meth:`~matplotlib.figure.Figure.figimage`, which resamples every draw.
    """
    from matplotlib.artist import Artist

    rgba = np.ascontiguousarray(rgba[::-1])  # the renderer counts rows from the bottom

    class Raster(Artist):
        zorder = -1

        def draw(self, renderer: Any) -> None:
            gc = renderer.new_gc()
            renderer.draw_image(gc, 0, 0, rgba)
            gc.restore()

    return Raster()


def _movie_legend(fig: Figure, ax: Axes) -> None:
    from matplotlib.lines import Line2D

    arrow = Line2D(
        [],
        [],
        color=FORCE_COLOR,
        marker=r"$\rightarrow$",
        ls="none",
        ms=14,
        label="Force direction",
    )
    handles = [*ax.get_legend_handles_labels()[0], arrow]
    fig.legend(handles=handles, loc="outside lower center", ncols=4, frameon=False)


def _save_movie(movie: Any, writer: Any, path: Path) -> Path:
    """Write ``movie`` atomically: a temporary sibling (same suffix, for the writer), renamed."""
    from ..io.files import atomic_path

    with atomic_path(path, suffix=path.suffix) as tmp:
        movie.save(
            str(tmp), writer=writer, dpi=ANIMATION_DPI, savefig_kwargs={"facecolor": "white"}
        )
    return path
