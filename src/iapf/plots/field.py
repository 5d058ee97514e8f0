"""Potentials and forces: the total potential on a grid, and both methods' fields side by side."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from ..errors import ParameterError
from ..field.config import APFConfig, IAPFConfig
from ..field.forces import classic_repulsive_potential, improved_repulsive_potential
from ..planners import default_config
from ..scenario import Scenario
from ..world.protocol import World
from .style import (
    OBSTACLE_COLOR,
    PANEL_WIDTH,
    TARGET_COLOR,
    Vec,
    axis_labels,
    print_style,
    save_figure,
    world_figure,
)
from .world import draw_endpoints, draw_world

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


FIELD_TITLES = {"apf": "Classic APF", "iapf": "Improved APF (eq. 1–3)"}
MINIMUM_COLOR = "#ff2fd0"
FIELD_SAMPLES = 120  # potential samples along the longer side of the map
ARROWS = 24  # force arrows along the longer side


def potential_grid(
    scenario: Scenario,
    cfg: APFConfig,
    target: tuple[float, float] | Vec,
    xs: Vec,
    ys: Vec,
) -> NDArray[np.float64]:
    """Total potential ``U_att + sum U_rep`` of a method at every point of a grid.

    ``U_att = xi rho_g**2 / 2`` attracts to ``target``; every obstacle with
    ``rho <= rho0`` adds Khatib's ``eta (1/rho - 1/rho0)**2 / 2`` (an :class:`APFConfig`)
    or eq. 1, that times ``rho_g**n`` (an :class:`IAPFConfig`; ``rho_g`` measured to
    ``target``, or to the goal when ``cfg.rho_g_reference == "goal"``). ``rho`` is the
    distance from the robot's boundary, so obstacles are inflated by its radius.

    Parameters
    ----------
    scenario : Scenario
    cfg : APFConfig or IAPFConfig
    target : (float, float)
        The attraction point, metres.
    xs, ys : (W,) and (H,) float64
        Sample coordinates, metres.

    Returns
    -------
    (H, W) float64
        ``U[i, j]`` at ``(xs[j], ys[i])``; NaN where the robot would overlap an obstacle.

    Examples
    --------
    >>> from iapf import APFConfig, IAPFConfig
    >>> from iapf.scenarios.builtin import builtin
    >>> sc = builtin("gnron")  # goal (10, 4), 0.3 m in front of an obstacle
    >>> xs, ys = np.linspace(9.0, 10.2, 13), np.array([4.0])
    >>> [float(xs[np.nanargmin(potential_grid(sc, c, sc.goal, xs, ys))])
    ...  for c in (APFConfig(), IAPFConfig())]  # classic: short of the goal
    [9.6, 10.0]
    """
    xs, ys = np.asarray(xs, np.float64).ravel(), np.asarray(ys, np.float64).ravel()
    aim = np.asarray(target, np.float64).reshape(2)
    imp = cfg if isinstance(cfg, IAPFConfig) else None
    ref = np.asarray(scenario.goal) if imp and imp.rho_g_reference == "goal" else aim
    gx, gy = np.meshgrid(xs, ys)
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    radius = float(scenario.robot.radius)
    u = 0.5 * cfg.xi * np.sum((pts - aim) ** 2, axis=1)  # attractive_potential, vectorised
    for i, p in enumerate(pts):
        rho = scenario.world.nearest(p, reach=cfg.rho0 + radius).distance - radius
        if not rho.size:
            continue
        if rho.min() <= 0.0:
            u[i] = np.nan
        elif imp is not None:
            u[i] += improved_repulsive_potential(rho, p, ref, imp.eta, imp.rho0, imp.n)
        else:
            u[i] += classic_repulsive_potential(rho, cfg.eta, cfg.rho0)
    return u.reshape(gx.shape)


def field_figure(
    scenario: Scenario,
    path: str | os.PathLike[str],
    *,
    target: tuple[float, float] | None = None,
    resolution: float | None = None,
) -> Path:
    """The potential and force fields of both methods side by side, as a PNG.

    Each panel shows the total potential as a heat map (``log10(1 + U)``, the colour
    scale topped at the largest attraction on the floor, so that the repulsive zones
    saturate and both panels share one scale) with contour lines, its local minima
    (magenta rings), and the direction of the resultant force
    (:func:`iapf.field.simulate.resultant_force`) as arrows whose length grows with the log of
    its magnitude. The classic field attracts to the
    goal; the improved one to ``target`` (default the goal), with the tangential
    redirection of eq. 2 that carries the robot round obstacles. The scenario's planner
    overrides apply to both.

    Parameters
    ----------
    scenario : Scenario
    path : path-like
        Where to write the PNG (parent directories are created).
    target : (float, float), optional
        The improved field's attraction point (an intermediate target), metres.
    resolution : float, optional
        Spacing of the potential samples, metres; default: the longer side / 120.

    Returns
    -------
    pathlib.Path
        ``path``.

    Examples
    --------
    >>> import tempfile
    >>> from iapf.scenarios.builtin import builtin
    >>> field_figure(builtin("gnron"), Path(tempfile.mkdtemp()) / "field.png").suffix
    '.png'
    """
    goal = np.asarray(scenario.goal, np.float64)
    aim = goal if target is None else _xy("target", target)
    xs, ys = _sample_axes(scenario.world, resolution)
    with print_style():
        fig = world_figure(scenario.world, 2, PANEL_WIDTH + 0.9)  # room for the colour bars
        axes = fig.subplots(1, 2, squeeze=False)[0]
        configs = {m: default_config(m, dict(scenario.planner)) for m in ("apf", "iapf")}
        top = max(
            _attraction_ceiling(scenario.world, configs["apf"], goal),
            _attraction_ceiling(scenario.world, configs["iapf"], aim),
        )
        for ax, (method, cfg) in zip(axes, configs.items(), strict=True):
            point = goal if method == "apf" else aim
            _field_panel(fig, ax, scenario, cfg, point, (xs, ys), top)
            ax.set_title(FIELD_TITLES[method])
        axes[1].set_ylabel("")
        if target is not None:
            axes[1].plot(
                *aim,
                "^",
                ms=10,
                mfc=TARGET_COLOR,
                mec="black",
                mew=1.0,
                zorder=8,
                label="Target (improved field)",
            )
        fig.suptitle(f"Potential and force fields — scenario “{scenario.name}”", fontweight="bold")
        _field_legend(fig, axes)
        return save_figure(fig, path)


def _xy(name: str, value: Any) -> Vec:
    arr = np.asarray(value, dtype=np.float64).reshape(-1)
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be two finite numbers (x, y), got {value!r}")
    return arr


def _sample_axes(world: World, resolution: float | None) -> tuple[Vec, Vec]:
    """Cell-centre sample coordinates covering the floor, ``resolution`` metres apart."""
    x0, y0, x1, y1 = world.bounds
    step = max(x1 - x0, y1 - y0) / FIELD_SAMPLES if resolution is None else float(resolution)
    if not (np.isfinite(step) and step > 0):
        raise ParameterError(f"resolution must be > 0, got {resolution}")
    xs = np.arange(x0 + step / 2, x1, step)
    ys = np.arange(y0 + step / 2, y1, step)
    return xs, ys


def _field_panel(
    fig: Figure,
    ax: Axes,
    scenario: Scenario,
    cfg: APFConfig,
    aim: Vec,
    samples: tuple[Vec, Vec],
    top: float,
) -> None:
    """Heat map (colours up to ``top``), contours, minima and force arrows of one method."""
    xs, ys = samples
    import matplotlib

    u = potential_grid(scenario, cfg, aim, xs, ys)
    z = np.log10(1.0 + u)
    z = np.ma.masked_invalid(np.minimum(z, top))
    h = xs[1] - xs[0] if len(xs) > 1 else 1.0
    cmap = matplotlib.colormaps["viridis"].with_extremes(bad=OBSTACLE_COLOR)
    draw_world(ax, scenario.world)
    img = ax.imshow(
        z,
        extent=(xs[0] - h / 2, xs[-1] + h / 2, ys[0] - h / 2, ys[-1] + h / 2),
        origin="lower",
        cmap=cmap,
        vmin=0.0,
        vmax=top,
        interpolation="bilinear",
        zorder=0.5,
    )
    ax.contour(xs, ys, z, levels=14, colors="white", linewidths=0.45, alpha=0.55, zorder=0.8)
    _draw_forces(ax, scenario, cfg, aim, xs[:: _stride(xs, ys)], ys[:: _stride(xs, ys)])
    rows, cols = _local_minima(u)
    ax.plot(
        xs[cols],
        ys[rows],
        "o",
        ms=13,
        mfc="none",
        mec=MINIMUM_COLOR,
        mew=2.2,
        zorder=9,
        label="Local minimum of U",
    )
    draw_endpoints(ax, scenario)
    fig.colorbar(img, ax=ax, shrink=0.85, pad=0.02, label=r"$\log_{10}(1 + U)$")
    axis_labels(ax)


def _attraction_ceiling(world: World, cfg: APFConfig, aim: Vec) -> float:
    """``log10(1 + max U_att)`` over the floor: the top of the colour scale, above which
    only repulsion reaches (so the obstacles' zones saturate, and both panels share it)."""
    x0, y0, x1, y1 = world.bounds
    corners = np.array([(x0, y0), (x0, y1), (x1, y0), (x1, y1)])
    return float(np.log10(1.0 + 0.5 * cfg.xi * np.max(np.sum((corners - aim) ** 2, axis=1))))


def _stride(xs: Vec, ys: Vec) -> int:
    return max(1, round(max(len(xs), len(ys)) / ARROWS))


def _draw_forces(ax: Axes, scenario: Scenario, cfg: APFConfig, aim: Vec, xs: Vec, ys: Vec) -> None:
    """Unit force directions at the free points of a coarse grid, longer where stronger."""
    from ..field.simulate import resultant_force

    goal = np.asarray(scenario.goal, np.float64)
    radius = float(scenario.robot.radius)
    pts = np.array([(x, y) for y in ys for x in xs])
    pts = pts[[scenario.world.clearance(p) > radius for p in pts]]
    if not len(pts):
        return
    f = np.array([resultant_force(scenario.world, p, aim, goal, scenario.robot, cfg) for p in pts])
    mag = np.hypot(f[:, 0], f[:, 1])
    unit = f / np.where(mag > 0, mag, 1.0)[:, None]
    level = np.log10(1.0 + mag)
    span = float(level.max() - level.min()) or 1.0
    cell = xs[1] - xs[0] if len(xs) > 1 else 1.0
    length = (0.35 + 0.65 * (level - level.min()) / span) * 0.9 * cell
    ax.quiver(
        pts[:, 0],
        pts[:, 1],
        unit[:, 0] * length,
        unit[:, 1] * length,
        angles="xy",
        scale_units="xy",
        scale=1.0,
        pivot="middle",
        color="white",
        edgecolor="black",
        linewidth=0.4,
        width=0.0026,
        headwidth=3.4,
        headlength=3.6,
        headaxislength=3.2,
        zorder=4,
    )


def _local_minima(u: NDArray[np.float64]) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Rows and columns of the samples lowest within their 5 x 5 neighbourhood; of equal
    minima a few samples apart (a symmetric field), only one."""
    filled = np.where(np.isfinite(u), u, np.inf)
    low = ndimage.minimum_filter(filled, size=5, mode="constant", cval=np.inf)
    minima = (filled <= low) & np.isfinite(filled)
    groups, count = ndimage.label(ndimage.binary_dilation(minima, np.ones((5, 5), bool)))
    if not count:
        return np.empty(0, np.intp), np.empty(0, np.intp)
    where = ndimage.minimum_position(filled, groups, np.arange(1, count + 1))
    rc = np.array(where, dtype=np.intp).reshape(-1, 2)
    return rc[:, 0], rc[:, 1]


def _field_legend(fig: Figure, axes: Any) -> None:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles: list[Any] = [
        Patch(facecolor=OBSTACLE_COLOR, edgecolor="#1e1e1e", label="Obstacle"),
        Line2D(
            [],
            [],
            marker=r"$\rightarrow$",
            mfc="white",
            mec="black",
            mew=0.4,
            ls="none",
            ms=16,
            label="Force direction (length: log magnitude)",
        ),
    ]
    seen = {h.get_label() for h in handles}
    for ax in axes:
        for h, text in zip(*ax.get_legend_handles_labels(), strict=True):
            if text not in seen:
                seen.add(text)
                handles.append(h)
    fig.legend(handles=handles, loc="outside lower center", ncols=3, frameon=False)
