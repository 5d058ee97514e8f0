"""Exact ray casting at a scanner's pace: part by part over a fan of beams, or beam by beam
through a cell index of the static world, built once.

A scan of evenly spread beams (``angle_min + increment * b``) is cast part by part
(:func:`_fan`): every box and polygon edge within reach, nearest first, tries only the
beams inside the angle that it subtends from the scanner (a polynomial atan2, widened by
its error and a beam each side), and only those whose range so far lies beyond the part's
distance, so a beam meets one or two parts. Beams at any angles, and worlds with more parts
than :data:`FAN_PARTS` a beam, walk the cell index instead.

A :class:`RayIndex` covers the packed world's bucket region (:mod:`iapf.world.packed`)
with a uniform grid of small cells. Each cell lists the *primitives* that come within a
hair (``eps``) of it: the world's boxes whole, and its polygons edge by edge. Two tables
let a beam cross open floor without visiting its cells: per cell and per direction
sector (32 sectors, read from a beam's slope without trigonometry), how many whole columns
(rows, for a steep beam) ahead stay empty wherever a ray from the cell in that sector can
be in them; and per cell, the chessboard distance to the nearest listing cell. Near
obstacles a beam walks the cells one by one (Amanatides and Woo, 1987) and stops in the
first cell whose exit lies beyond its nearest hit. A hit is computed by the same arithmetic
as the slab test and the edge test of the brute-force caster, so the range is bit for bit
the smallest distance over all the world's parts; the index only decides which parts to
try. Primitives that reach outside the covered region are tried as well by a beam that
leaves it, and a beam that starts outside it tries every primitive.

People (discs) are cast apart, disc by disc: the angle that a disc subtends from the
scanner picks the few beams it can touch, and only those are tested.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import NDArray

from .core_world import Packed

__all__ = ["RayIndex", "build_index", "scan_ranges"]

Vec = NDArray[np.float64]
Ids = NDArray[np.int64]

CELLS_MAX = 1 << 14
"""Most cells of an index (the cell side grows to keep a large world within it)."""
LOOKAHEAD = 32
"""Most open columns that one entry of the sector table counts (it bounds the time to
build the table; a beam over wider open floor jumps again)."""
SUB = 4
"""Direction sectors per octant; a direction's sector is read from its slope."""
SECTORS = 8 * SUB
FAN_PARTS = 2
"""A scan of evenly spread beams is cast part by part (:func:`_fan`) when the world has at
most this many primitives a beam, else beam by beam through the cells (:func:`_world`)."""
_TAN = np.tan(np.arange(SUB + 1) * (math.pi / 4) / SUB)
_TAN[-1] = 1.0


@numba.njit(cache=True)
def _unit(key: np.uint64) -> float:
    """A uniform number in (0, 1) from ``key`` (SplitMix64, Steele et al. 2014)."""
    z = key + np.uint64(0x9E3779B97F4A7C15)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    z = z ^ (z >> np.uint64(31))
    return (float(z >> np.uint64(11)) + 0.5) / 9007199254740992.0


@numba.njit(cache=True)
def _gauss(seed: int, step: int, beam: int) -> float:
    """A standard normal number that depends only on (seed, step, beam) (Box-Muller)."""
    key = np.uint64(seed) * np.uint64(0x100000001B3) + np.uint64(step) * np.uint64(65537)
    key = key * np.uint64(4099) + np.uint64(beam)
    u1 = _unit(key * np.uint64(2))
    u2 = _unit(key * np.uint64(2) + np.uint64(1))
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


class RayIndex(NamedTuple):
    """A static world prepared for casting (see the module docstring).

    Primitives ``0 .. boxes - 1`` are boxes ``(xmin, ymin, xmax, ymax)``; the rest are
    polygon edges ``(ax, ay, bx - ax, by - ay)``.
    """

    prim: Vec  # (P, 4)
    boxes: int
    x0: float  # lower-left corner of the cells
    y0: float
    cell: float  # side of a cell, metres
    inv: float  # 1 / cell
    nx: int
    ny: int
    cstart: Ids  # (nx * ny + 1,) cell j lists citems[cstart[j] : cstart[j + 1]]
    citems: NDArray[np.int32]
    dist: NDArray[np.int32]  # (nx * ny,) chessboard distance to a listing cell
    outer: NDArray[np.int32]  # primitives that reach outside the covered region
    eps: float  # how far outside a cell a primitive may be and still be listed in it
    free: NDArray[np.uint16]  # (nx * ny * SECTORS,) open cells ahead in each sector
    geometry: Vec  # (5,) x0, y0, cell, 1 / cell, eps: the scalars as one array


def _primitives(w: Packed) -> tuple[Vec, int]:
    boxes = np.asarray(w.box, dtype=np.float64).reshape(-1, 4)
    edges = np.stack([w.ax, w.ay, w.bx - w.ax, w.by - w.ay], axis=1).reshape(-1, 4)
    return np.ascontiguousarray(np.vstack([boxes, edges])), len(boxes)


def _cell_side(w: Packed, prim: Vec, boxes: int) -> float:
    """About the typical primitive's size (a box's shorter side, half an edge), within
    [0.05, 1] m and at most ``CELLS_MAX`` cells: cells so small that a beam walks many
    of them cost more than the few extra parts that larger ones list."""
    width, height = w.nbx * w.bucket, w.nby * w.bucket
    sides = np.concatenate(
        [
            np.minimum(prim[:boxes, 2] - prim[:boxes, 0], prim[:boxes, 3] - prim[:boxes, 1]),
            0.5 * np.hypot(prim[boxes:, 2], prim[boxes:, 3]),
        ]
    )
    sides = sides[(sides > 0) & (sides < 0.5 * max(width, height))]
    side = float(np.median(sides)) if len(sides) else 1.0
    return max(min(max(side, 0.05), 1.0), math.sqrt(width * height / CELLS_MAX))


def build_index(w: Packed, cell: float | None = None) -> RayIndex:
    """The cell index of ``w`` (``cell``: the side of a cell, metres; chosen when None).

    Examples
    --------
    >>> from iapf.world.shapes import ShapeWorld
    >>> ix = build_index(ShapeWorld((4.0, 3.0)).arrays, cell=0.5)
    >>> ix.nx, ix.ny, ix.boxes
    (12, 10, 4)
    """
    prim, boxes = _primitives(w)
    x0, y0 = float(w.x0), float(w.y0)
    x1, y1 = x0 + w.nbx * w.bucket, y0 + w.nby * w.bucket
    side = _cell_side(w, prim, boxes) if cell is None else float(cell)
    nx, ny = max(1, math.ceil((x1 - x0) / side)), max(1, math.ceil((y1 - y0) / side))
    eps = 1e-9 * max(1.0, abs(x0), abs(y0), abs(x1), abs(y1))
    cstart, citems = _cell_lists(prim, boxes, x0, y0, side, nx, ny, eps)
    listed = np.diff(cstart) > 0
    dist = _chessboard(listed, nx, ny)
    free = _free_ahead(listed, nx, ny, _TAN, LOOKAHEAD)
    ends = prim[:, :2] + prim[:, 2:]
    lo, hi = np.minimum(prim[:, :2], ends), np.maximum(prim[:, :2], ends)
    lo[:boxes], hi[:boxes] = prim[:boxes, :2], prim[:boxes, 2:]
    gx1, gy1 = x0 + nx * side, y0 + ny * side
    m = 4.0 * eps
    outside = (
        (lo[:, 0] < x0 + m) | (lo[:, 1] < y0 + m) | (hi[:, 0] > gx1 - m) | (hi[:, 1] > gy1 - m)
    )
    return RayIndex(
        prim,
        boxes,
        x0,
        y0,
        side,
        1.0 / side,
        nx,
        ny,
        cstart,
        citems,
        dist,
        np.flatnonzero(outside).astype(np.int32),
        eps,
        free,
        np.array([x0, y0, side, 1.0 / side, eps]),
    )


@numba.njit(cache=True)
def _edge_meets_cell(p: Vec, cx0: float, cy0: float, cx1: float, cy1: float) -> bool:
    """Whether the segment ``p`` (ax, ay, ex, ey) meets the box [cx0, cx1] x [cy0, cy1]
    (separating axes: the box's two and the segment's normal)."""
    ax, ay, ex, ey = p[0], p[1], p[2], p[3]
    if max(ax, ax + ex) < cx0 or min(ax, ax + ex) > cx1:
        return False
    if max(ay, ay + ey) < cy0 or min(ay, ay + ey) > cy1:
        return False
    s0 = (cx0 - ax) * ey - (cy0 - ay) * ex
    s1 = (cx1 - ax) * ey - (cy0 - ay) * ex
    s2 = (cx0 - ax) * ey - (cy1 - ay) * ex
    s3 = (cx1 - ax) * ey - (cy1 - ay) * ex
    return not (min(min(s0, s1), min(s2, s3)) > 0.0 or max(max(s0, s1), max(s2, s3)) < 0.0)


@numba.njit(cache=True)
def _cells_of(
    prim: Vec, boxes: int, i: int, x0: float, y0: float, side: float, nx: int, ny: int, eps: float
) -> tuple[int, int, int, int]:
    p = prim[i]
    if i < boxes:
        lx, ly, hx, hy = p[0], p[1], p[2], p[3]
    else:
        lx, hx = min(p[0], p[0] + p[2]), max(p[0], p[0] + p[2])
        ly, hy = min(p[1], p[1] + p[3]), max(p[1], p[1] + p[3])
    c0 = int(math.floor((lx - eps - x0) / side))
    c1 = int(math.floor((hx + eps - x0) / side))
    r0 = int(math.floor((ly - eps - y0) / side))
    r1 = int(math.floor((hy + eps - y0) / side))
    return max(c0, 0), min(c1, nx - 1), max(r0, 0), min(r1, ny - 1)


@numba.njit(cache=True)
def _cell_lists(
    prim: Vec, boxes: int, x0: float, y0: float, side: float, nx: int, ny: int, eps: float
) -> tuple[Ids, NDArray[np.int32]]:
    """CSR lists of the primitives within ``eps`` of each cell, in ascending order."""
    counts = np.zeros(nx * ny + 1, dtype=np.int64)
    for rnd in range(2):
        if rnd == 1:
            for j in range(nx * ny):
                counts[j + 1] += counts[j]
            items = np.empty(counts[nx * ny], dtype=np.int32)
            fill = counts[:-1].copy()
        for i in range(len(prim)):
            c0, c1, r0, r1 = _cells_of(prim, boxes, i, x0, y0, side, nx, ny, eps)
            for r in range(r0, r1 + 1):
                for c in range(c0, c1 + 1):
                    if i >= boxes:
                        bx0, by0 = x0 + c * side - eps, y0 + r * side - eps
                        if not _edge_meets_cell(
                            prim[i], bx0, by0, bx0 + side + 2 * eps, by0 + side + 2 * eps
                        ):
                            continue
                    j = r * nx + c
                    if rnd == 0:
                        counts[j + 1] += 1
                    else:
                        items[fill[j]] = i
                        fill[j] += 1
    return counts, items


@numba.njit(cache=True)
def _chessboard(listed: NDArray[np.bool_], nx: int, ny: int) -> NDArray[np.int32]:
    """Chessboard distance, in cells, from each cell to the nearest listing cell (two
    passes; a large number where no cell lists anything)."""
    big = np.int32(1 << 29)
    d = np.empty(len(listed), dtype=np.int32)  # a loop: np.where costs seconds to compile
    for j in range(len(listed)):
        d[j] = 0 if listed[j] else big
    for r in range(ny):
        for c in range(nx):
            j = r * nx + c
            v = d[j]
            if r > 0:
                v = min(v, d[j - nx] + 1)
                if c > 0:
                    v = min(v, d[j - nx - 1] + 1)
                if c < nx - 1:
                    v = min(v, d[j - nx + 1] + 1)
            if c > 0:
                v = min(v, d[j - 1] + 1)
            d[j] = v
    for r in range(ny - 1, -1, -1):
        for c in range(nx - 1, -1, -1):
            j = r * nx + c
            v = d[j]
            if r < ny - 1:
                v = min(v, d[j + nx] + 1)
                if c > 0:
                    v = min(v, d[j + nx - 1] + 1)
                if c < nx - 1:
                    v = min(v, d[j + nx + 1] + 1)
            if c < nx - 1:
                v = min(v, d[j + 1] + 1)
            d[j] = v
    return d


@numba.njit(cache=True)
def _sector_slopes(sector: int, tan: Vec) -> tuple[int, int, float, float]:
    """Major axis (0: x, 1: y), its sign, and the range of the signed minor change per
    unit of major advance of the directions in ``sector`` (widened by a hair)."""
    sub = sector % SUB
    minor = 1 if (sector // SUB) % 2 == 0 else -1
    major = 1 if (sector // (2 * SUB)) % 2 == 0 else -1
    axis = sector // (4 * SUB)
    lo, hi = tan[sub], tan[sub + 1]
    m0, m1 = (lo, hi) if minor > 0 else (-hi, -lo)
    return axis, major, m0 - 1e-9, m1 + 1e-9


@numba.njit(cache=True, inline="always")
def _sector(dx: float, dy: float, tan: Vec) -> int:
    """The sector of the direction (dx, dy): axis, signs, and slope band (see
    :func:`_sector_slopes`)."""
    ax, ay = abs(dx), abs(dy)
    if ax >= ay:
        axis, major, minor, a, b = 0, dx, dy, ax, ay
    else:
        axis, major, minor, a, b = 1, dy, dx, ay, ax
    sub = 0
    for i in range(1, SUB):
        if b > tan[i] * a:
            sub += 1
    return ((axis * 2 + (0 if major > 0.0 else 1)) * 2 + (0 if minor >= 0.0 else 1)) * SUB + sub


@numba.njit(cache=True)
def _free_ahead(
    listed: NDArray[np.bool_], nx: int, ny: int, tan: Vec, cap: int
) -> NDArray[np.uint16]:
    """For each cell that lists nothing and each sector: how many whole columns (rows,
    for a y-major sector) ahead are empty wherever a ray from anywhere in the cell with a
    direction in the sector can be in them (0 for a listing cell)."""
    colpre = np.zeros((nx, ny + 1), dtype=np.int32)  # listed cells of column c below row r
    rowpre = np.zeros((ny, nx + 1), dtype=np.int32)
    for r in range(ny):
        for c in range(nx):
            v = 1 if listed[r * nx + c] else 0
            colpre[c, r + 1] = colpre[c, r] + v
            rowpre[r, c + 1] = rowpre[r, c] + v
    free = np.zeros(nx * ny * SECTORS, dtype=np.uint16)
    cap = min(cap, 65535)
    for sector in range(SECTORS):
        axis, major, m0, m1 = _sector_slopes(sector, tan)
        nmaj, nmin = (nx, ny) if axis == 0 else (ny, nx)
        for r in range(ny):
            for c in range(nx):
                if listed[r * nx + c]:
                    continue
                big, small = (c, r) if axis == 0 else (r, c)
                n = 0
                for k in range(cap + 1):  # column k ahead; 0: the cell's own column
                    line = big + major * k
                    if line < 0 or line >= nmaj:
                        break
                    near = max(k - 1, 0)  # least and most advance from the cell into it
                    lo = small + min(m0 * near, m0 * (k + 1)) - 1e-6
                    hi = small + 1.0 + max(m1 * near, m1 * (k + 1)) + 1e-6
                    a = max(int(math.floor(lo)), 0)
                    b = min(int(math.floor(hi)), nmin - 1)
                    if a <= b:
                        pre = colpre[line] if axis == 0 else rowpre[line]
                        if pre[b + 1] - pre[a] > 0:
                            break
                    n = k
                free[(r * nx + c) * SECTORS + sector] = n
    return free


@numba.njit(cache=True, inline="always")
def _hit(prim: Vec, boxes: int, i: int, ox: float, oy: float, dx: float, dy: float) -> float:
    """Distance along (dx, dy) to primitive ``i``: the slab test of a box or the crossing
    of an edge, in the brute-force caster's arithmetic."""
    if i < boxes:
        t0, t1 = 0.0, np.inf
        if dx == 0.0:
            if ox < prim[i, 0] or ox > prim[i, 2]:
                return np.inf
        else:
            ta, tb = (prim[i, 0] - ox) / dx, (prim[i, 2] - ox) / dx
            t0 = max(t0, min(ta, tb))
            t1 = min(t1, max(ta, tb))
        if dy == 0.0:
            if oy < prim[i, 1] or oy > prim[i, 3]:
                return np.inf
        else:
            ta, tb = (prim[i, 1] - oy) / dy, (prim[i, 3] - oy) / dy
            t0 = max(t0, min(ta, tb))
            t1 = min(t1, max(ta, tb))
        return t0 if t0 <= t1 else np.inf
    ex, ey = prim[i, 2], prim[i, 3]
    den = dx * ey - dy * ex
    if den == 0.0:
        return np.inf
    rx, ry = prim[i, 0] - ox, prim[i, 1] - oy
    t = (rx * ey - ry * ex) / den
    s = (rx * dy - ry * dx) / den
    if t >= 0.0 and 0.0 <= s <= 1.0:
        return t
    return np.inf


@numba.njit(cache=True)
def _world(
    prim: Vec,
    boxes: int,
    geometry: Vec,
    nx: int,
    ny: int,
    cstart: Ids,
    citems: NDArray[np.int32],
    dist: NDArray[np.int32],
    outer: NDArray[np.int32],
    free: NDArray[np.uint16],
    ox: float,
    oy: float,
    yaw: float,
    ca: Vec,
    sa: Vec,
    reach: float,
    out: Vec,
) -> None:
    """Into ``out``: the range of each beam (directions ``ca``, ``sa`` in the robot's
    frame) to the static world, ``inf`` beyond ``reach``; one loop over plain arrays."""
    x0, y0, side, inv, eps = geometry[0], geometry[1], geometry[2], geometry[3], geometry[4]
    eps *= 0.25  # a hit this far past a cell's exit lies within a listing distance of it
    tan = _TAN
    c, s = math.cos(yaw), math.sin(yaw)
    gx, gy = (ox - x0) * inv, (oy - y0) * inv
    inside = 0.0 <= gx < nx and 0.0 <= gy < ny
    cx0, cy0 = (int(gx), int(gy)) if inside else (0, 0)
    for b in range(len(ca)):
        dx, dy = c * ca[b] - s * sa[b], s * ca[b] + c * sa[b]
        best = np.inf
        if not inside:
            for i in range(len(prim)):
                best = min(best, _hit(prim, boxes, i, ox, oy, dx, dy))
            out[b] = best if best <= reach else np.inf
            continue
        cx, cy = cx0, cy0
        sector = _sector(dx, dy, tan)
        axis = sector // (4 * SUB)
        idx = 1.0 / dx if dx != 0.0 else 0.0
        idy = 1.0 / dy if dy != 0.0 else 0.0
        px = 1 if dx > 0.0 else 0  # the side of a cell that a beam leaves by, in x
        py = 1 if dy > 0.0 else 0
        sx = 1 if dx > 0.0 else -1
        sy = 1 if dy > 0.0 else -1
        left = False
        while True:
            j = cy * nx + cx
            d = dist[j]
            n = free[j * SECTORS + sector] if d > 0 else 0
            if n > 0:  # the open columns (rows) ahead in the beam's sector: cross them
                if axis == 0:
                    tn = (x0 + (cx + sx * n + px) * side - ox) * idx
                else:
                    tn = (y0 + (cy + sy * n + py) * side - oy) * idy
                if best <= tn + eps or tn > reach:
                    break
                if axis == 0:
                    cx += sx * (n + 1)
                    cy = int(math.floor((oy + tn * dy - y0) * inv))
                else:
                    cy += sy * (n + 1)
                    cx = int(math.floor((ox + tn * dx - x0) * inv))
            elif d > 1:  # the square of cells within d - 1 of this one is empty: cross it
                k = d - 1
                tx = (x0 + (cx + px + sx * k) * side - ox) * idx if dx != 0.0 else np.inf
                ty = (y0 + (cy + py + sy * k) * side - oy) * idy if dy != 0.0 else np.inf
                tn = min(tx, ty)
                if best <= tn + eps or tn > reach:
                    break
                if tx < ty:
                    cx += sx * (k + 1)
                    r = int(math.floor((oy + tn * dy - y0) * inv))
                    cy = min(max(r, cy - k), cy + k)
                else:
                    cy += sy * (k + 1)
                    q = int(math.floor((ox + tn * dx - x0) * inv))
                    cx = min(max(q, cx - k), cx + k)
            else:
                if d == 0:
                    for i in range(cstart[j], cstart[j + 1]):
                        best = min(best, _hit(prim, boxes, citems[i], ox, oy, dx, dy))
                tx = (x0 + (cx + px) * side - ox) * idx if dx != 0.0 else np.inf
                ty = (y0 + (cy + py) * side - oy) * idy if dy != 0.0 else np.inf
                leave = min(tx, ty)
                if best <= leave + eps or leave > reach:
                    break
                if tx < ty:
                    cx += sx
                else:
                    cy += sy
            if cx < 0 or cy < 0 or cx >= nx or cy >= ny:
                left = True
                break
        if left:
            for i in outer:
                best = min(best, _hit(prim, boxes, i, ox, oy, dx, dy))
        out[b] = best if best <= reach else np.inf


RINGS = 32
"""Distance rings by which the fan orders the parts, nearest first (a counting sort)."""


@numba.njit(cache=True, inline="always")
def _part_distance(prim: Vec, boxes: int, i: int, ox: float, oy: float) -> float:
    """Euclidean distance from ``(ox, oy)`` to primitive ``i`` (0 inside a box)."""
    if i < boxes:
        qx = max(prim[i, 0] - ox, 0.0, ox - prim[i, 2])
        qy = max(prim[i, 1] - oy, 0.0, oy - prim[i, 3])
        return math.sqrt(qx * qx + qy * qy)
    ex, ey = prim[i, 2], prim[i, 3]
    rx, ry = ox - prim[i, 0], oy - prim[i, 1]
    ll = ex * ex + ey * ey
    u = min(max((rx * ex + ry * ey) / ll, 0.0), 1.0) if ll > 0.0 else 0.0
    qx, qy = rx - u * ex, ry - u * ey
    return math.sqrt(qx * qx + qy * qy)


ATAN_ERROR = 1e-4
"""Radians by which the fan widens a part's angle beyond :func:`_atan2`'s error (below
2e-5 rad), before the beam on either side is added."""


@numba.njit(cache=True, inline="always")
def _atan2(y: float, x: float) -> float:
    """``atan2(y, x)`` within 2e-5 rad, by a polynomial on the octant (Abramowitz and
    Stegun 4.4.49): the fan needs a part's angle only to pick its beams."""
    ax, ay = abs(x), abs(y)
    if ax == 0.0 and ay == 0.0:
        return 0.0
    steep = ay > ax
    z = ax / ay if steep else ay / ax
    z2 = z * z
    a = z * (0.9998660 + z2 * (-0.3302995 + z2 * (0.1801410 + z2 * (-0.0851330 + z2 * 0.0208351))))
    if steep:
        a = 0.5 * math.pi - a
    if x < 0.0:
        a = math.pi - a
    return -a if y < 0.0 else a


@numba.njit(cache=True, inline="always")
def _silhouette(
    prim: Vec, boxes: int, i: int, ox: float, oy: float
) -> tuple[float, float, float, float]:
    """Two points of primitive ``i``, relative to ``(ox, oy)``, between which (the shorter
    way round) the whole primitive is seen from an origin outside it."""
    if i >= boxes:
        ax, ay = prim[i, 0] - ox, prim[i, 1] - oy
        return ax, ay, ax + prim[i, 2], ay + prim[i, 3]
    x0, y0, x1, y1 = prim[i, 0] - ox, prim[i, 1] - oy, prim[i, 2] - ox, prim[i, 3] - oy
    if x0 > 0.0:  # the box lies to the right of the origin
        if y0 > 0.0:
            return x1, y0, x0, y1
        if y1 < 0.0:
            return x0, y0, x1, y1
        return x0, y0, x0, y1
    if x1 < 0.0:  # to the left
        if y0 > 0.0:
            return x0, y0, x1, y1
        if y1 < 0.0:
            return x1, y0, x0, y1
        return x1, y0, x1, y1
    if y0 > 0.0:  # above
        return x0, y0, x1, y0
    return x0, y1, x1, y1  # below


@numba.njit(cache=True)
def _fan(
    prim: Vec,
    boxes: int,
    eps: float,
    ox: float,
    oy: float,
    yaw: float,
    ca: Vec,
    sa: Vec,
    angle_min: float,
    increment: float,
    reach: float,
    out: Vec,
) -> None:
    """Into ``out``: the range of each beam to the static world, part by part instead of
    beam by beam (beams ``angle_min + increment * b``, ``increment`` > 0).

    Each primitive within reach is taken nearest first (by distance rings); the angle it
    subtends from the scanner picks the beams it can touch (widened by a beam on each
    side), and among those it is tried only on a beam whose range so far is beyond the
    primitive's distance (less a hair, ``4 eps``): a primitive farther than a beam's
    nearest hit cannot lower it. The hit is the same arithmetic as :func:`_hit`, so each
    range is the least over all the primitives that can matter, bit for bit."""
    n = len(ca)
    c, s = math.cos(yaw), math.sin(yaw)
    dxs = np.empty(n)
    dys = np.empty(n)
    for b in range(n):
        dxs[b] = c * ca[b] - s * sa[b]
        dys[b] = s * ca[b] + c * sa[b]
        out[b] = np.inf
    parts = len(prim)
    near = np.empty(parts)
    count = np.zeros(RINGS + 1, dtype=np.int64)
    limit = reach + 4.0 * eps
    scale = RINGS / limit
    for i in range(parts):
        d = _part_distance(prim, boxes, i, ox, oy)
        near[i] = d
        if d <= limit:
            count[min(int(d * scale), RINGS - 1) + 1] += 1
    for k in range(RINGS):
        count[k + 1] += count[k]
    order = np.empty(count[RINGS], dtype=np.int32)
    for i in range(parts):
        d = near[i]
        if d <= limit:
            k = min(int(d * scale), RINGS - 1)
            order[count[k]] = i
            count[k] += 1
    two_pi = 2.0 * math.pi
    base = yaw + angle_min
    per = 1.0 / increment  # beams a radian
    turn = two_pi * per
    for i in order:
        d = near[i]
        cut = d - 4.0 * eps
        a1, w = 0.0, math.pi
        if d > 1e-7 * (1.0 + abs(ox) + abs(oy)) + 16.0 * eps:  # else on it or inside
            ax, ay, bx, by = _silhouette(prim, boxes, i, ox, oy)
            a1 = _atan2(ay, ax)
            w = _atan2(by, bx) - a1
            w -= two_pi * math.floor(w / two_pi)
        if abs(w - math.pi) <= 10.0 * ATAN_ERROR:
            # about half a turn (the origin next to the part): which half is not sure, and
            # from on it or inside the part, every direction may meet it: every beam
            for b in range(n):
                if out[b] > cut:
                    out[b] = min(out[b], _hit(prim, boxes, i, ox, oy, dxs[b], dys[b]))
            continue
        if w > math.pi:
            a1 += w
            w = two_pi - w
        rel = a1 - base
        rel -= two_pi * math.floor(rel / two_pi)
        f0 = (rel - ATAN_ERROR) * per
        f1 = (rel + w + ATAN_ERROR) * per
        for shift in (-turn, 0.0, turn):  # the beams one turn before, at and after
            lo = max(int(math.ceil(f0 + shift)) - 1, 0)
            hi = min(int(math.floor(f1 + shift)) + 1, n - 1)
            for b in range(lo, hi + 1):
                if out[b] > cut:
                    out[b] = min(out[b], _hit(prim, boxes, i, ox, oy, dxs[b], dys[b]))
    for b in range(n):
        if not out[b] <= reach:
            out[b] = np.inf


@numba.njit(cache=True, inline="always")
def _disc_beam(
    out: Vec,
    b: int,
    ca: Vec,
    sa: Vec,
    c: float,
    s: float,
    fx: float,
    fy: float,
    cc: float,
    reach: float,
) -> None:
    dx, dy = c * ca[b] - s * sa[b], s * ca[b] + c * sa[b]
    half = dx * fx + dy * fy
    disc = half * half - cc
    if disc < 0.0:
        return
    t = 0.0 if cc <= 0.0 else -half - math.sqrt(disc)
    if 0.0 <= t < out[b] and t <= reach:
        out[b] = t


@numba.njit(cache=True)
def _disc_ranges(
    discs: Vec,
    ox: float,
    oy: float,
    yaw: float,
    ca: Vec,
    sa: Vec,
    angle_min: float,
    increment: float,
    reach: float,
    out: Vec,
) -> None:
    """Lower ``out`` to the discs (``(P, 3)`` rows ``x, y, r``) where a beam meets one
    nearer. With ``increment`` > 0 the beams are ``angle_min + increment * b`` and a disc
    tries only the beams within the angle it subtends; with ``increment`` = 0 (beams at
    any angles) every beam tries every disc."""
    c, s = math.cos(yaw), math.sin(yaw)
    n = len(ca)
    two_pi = 2.0 * math.pi
    for k in range(len(discs)):
        fx, fy = ox - discs[k, 0], oy - discs[k, 1]
        cc = fx * fx + fy * fy - discs[k, 2] * discs[k, 2]
        dist = math.sqrt(fx * fx + fy * fy)
        if cc > 0.0 and dist - discs[k, 2] > reach * (1.0 + 1e-9) + 1e-9:
            continue
        if cc <= 0.0 or increment <= 0.0 or dist <= discs[k, 2] * (1.0 + 1e-9):
            for b in range(n):
                _disc_beam(out, b, ca, sa, c, s, fx, fy, cc, reach)
            continue
        half = math.asin(min(1.0, discs[k, 2] / dist)) * (1.0 + 1e-9) + 1e-12
        rel = math.atan2(-fy, -fx) - yaw - angle_min
        rel -= two_pi * math.floor(rel / two_pi)
        for turn in (-1.0, 0.0, 1.0):
            lo = int(math.ceil((rel - half + turn * two_pi) / increment)) - 1
            hi = int(math.floor((rel + half + turn * two_pi) / increment)) + 1
            for b in range(max(lo, 0), min(hi, n - 1) + 1):
                _disc_beam(out, b, ca, sa, c, s, fx, fy, cc, reach)


@numba.njit(cache=True)
def _gauss_noise(out: Vec, noise: float, reach: float, seed: int, step: int) -> None:
    for b in range(len(out)):
        if out[b] < np.inf:
            out[b] = min(max(out[b] + noise * _gauss(seed, step, b), 0.0), reach)


@numba.njit(cache=True)
def _scan_fan(
    prim: Vec,
    boxes: int,
    eps: float,
    discs: Vec,
    ox: float,
    oy: float,
    yaw: float,
    ca: Vec,
    sa: Vec,
    angle_min: float,
    increment: float,
    reach: float,
    noise: float,
    seed: int,
    step: int,
) -> Vec:
    out = np.empty(len(ca))
    _fan(prim, boxes, eps, ox, oy, yaw, ca, sa, angle_min, increment, reach, out)
    _disc_ranges(discs, ox, oy, yaw, ca, sa, angle_min, increment, reach, out)
    if noise > 0.0:
        _gauss_noise(out, noise, reach, seed, step)
    return out


@numba.njit(cache=True)
def _scan_cells(
    prim: Vec,
    boxes: int,
    geometry: Vec,
    nx: int,
    ny: int,
    cstart: Ids,
    citems: NDArray[np.int32],
    dist: NDArray[np.int32],
    outer: NDArray[np.int32],
    free: NDArray[np.uint16],
    discs: Vec,
    ox: float,
    oy: float,
    yaw: float,
    ca: Vec,
    sa: Vec,
    angle_min: float,
    increment: float,
    reach: float,
    noise: float,
    seed: int,
    step: int,
) -> Vec:
    out = np.empty(len(ca))
    _world(
        prim,
        boxes,
        geometry,
        nx,
        ny,
        cstart,
        citems,
        dist,
        outer,
        free,
        ox,
        oy,
        yaw,
        ca,
        sa,
        reach,
        out,
    )
    _disc_ranges(discs, ox, oy, yaw, ca, sa, angle_min, increment, reach, out)
    if noise > 0.0:
        _gauss_noise(out, noise, reach, seed, step)
    return out


def scan_ranges(
    ix: RayIndex,
    discs: Vec,
    ox: float,
    oy: float,
    yaw: float,
    ca: Vec,
    sa: Vec,
    angle_min: float,
    increment: float,
    reach: float,
    noise: float = 0.0,
    seed: int = 0,
    step: int = 0,
    *,
    method: str = "auto",
) -> Vec:
    """The ranges of one scan: the world (``ix``), then the discs (``(P, 3)`` rows
    ``x, y, r``), then, with ``noise`` > 0, Gaussian noise of that deviation on every
    hit, a pure function of ``(seed, step, beam)``, clipped to ``[0, reach]``.

    The beams' directions in the robot's frame are ``ca``, ``sa``; with ``increment`` > 0
    they are ``angle_min + increment * b`` (which lets a disc try only its own beams, and
    the world be cast part by part). ``method``: ``"fan"`` (part by part, beams evenly
    spread), ``"cells"`` (beam by beam through the cell index) or ``"auto"``: the fan
    where the world has at most ``FAN_PARTS`` primitives a beam. Both give the same
    ranges, bit for bit. The index travels to the compiled kernel as plain arrays (a
    tuple of arrays costs far more to pass than the scan costs to cast).

    Examples
    --------
    >>> from iapf.world.shapes import ShapeWorld
    >>> ix = build_index(ShapeWorld((10.0, 4.0)).arrays)
    >>> a = np.array([-math.pi / 2, 0.0, math.pi / 2])
    >>> scan_ranges(ix, np.empty((0, 3)), 2.0, 2.0, 0.0, np.cos(a), np.sin(a),
    ...             -math.pi / 2, math.pi / 2, 10.0).tolist()
    [2.0, 8.0, 2.0]
    """
    if method == "auto":
        fan = increment > 0.0 and len(ix.prim) <= FAN_PARTS * len(ca)
    elif method in ("fan", "cells"):
        fan = method == "fan"
        if fan and not increment > 0.0:
            raise ValueError("the fan casts evenly spread beams: increment must be > 0")
    else:
        raise ValueError(f"method must be 'auto', 'fan' or 'cells', got {method!r}")
    if fan:
        return _scan_fan(
            ix.prim,
            ix.boxes,
            ix.eps,
            discs,
            float(ox),
            float(oy),
            float(yaw),
            ca,
            sa,
            float(angle_min),
            float(increment),
            float(reach),
            float(noise),
            int(seed),
            int(step),
        )
    return _scan_cells(
        ix.prim,
        ix.boxes,
        ix.geometry,
        ix.nx,
        ix.ny,
        ix.cstart,
        ix.citems,
        ix.dist,
        ix.outer,
        ix.free,
        discs,
        float(ox),
        float(oy),
        float(yaw),
        ca,
        sa,
        float(angle_min),
        float(increment),
        float(reach),
        float(noise),
        int(seed),
        int(step),
    )
