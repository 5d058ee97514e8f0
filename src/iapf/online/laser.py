"""A 2-D laser scanner, ray-cast exactly against the true world and the moving discs.

Shape worlds and grid worlds alike are packed into boxes and polygons
(:mod:`iapf.world.packed`); a scan casts them through a cell index built once per world
(:mod:`iapf.online.raycast`: open floor crossed in jumps, only the parts near a beam tried),
and the people's discs apart, each on the few beams that it subtends. Boxes are hit by the
slab method, polygons edge by edge, discs by the quadratic: the ranges are the exact
distances along each beam (to rounding), bit for bit those of the plain bucket walk that
came before (:func:`cast_reference`, kept to compare with). Range noise is Gaussian, a
counter-based hash of ``(seed, step, beam)`` (SplitMix64 and Box-Muller), so a scan is a
pure function of the world, the pose and the step number.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import ClassVar

import numba
import numpy as np
from numpy.typing import NDArray

from .core_world import Packed, ParameterError
from .messages import Scan, beam_units
from .ranges import Range, check_fields
from .raycast import RayIndex, _gauss, build_index, scan_ranges

__all__ = ["Laser", "cast_rays", "cast_reference", "index_of", "sense"]

Vec = NDArray[np.float64]


@dataclass(frozen=True)
class Laser:
    """A scanner mounted on the robot (defaults: at its centre, a Hokuyo UST-10LX-like
    270 deg, 1081 beams, 10 m).

    Attributes
    ----------
    beams : int
        Number of beams, >= 2, spread evenly over ``fov`` (both ends included).
    fov : float
        Field of view, radians, centred on the robot's heading; at most 2 pi.
    range_min, range_max : float
        Metres; a beam with nothing within ``range_max`` reads ``inf``.
    noise : float
        Standard deviation of the Gaussian range noise, metres (0: exact).
    mount_x, mount_y, mount_yaw : float
        The scanner's pose in the robot's frame (metres, radians; the ``base_link`` to
        laser transform): the beams start there, and their angles are in its frame.

    Examples
    --------
    >>> Laser(beams=3, fov=math.pi).angles().tolist() == [-math.pi / 2, 0.0, math.pi / 2]
    True
    """

    beams: int = 1081
    fov: float = 1.5 * math.pi
    range_min: float = 0.05
    range_max: float = 10.0
    noise: float = 0.01
    mount_x: float = 0.0
    mount_y: float = 0.0
    mount_yaw: float = 0.0

    RANGES: ClassVar[dict[str, Range]] = {
        "beams": Range(2, 10_000, integer=True),
        "fov": Range(0.0, 2 * math.pi, low_open=True, unit="rad"),
        "range_min": Range(0.0, 100.0, high_open=True, unit="m"),
        "range_max": Range(0.0, 100.0, low_open=True, unit="m"),
        "noise": Range(0.0, 1.0, unit="m"),
        "mount_x": Range(-2.0, 2.0, unit="m"),
        "mount_y": Range(-2.0, 2.0, unit="m"),
        "mount_yaw": Range(-math.pi, math.pi, unit="rad"),
    }

    def __post_init__(self) -> None:
        check_fields(self, self.RANGES, "laser.")
        if not self.range_min < self.range_max:
            raise ParameterError(
                f"laser.range_min must be < laser.range_max, "
                f"got {self.range_min} and {self.range_max}"
            )

    @property
    def increment(self) -> float:
        """Angle between neighbouring beams, radians (a full circle does not repeat its
        first beam)."""
        full = self.fov >= 2 * math.pi - 1e-12
        return self.fov / (self.beams if full else self.beams - 1)

    def angles(self) -> Vec:
        """Beam angles in the robot's frame, ``(beams,)``."""
        return _angles(self.fov, self.increment, self.beams)

    @functools.cached_property
    def _fan(self) -> tuple[float, float, float, Vec, Vec, tuple[float, float, float]]:
        """What every scan of this laser shares: its first and last angles, the increment,
        the beams' unit directions and the mounting pose (computed once per laser)."""
        a = self.angles()
        ca, sa = beam_units(float(a[0]), self.increment, self.beams)
        mount = (self.mount_x, self.mount_y, self.mount_yaw)
        return float(a[0]), float(a[-1]), self.increment, ca, sa, mount


@functools.lru_cache(maxsize=16)
def _angles(fov: float, increment: float, beams: int) -> Vec:
    a = np.asarray(-0.5 * fov + increment * np.arange(beams), dtype=np.float64)
    a.setflags(write=False)
    return a


@numba.njit(cache=True)
def _ray_box(w: Packed, p: int, ox: float, oy: float, dx: float, dy: float) -> float:
    t0, t1 = 0.0, np.inf
    for dim in range(2):
        o = ox if dim == 0 else oy
        d = dx if dim == 0 else dy
        lo, hi = w.box[p, dim], w.box[p, dim + 2]
        if d == 0.0:
            if o < lo or o > hi:
                return np.inf
        else:
            ta, tb = (lo - o) / d, (hi - o) / d
            t0 = max(t0, min(ta, tb))
            t1 = min(t1, max(ta, tb))
    return t0 if t0 <= t1 else np.inf


@numba.njit(cache=True)
def _ray_polygon(w: Packed, q: int, ox: float, oy: float, dx: float, dy: float) -> float:
    best = np.inf
    for e in range(w.poly_start[q], w.poly_start[q + 1]):
        ex, ey = w.bx[e] - w.ax[e], w.by[e] - w.ay[e]
        den = dx * ey - dy * ex
        if den == 0.0:
            continue  # parallel: a grazing beam meets the neighbouring edges instead
        rx, ry = w.ax[e] - ox, w.ay[e] - oy
        t = (rx * ey - ry * ex) / den
        s = (rx * dy - ry * dx) / den
        if t >= 0.0 and 0.0 <= s <= 1.0 and t < best:
            best = t
    return best


@numba.njit(cache=True)
def _ray_world(w: Packed, ox: float, oy: float, dx: float, dy: float, reach: float) -> float:
    """Distance along the unit direction (dx, dy) to the first part, ``inf`` beyond reach."""
    gx, gy = (ox - w.x0) / w.bucket, (oy - w.y0) / w.bucket
    cx = int(math.floor(min(max(gx, 0.0), w.nbx - 1.0)))
    cy = int(math.floor(min(max(gy, 0.0), w.nby - 1.0)))
    sx = 1 if dx > 0.0 else -1
    sy = 1 if dy > 0.0 else -1
    tx = ((cx + (sx > 0)) - gx) * w.bucket / dx if dx != 0.0 else np.inf
    ty = ((cy + (sy > 0)) - gy) * w.bucket / dy if dy != 0.0 else np.inf
    ddx = w.bucket / abs(dx) if dx != 0.0 else np.inf
    ddy = w.bucket / abs(dy) if dy != 0.0 else np.inf
    nb = len(w.box_owner)
    best = np.inf
    while True:
        j = cy * w.nbx + cx
        for i in range(w.bstart[j], w.bstart[j + 1]):
            p = w.bitems[i]
            t = (
                _ray_box(w, p, ox, oy, dx, dy)
                if p < nb
                else _ray_polygon(w, p - nb, ox, oy, dx, dy)
            )
            best = min(best, t)
        leave = min(tx, ty)
        if best <= leave or leave > reach:
            break
        if tx < ty:
            cx += sx
            tx += ddx
        else:
            cy += sy
            ty += ddy
        if cx < 0 or cy < 0 or cx >= w.nbx or cy >= w.nby:
            break
    return best if best <= reach else np.inf


def cast_rays(
    w: Packed,
    discs: Vec,
    ox: float,
    oy: float,
    yaw: float,
    angles: Vec,
    reach: float,
    noise: float = 0.0,
    seed: int = 0,
    step: int = 0,
) -> Vec:
    """Exact distance along each beam to the world or a disc (``discs``: ``(P, 3)`` rows
    ``x, y, r``); ``inf`` where nothing lies within ``reach``. With ``noise`` > 0 each hit
    gets Gaussian noise of that deviation, a pure function of ``(seed, step, beam)``,
    clipped to ``[0, reach]``.

    Examples
    --------
    >>> from iapf.world.shapes import ShapeWorld
    >>> w = ShapeWorld((10.0, 4.0)).arrays
    >>> a = np.array([0.0, math.pi / 2])  # to the disc ahead, to the wall on the left
    >>> cast_rays(w, np.array([[5.0, 2.0, 0.5]]), 2.0, 2.0, 0.0, a, 10.0).tolist()
    [2.5, 2.0]
    """
    angles = np.ascontiguousarray(angles, dtype=np.float64).reshape(-1)
    return scan_ranges(
        index_of(w),
        np.ascontiguousarray(discs, dtype=np.float64).reshape(-1, 3),
        ox,
        oy,
        yaw,
        np.cos(angles),
        np.sin(angles),
        0.0,
        0.0,
        reach,
        noise,
        seed,
        step,
    )


_INDEXES: dict[int, tuple[Packed, RayIndex]] = {}
INDEXES_KEPT = 8


def index_of(w: Packed) -> RayIndex:
    """The cell index of ``w`` (:func:`iapf.online.raycast.build_index`), built on first
    use and kept for the few worlds used last.

    A packed world's arrays are read-only, so an index never goes stale; it is kept by
    the world's identity, and the world itself is kept beside it, so that the identity
    cannot pass to another world while the entry lives.
    """
    hit = _INDEXES.get(id(w))
    if hit is not None and hit[0] is w:
        return hit[1]
    if len(_INDEXES) >= INDEXES_KEPT:
        _INDEXES.pop(next(iter(_INDEXES)))
    ix = build_index(w)
    _INDEXES[id(w)] = (w, ix)
    return ix


@numba.njit(cache=True)
def cast_reference(
    w: Packed,
    discs: Vec,
    ox: float,
    oy: float,
    yaw: float,
    ca: Vec,
    sa: Vec,
    reach: float,
    noise: float,
    seed: int,
    step: int,
) -> Vec:
    """The brute bucket walk that :func:`cast_rays` replaced, kept as the reference that
    ``bench/laser.py`` and the tests compare the cell index with: the same ranges, bit for
    bit. The beams' directions in the robot's frame are ``ca``, ``sa``."""
    out = np.empty(len(ca))
    cy, sy = math.cos(yaw), math.sin(yaw)
    for b in range(len(ca)):
        dx, dy = cy * ca[b] - sy * sa[b], sy * ca[b] + cy * sa[b]
        best = _ray_world(w, ox, oy, dx, dy, reach)
        for k in range(len(discs)):
            fx, fy = ox - discs[k, 0], oy - discs[k, 1]
            half = dx * fx + dy * fy
            c = fx * fx + fy * fy - discs[k, 2] * discs[k, 2]
            disc = half * half - c
            if disc < 0.0:
                continue
            t = 0.0 if c <= 0.0 else -half - math.sqrt(disc)
            if 0.0 <= t < best and t <= reach:
                best = t
        if noise > 0.0 and best < np.inf:
            best = min(max(best + noise * _gauss(seed, step, b), 0.0), reach)
        out[b] = best
    return out


def sense(
    world: Packed, discs: Vec, pose: Vec, laser: Laser, *, seed: int, step: int, time: float
) -> Scan:
    """The scan of ``laser`` on a robot at ``pose``: exact ranges from the scanner's
    mounting pose plus the seeded noise of ``step``.

    Examples
    --------
    >>> from iapf.world.shapes import ShapeWorld
    >>> w = ShapeWorld((10.0, 4.0)).arrays
    >>> s = sense(w, np.empty((0, 3)), np.array([2.0, 2.0, 0.0]),
    ...           Laser(beams=3, fov=math.pi, noise=0.0), seed=0, step=0, time=0.0)
    >>> s.ranges.tolist()  # to the right wall, ahead, to the left wall
    [2.0, 8.0, 2.0]
    """
    a0, a1, inc, ca, sa, mount = laser._fan
    x, y, yaw = float(pose[0]), float(pose[1]), float(pose[2])
    if mount[0] != 0.0 or mount[1] != 0.0:
        c, s = math.cos(yaw), math.sin(yaw)
        x, y = x + c * mount[0] - s * mount[1], y + s * mount[0] + c * mount[1]
    if (
        not isinstance(discs, np.ndarray)
        or discs.dtype != np.float64
        or discs.ndim != 2
        or not discs.flags.c_contiguous
    ):
        discs = np.ascontiguousarray(discs, dtype=np.float64).reshape(-1, 3)
    ranges = scan_ranges(
        index_of(world),
        discs,
        x,
        y,
        yaw + mount[2],
        ca,
        sa,
        a0,
        inc,
        laser.range_max,
        laser.noise,
        int(seed),
        int(step),
    )
    return Scan.unchecked(a0, a1, inc, laser.range_min, laser.range_max, ranges, float(time), mount)
