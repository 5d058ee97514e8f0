"""What the robot knows: its own occupancy map, marked by laser hits and cleared along rays.

As Nav2's obstacle layer: beams clear the cells they cross up to one cell short of their
hit (or up to ``clear_range`` when they hit nothing), then every hit within ``mark_range``
marks the cell the beam enters there occupied (a hit on a grid wall lies on the wall
cell's boundary: the wall is marked, not the free cell before it), so that a scan's own
hits are never cleared by its neighbouring beams. The cell the robot stands in is never
marked. Neighbouring beams cross the same cells, so only every k-th beam clears, k chosen
so that the clearing beams are at most 0.7 cells apart at ``clear_range``. The map starts
from the prior (``known = "map"``: the robot's map; ``"none"``: all unknown), and scans
overwrite it: an obstacle only in the map is cleared once the robot sees through it, and
a person who walked away stops blocking.
Cells hold ROS ``OccupancyGrid`` values: -1 unknown, 0 free, 100 occupied.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from .core_robot import OccupancyGrid, ParameterError
from .messages import Scan, sensor_pose

__all__ = ["BeliefMap", "UNKNOWN", "FREE", "OCCUPIED"]

UNKNOWN, FREE, OCCUPIED = -1, 0, 100
Vec = NDArray[np.float64]


class BeliefMap:
    """The robot's occupancy map (the robot's state, updated in place for speed).

    Parameters
    ----------
    shape : (rows, cols)
    resolution : float
        Cell side, metres.
    origin : (x, y)
        World position of the lower-left corner, as :class:`~iapf.world.grid.OccupancyGrid`.
    prior : OccupancyGrid, optional
        The map the robot starts with, of the same shape: its blocked cells occupied, the
        rest free. None: everything unknown.
    mark_range, clear_range : float
        Hits up to ``mark_range`` mark; beams clear up to ``clear_range`` metres (4 m,
        Nav2's default raytrace range is 3 m; the laser reads 10 m). Marks beyond the
        clearing range may stay when what made them has gone (a person far away): the
        navigator clears the map when they leave it without a path.
    range_error : float
        How far off a range may be, metres (five standard deviations of the laser's
        noise): a hit that may lie this much short of a cell the map holds occupied marks
        that cell, not the free one before it.

    Examples
    --------
    >>> b = BeliefMap((4, 6), 1.0, (0.0, 0.0))
    >>> scan = Scan(0.0, 0.0, 1.0, 0.05, 10.0, np.array([3.2]))
    >>> b.update(np.array([0.5, 1.5, 0.0]), scan)
    >>> b.cells[2].tolist()  # row 2 holds y in [1, 2): cleared up to a cell short of the hit
    [0, 0, 0, 100, -1, -1]
    """

    def __init__(
        self,
        shape: tuple[int, int],
        resolution: float,
        origin: tuple[float, float],
        prior: OccupancyGrid | None = None,
        *,
        mark_range: float = math.inf,
        clear_range: float = 4.0,
        range_error: float = 0.0,
    ) -> None:
        if not (math.isfinite(resolution) and resolution > 0):
            raise ParameterError(f"resolution must be > 0, got {resolution}")
        if mark_range <= 0 or clear_range <= 0:
            raise ParameterError(
                f"mark_range and clear_range must be > 0, got {mark_range}, {clear_range}"
            )
        if not (math.isfinite(range_error) and range_error >= 0):
            raise ParameterError(f"range_error must be >= 0, got {range_error}")
        self.resolution = float(resolution)
        self.origin = (float(origin[0]), float(origin[1]))
        self.mark_range, self.clear_range = float(mark_range), float(clear_range)
        self.range_error = float(range_error)
        self.cells = np.full(shape, UNKNOWN, dtype=np.int8)
        if prior is not None:
            if prior.shape != tuple(shape):
                raise ParameterError(
                    f"prior must have the map's shape {tuple(shape)}, got {prior.shape}"
                )
            self.cells[:] = np.where(prior.occupied, OCCUPIED, FREE)
        self._start = self.cells.copy()

    def reset(self) -> None:
        """Forget what the scans marked and cleared: back to the prior (Nav2's clear-costmap
        recovery, for a map that people have left marks on)."""
        self.cells[:] = self._start

    def update(self, pose: Vec, scan: Scan, skip: NDArray[np.bool_] | None = None) -> None:
        """Clear along every beam of ``scan`` taken at ``pose``, then mark its hits, but
        those of the beams ``skip`` says (a person the robot tracks is no wall: those
        beams clear up to the person and mark nothing)."""
        pose = sensor_pose(scan, pose)
        ranges = np.ascontiguousarray(scan.ranges)
        marks = ranges if skip is None else np.where(skip, np.inf, ranges)
        _update(
            self.cells,
            self.resolution,
            self.origin[0],
            self.origin[1],
            float(pose[0]),
            float(pose[1]),
            float(pose[2]),
            *scan.units(),
            ranges,
            marks,
            scan.range_max,
            self.mark_range,
            self.clear_range,
            self.range_error,
        )

    def occupancy(self, *, unknown_is_free: bool = True) -> OccupancyGrid:
        """The map as a grid of blocked cells (unknown cells free unless told otherwise)."""
        blocked = self.cells == OCCUPIED
        if not unknown_is_free:
            blocked |= self.cells == UNKNOWN
        return OccupancyGrid(blocked, self.resolution, self.origin)

    def snapshot(self) -> NDArray[np.int8]:
        """A copy of the cells (for figures and bags)."""
        return self.cells.copy()


@numba.njit(cache=True)
def _cell(x: float, y: float, res: float, ox: float, oy: float, rows: int) -> tuple[int, int]:
    return rows - 1 - int(math.floor((y - oy) / res)), int(math.floor((x - ox) / res))


HIT_TOLERANCE = 1e-6
"""How near the hit, in cells, a grid line is taken for the face that the beam hit: the hit
of a grid wall lies on a line to rounding (see :func:`_hit_cell`)."""


@numba.njit(cache=True)
def _face(g: float, d: float, other: float, d_other: float) -> tuple[float, int, int]:
    """For the hit's grid coordinate ``g`` along a beam moving by ``d`` on this axis: how far
    (cells) the nearest grid line is, and the cell entered across it (this axis, then the
    other axis's cell at the crossing)."""
    if d == 0.0:
        return np.inf, 0, 0
    line = math.floor(g + 0.5)
    at = other - (g - line) * d_other / d  # the other coordinate where the beam crosses
    nudge = 1e-9 if d_other > 0.0 else -1e-9  # at a corner: the cell the beam goes on into
    return abs(g - line), int(line) if d > 0.0 else int(line) - 1, int(math.floor(at + nudge))


@numba.njit(cache=True)
def _known_hit(
    cells: NDArray[np.int8],
    px: float,
    py: float,
    dx: float,
    dy: float,
    r: float,
    res: float,
    ox: float,
    oy: float,
    window: float,
) -> tuple[bool, int, int]:
    """Whether the beam passes a cell not free on the map (or off it) within ``window``
    metres of range ``r``, and the nearest such (col, row-up)."""
    t0 = max(r - window, 0.0)
    gx, gy = (px + t0 * dx - ox) / res, (py + t0 * dy - oy) / res
    cx, cy = int(math.floor(gx)), int(math.floor(gy))
    sx = 1 if dx > 0.0 else -1
    sy = 1 if dy > 0.0 else -1
    tx = t0 + ((cx + (sx > 0)) - gx) * res / dx if dx != 0.0 else np.inf
    ty = t0 + ((cy + (sy > 0)) - gy) * res / dy if dy != 0.0 else np.inf
    ddx = res / abs(dx) if dx != 0.0 else np.inf
    ddy = res / abs(dy) if dy != 0.0 else np.inf
    enter, best, bx, by = t0, np.inf, 0, 0
    while enter <= r + window:
        leave = min(tx, ty)
        gap = 0.0 if enter <= r <= leave else min(abs(enter - r), abs(leave - r))
        if gap < best and not _free(cells, cx, cy):
            best, bx, by = gap, cx, cy
        if tx < ty:
            tx += ddx
            cx += sx
        else:
            ty += ddy
            cy += sy
        enter = leave
    return best < np.inf, bx, by


@numba.njit(cache=True)
def _hit_cell(
    cells: NDArray[np.int8],
    px: float,
    py: float,
    dx: float,
    dy: float,
    r: float,
    res: float,
    ox: float,
    oy: float,
    noise: float,
) -> tuple[int, int]:
    """The cell that the beam from (px, py) along the unit (dx, dy) enters at range ``r``,
    read with a range error of up to ``noise`` metres.

    A hit on a grid wall lies on a boundary of the wall's cell, and rounding puts the point
    on either side of it: the cell containing the point may be the free one the beam
    leaves. So a hit on a grid line (within ``HIT_TOLERANCE`` cells) marks the cell the beam
    enters across that line; any other hit, the cell holding it. Range noise puts a hit
    short of the wall, in the free cell before it, or leaves the face in doubt where a beam
    meets a wall's corner: when the cell chosen is free on the map and the beam passes a
    cell that is not within ``noise`` metres of ``r``, the nearest such is taken (a hit
    explained by a wall the map holds marks that wall, not the free cell before it).
    """
    rows = cells.shape[0]
    gx, gy = (px + r * dx - ox) / res, (py + r * dy - oy) / res
    ex, xc, xr = _face(gx, dx, gy, dy)  # across an x line: (col, row-up)
    ey, yr, yc = _face(gy, dy, gx, dx)  # across a y line: (row-up, col)
    if min(ex, ey) <= HIT_TOLERANCE:
        col, up = (xc, xr) if ex <= ey else (yc, yr)
    else:
        col, up = int(math.floor(gx)), int(math.floor(gy))
    if noise > 0.0 and _free(cells, col, up):
        found, kc, ku = _known_hit(cells, px, py, dx, dy, r, res, ox, oy, noise)
        if found:  # off the map: the map's edge, which is not marked
            col, up = kc, ku
    return rows - 1 - up, col


@numba.njit(cache=True)
def _free(cells: NDArray[np.int8], cx: int, cy: int) -> bool:
    rows, cols = cells.shape
    return 0 <= cx < cols and 0 <= cy < rows and cells[rows - 1 - cy, cx] == 0


@numba.njit(cache=True)
def _clear_ray(
    cells: NDArray[np.int8],
    res: float,
    ox: float,
    oy: float,
    px: float,
    py: float,
    dx: float,
    dy: float,
    length: float,
) -> None:
    """Free the cells the segment from (px, py) along (dx, dy) crosses before ``length``.

    A segment whose both ends lie two cells or more inside the map walks the flat cell
    index without a bounds check per cell (the rounding of the running crossing times
    moves the walk by less than a cell off the exact segment); any other walks checked."""
    rows, cols = cells.shape
    gx, gy = (px - ox) / res, (py - oy) / res
    cx, cy = int(math.floor(gx)), int(math.floor(gy))
    sx = 1 if dx > 0.0 else -1
    sy = 1 if dy > 0.0 else -1
    tx = ((cx + (sx > 0)) - gx) * res / dx if dx != 0.0 else np.inf
    ty = ((cy + (sy > 0)) - gy) * res / dy if dy != 0.0 else np.inf
    ddx = res / abs(dx) if dx != 0.0 else np.inf
    ddy = res / abs(dy) if dy != 0.0 else np.inf
    t = 0.0
    ex = math.floor(gx + length * dx / res)
    ey = math.floor(gy + length * dy / res)
    if 2 <= cx < cols - 2 and 2 <= cy < rows - 2 and 2 <= ex < cols - 2 and 2 <= ey < rows - 2:
        flat = cells.reshape(-1)
        k = (rows - 1 - cy) * cols + cx
        kx, ky = sx, -sy * cols
        while t < length:
            flat[k] = 0
            if tx < ty:
                t = tx
                tx += ddx
                k += kx
            else:
                t = ty
                ty += ddy
                k += ky
        return
    while t < length:
        if 0 <= cx < cols and 0 <= cy < rows:
            cells[rows - 1 - cy, cx] = 0
        if tx < ty:
            t = tx
            tx += ddx
            cx += sx
        else:
            t = ty
            ty += ddy
            cy += sy


@numba.njit(cache=True)
def _update(
    cells: NDArray[np.int8],
    res: float,
    ox: float,
    oy: float,
    px: float,
    py: float,
    yaw: float,
    ca: Vec,
    sa: Vec,
    ranges: Vec,
    marks: Vec,
    range_max: float,
    mark_range: float,
    clear_range: float,
    noise: float,
) -> None:
    rows, cols = cells.shape
    cy, sy = math.cos(yaw), math.sin(yaw)
    # clearing beams at most 0.7 cells apart where clearing ends: neighbours cross the same
    # cells, so every k-th beam clears (all of them mark)
    step = math.atan2(ca[0] * sa[1] - sa[0] * ca[1], ca[0] * ca[1] + sa[0] * sa[1])
    spread = abs(step) * min(clear_range, range_max) if len(ca) > 1 else 0.0
    stride = max(1, int(0.7 * res / spread)) if spread > 0.0 else 1
    for b in range(0, len(ca), stride):
        r = ranges[b]
        length = min(r - res, clear_range) if math.isfinite(r) else min(range_max, clear_range)
        if length > 0.0:
            dx, dy = cy * ca[b] - sy * sa[b], sy * ca[b] + cy * sa[b]
            _clear_ray(cells, res, ox, oy, px, py, dx, dy, length)
    own_i, own_j = _cell(px, py, res, ox, oy, rows)
    for b in range(len(ca)):
        r = marks[b]
        if math.isfinite(r) and r <= mark_range:
            dx, dy = cy * ca[b] - sy * sa[b], sy * ca[b] + cy * sa[b]
            i, j = _hit_cell(cells, px, py, dx, dy, r, res, ox, oy, noise)
            if 0 <= i < rows and 0 <= j < cols and not (i == own_i and j == own_j):
                cells[i, j] = 100
