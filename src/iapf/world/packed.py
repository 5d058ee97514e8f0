"""Worlds packed for the compiled kernels: boxes and polygons, listed in buckets.

Both kinds of world become the same arrays (:class:`Packed`). An obstacle is made of
*parts*: axis-aligned boxes (a shape world's rectangles and border walls; a grid world's
runs of blocked cells along a row) and simple polygons. Every part has an owner, the
obstacle id. A uniform grid of buckets lists, for each bucket, the parts whose bounding box
overlaps it, so that a query near a point looks only at the parts near it
(:mod:`iapf.world.queries`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

__all__ = ["Packed", "pack"]

Vec = NDArray[np.float64]
Ids = NDArray[np.int64]


class Packed(NamedTuple):
    """A world as arrays (see the module docstring). Parts ``0 .. B-1`` are boxes."""

    box: Vec  # (B, 4) xmin, ymin, xmax, ymax
    box_owner: Ids  # (B,)
    ax: Vec  # (E,) polygon edges: starts ...
    ay: Vec
    bx: Vec  # ... and ends
    by: Vec
    poly_start: Ids  # (Q + 1,) edges of polygon q: poly_start[q] .. poly_start[q + 1]
    poly_owner: Ids  # (Q,)
    part_box: Vec  # (B + Q, 4) bounding box of every part
    obstacles: int
    bucket: float
    x0: float  # lower-left corner of the bucket grid
    y0: float
    nbx: int
    nby: int
    bstart: Ids  # (nbx * nby + 1,) bucket j lists bitems[bstart[j] : bstart[j + 1]]
    bitems: Ids
    part_c0: Ids  # (B + Q,) the first bucket column and row that each part is listed in
    part_r0: Ids


def pack(
    boxes: NDArray[np.float64],
    box_owner: NDArray[np.int64],
    polygons: list[NDArray[np.float64]],
    poly_owner: NDArray[np.int64],
    obstacles: int,
    extent: tuple[float, float, float, float],
    bucket: float,
) -> Packed:
    """Pack parts; ``extent`` is the region the bucket grid covers (queries outside it
    fall into its edge buckets)."""
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    if polygons:
        a = np.concatenate(polygons)
        b = np.concatenate([np.roll(p, -1, axis=0) for p in polygons])
        pboxes = np.array([[*p.min(axis=0), *p.max(axis=0)] for p in polygons])
    else:
        a = b = np.empty((0, 2))
        pboxes = np.empty((0, 4))
    poly_start = np.cumsum([0] + [len(p) for p in polygons]).astype(np.int64)
    part_box = np.vstack([boxes, pboxes])
    x0, y0, x1, y1 = extent
    nbx = max(1, math.ceil((x1 - x0) / bucket))
    nby = max(1, math.ceil((y1 - y0) / bucket))
    c0 = np.clip(np.floor((part_box[:, 0] - x0) / bucket), 0, nbx - 1).astype(np.int64)
    c1 = np.clip(np.floor((part_box[:, 2] - x0) / bucket), 0, nbx - 1).astype(np.int64)
    r0 = np.clip(np.floor((part_box[:, 1] - y0) / bucket), 0, nby - 1).astype(np.int64)
    r1 = np.clip(np.floor((part_box[:, 3] - y0) / bucket), 0, nby - 1).astype(np.int64)
    bstart, bitems = _bucket_lists(c0, c1, r0, r1, nbx, nby)
    return Packed(
        boxes,
        np.asarray(box_owner, dtype=np.int64),
        np.ascontiguousarray(a[:, 0]),
        np.ascontiguousarray(a[:, 1]),
        np.ascontiguousarray(b[:, 0]),
        np.ascontiguousarray(b[:, 1]),
        poly_start,
        np.asarray(poly_owner, dtype=np.int64),
        part_box,
        int(obstacles),
        float(bucket),
        float(x0),
        float(y0),
        int(nbx),
        int(nby),
        bstart,
        bitems,
        c0,
        r0,
    )


def _bucket_lists(c0: Ids, c1: Ids, r0: Ids, r1: Ids, nbx: int, nby: int) -> tuple[Ids, Ids]:
    """CSR lists of the parts in each bucket (ascending part ids within a bucket)."""
    widths = c1 - c0 + 1
    counts = widths * (r1 - r0 + 1)
    part = np.repeat(np.arange(len(c0)), counts)
    local = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
    w = widths[part]
    bucket = (r0[part] + local // w) * nbx + c0[part] + local % w
    order = np.argsort(bucket, kind="stable")
    bstart = np.concatenate([[0], np.cumsum(np.bincount(bucket, minlength=nbx * nby))])
    return bstart.astype(np.int64), part[order].astype(np.int64)
