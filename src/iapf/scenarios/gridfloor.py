"""Seeded indoor floor plans drawn straight on a cell grid, and start/goal pairs on them.

A floor is a square of ``size`` cells with a one-cell outer wall. Its inside is split into
rooms by recursive binary splitting; every split draws a one-cell interior wall across the
piece being split and cuts doors (gaps 3 to 6 cells wide) into it, at least one, more on
long walls, so every room can be reached. A later wall never ends in a door: the cells
around each door are kept out of both walls and furniture. Each room then gets a few
pieces of furniture: shelves against one of its walls and free-standing tables, each
two cells clear of anything else, so no piece cuts a room in two.

Room sides scale with the floor but are capped, so a large floor has many rooms rather
than a few huge ones (at most ``size // 4`` and at most 48 cells a side).

Everything is drawn from ``numpy.random.default_rng(seed)`` in a fixed order, so one
``(seed, size)`` always gives the same floor. This is the grid counterpart of
:mod:`iapf.scenarios.generate`, which draws floors in metres for the potential-field
planners; this one feeds grid-search benchmarks.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from ..errors import ParameterError

__all__ = ["indoor_grid", "query_pairs", "room_sides"]

SMALLEST_SIZE = 32  # below this a floor holds no room with furniture worth the name
LARGEST_ROOM = 48  # cap on a room side, cells
DOOR_WIDTH = (3, 6)  # door gap, cells, both ends included
DOOR_SPACING = 2  # a wall gets one door per DOOR_SPACING * largest room side of length
DOOR_DEPTH = 3  # cells kept free of walls and furniture on both sides of a door
CLEARANCE = 2  # free cells around each piece of furniture
SPLIT_CHANCE = 0.3  # chance of splitting a room that could be split but need not be
PIECE_TRIES = 8  # random placements tried for one piece of furniture

Rect = tuple[int, int, int, int]  # r0, r1, c0, c1: rows r0..r1-1, columns c0..c1-1


def room_sides(size: int) -> tuple[int, int]:
    """Smallest and largest room side, in cells, on a floor of ``size`` cells a side.

    Examples
    --------
    >>> room_sides(128), room_sides(2048)
    ((12, 32), (18, 48))
    """
    largest = int(np.clip(size // 4, 16, LARGEST_ROOM))
    return max(6, largest * 3 // 8), largest


def indoor_grid(seed: int, size: int) -> NDArray[np.bool_]:
    """A seeded indoor floor plan: outer wall, rooms, doors and furniture.

    Parameters
    ----------
    seed : int
        Seed of ``numpy.random.default_rng``; the same seed and size give the same floor.
    size : int
        Side of the square grid, cells (>= 32).

    Returns
    -------
    (size, size) bool array
        True where a cell is blocked (wall or furniture).

    Examples
    --------
    >>> occ = indoor_grid(0, 64)
    >>> occ.shape, occ.dtype, bool(occ[0].all() and occ[:, -1].all())
    ((64, 64), dtype('bool'), True)
    >>> bool((indoor_grid(0, 64) == occ).all()), bool((indoor_grid(1, 64) == occ).all())
    (True, False)
    """
    if not isinstance(size, int | np.integer) or size < SMALLEST_SIZE:
        raise ParameterError(f"size must be an integer >= {SMALLEST_SIZE}, got {size!r}")
    rng = np.random.default_rng(seed)
    smallest, largest = room_sides(int(size))
    occ = np.zeros((size, size), dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    keep_free = np.zeros((size, size), dtype=bool)  # door gaps and the floor around them
    rooms = _split_rooms(occ, keep_free, rng, (1, size - 1, 1, size - 1), smallest, largest)
    for room in rooms:
        _furnish(occ, keep_free, rng, room)
    return occ


def _split_rooms(
    occ: NDArray[np.bool_],
    keep_free: NDArray[np.bool_],
    rng: np.random.Generator,
    whole: Rect,
    smallest: int,
    largest: int,
) -> list[Rect]:
    """Split ``whole`` into rooms, drawing walls and doors into ``occ``; return the rooms."""
    rooms: list[Rect] = []
    stack = [whole]
    while stack:
        r0, r1, c0, c1 = stack.pop()
        height, width = r1 - r0, c1 - c0
        vertical = width > height or (width == height and rng.random() < 0.5)
        side = width if vertical else height
        can_split = side >= 2 * smallest + 1
        if not can_split or (side <= largest and rng.random() >= SPLIT_CHANCE):
            rooms.append((r0, r1, c0, c1))
            continue
        lo = (c0 if vertical else r0) + smallest
        hi = (c1 if vertical else r1) - smallest  # wall line in lo..hi-1 leaves both >= smallest
        at = _wall_line(keep_free, rng, (r0, r1, c0, c1), vertical, lo, hi)
        if at is None:  # every line would end in a door: keep the piece whole
            rooms.append((r0, r1, c0, c1))
            continue
        if vertical:
            occ[r0:r1, at] = True
            _cut_doors(occ, keep_free, rng, at, r0, r1, vertical, largest)
            stack += [(r0, r1, c0, at), (r0, r1, at + 1, c1)]
        else:
            occ[at, c0:c1] = True
            _cut_doors(occ, keep_free, rng, at, c0, c1, vertical, largest)
            stack += [(r0, at, c0, c1), (at + 1, r1, c0, c1)]
    return rooms


def _wall_line(
    keep_free: NDArray[np.bool_],
    rng: np.random.Generator,
    rect: Rect,
    vertical: bool,
    lo: int,
    hi: int,
) -> int | None:
    """A random wall line in ``lo..hi-1`` whose two ends do not meet a door."""
    r0, r1, c0, c1 = rect
    for at in rng.permutation(np.arange(lo, hi)):
        at = int(at)
        if vertical:
            ends_free = not (keep_free[r0 - 1, at] or keep_free[r1, at])
        else:
            ends_free = not (keep_free[at, c0 - 1] or keep_free[at, c1])
        if ends_free:
            return at
    return None


def _cut_doors(
    occ: NDArray[np.bool_],
    keep_free: NDArray[np.bool_],
    rng: np.random.Generator,
    at: int,
    start: int,
    stop: int,
    vertical: bool,
    largest: int,
) -> None:
    """Cut doors into the wall on line ``at`` that runs over ``start..stop-1``."""
    length = stop - start
    n_doors = max(1, length // (DOOR_SPACING * largest))
    edges = np.linspace(start, stop, n_doors + 1).astype(int)
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        width = int(rng.integers(DOOR_WIDTH[0], DOOR_WIDTH[1] + 1))
        width = min(width, b - a - 2)  # a door keeps one cell of wall at each end
        lo = int(rng.integers(a + 1, b - width))
        hi = lo + width
        zone = (slice(lo - 1, hi + 1), slice(at - DOOR_DEPTH, at + DOOR_DEPTH + 1))
        if vertical:
            occ[lo:hi, at] = False
            keep_free[zone] = True
        else:
            occ[at, lo:hi] = False
            keep_free[zone[::-1]] = True


def _furnish(
    occ: NDArray[np.bool_],
    keep_free: NDArray[np.bool_],
    rng: np.random.Generator,
    room: Rect,
) -> None:
    """Put shelves and tables into ``room`` (its inside, walls excluded)."""
    r0, r1, c0, c1 = room
    height, width = r1 - r0, c1 - c0
    n_pieces = int(rng.integers(1, 2 + height * width // 250))
    taken: list[Rect] = []  # placed pieces grown by CLEARANCE
    for _ in range(n_pieces):
        for _ in range(PIECE_TRIES):
            piece = _shelf(rng, room) if rng.random() < 0.5 else _table(rng, room)
            if piece is None:
                break
            a0, a1, b0, b1 = piece
            grown = (a0 - CLEARANCE, a1 + CLEARANCE, b0 - CLEARANCE, b1 + CLEARANCE)
            if any(_overlap(grown, t) for t in taken):
                continue
            if keep_free[max(a0 - 1, 0) : a1 + 1, max(b0 - 1, 0) : b1 + 1].any():
                continue
            occ[a0:a1, b0:b1] = True
            taken.append(grown)
            break


def _shelf(rng: np.random.Generator, room: Rect) -> Rect | None:
    """A thin piece against one wall of ``room``, clear of the room's corners."""
    r0, r1, c0, c1 = room
    height, width = r1 - r0, c1 - c0
    side = int(rng.integers(4))
    along = width if side < 2 else height
    across = height if side < 2 else width
    if along < 2 * CLEARANCE + 3 or across < 2 * CLEARANCE + 3:
        return None
    length = int(rng.integers(3, max(4, along // 2)))
    depth = int(rng.integers(1, 3))
    first = int(rng.integers(CLEARANCE, along - CLEARANCE - length + 1))
    if side == 0:  # against the top wall
        return r0, r0 + depth, c0 + first, c0 + first + length
    if side == 1:  # bottom
        return r1 - depth, r1, c0 + first, c0 + first + length
    if side == 2:  # left
        return r0 + first, r0 + first + length, c0, c0 + depth
    return r0 + first, r0 + first + length, c1 - depth, c1  # right


def _table(rng: np.random.Generator, room: Rect) -> Rect | None:
    """A free-standing piece at least CLEARANCE cells from the walls of ``room``."""
    r0, r1, c0, c1 = room
    inner_h, inner_w = r1 - r0 - 2 * CLEARANCE, c1 - c0 - 2 * CLEARANCE
    if inner_h < 4 or inner_w < 4:
        return None
    h = int(rng.integers(2, max(3, inner_h // 3)))
    w = int(rng.integers(2, max(3, inner_w // 3)))
    a0 = r0 + CLEARANCE + int(rng.integers(0, inner_h - h + 1))
    b0 = c0 + CLEARANCE + int(rng.integers(0, inner_w - w + 1))
    return a0, a0 + h, b0, b0 + w


def _overlap(a: Rect, b: Rect) -> bool:
    return a[0] < b[1] and b[0] < a[1] and a[2] < b[3] and b[2] < a[3]


def query_pairs(
    occupied: NDArray[np.bool_], n: int, seed: int
) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """``n`` seeded start/goal pairs, far apart, in the largest 4-connected free region.

    Any two cells of a 4-connected free region are joined by a path of orthogonal moves,
    which the no-corner-cutting rule always allows, so every pair is solvable.

    Parameters
    ----------
    occupied : (H, W) bool array
        True where a cell is blocked.
    n : int
        Number of pairs (>= 0).
    seed : int
        Seed of ``numpy.random.default_rng``.

    Returns
    -------
    list of ((row, col), (row, col))
        Start and goal cells. A pair is at least ``max(H, W) // 4`` apart in Manhattan
        distance when 64 random goals for its start offer such a cell; otherwise the
        farthest of them is taken.

    Examples
    --------
    >>> occ = indoor_grid(0, 64)
    >>> pairs = query_pairs(occ, 3, seed=1)
    >>> len(pairs), all(not occ[s] and not occ[g] for s, g in pairs)
    (3, True)
    >>> pairs == query_pairs(occ, 3, seed=1)
    True
    """
    occ = np.asarray(occupied, dtype=bool)
    if occ.ndim != 2 or occ.size == 0:
        raise ParameterError(f"occupied must be a non-empty 2-D array, got shape {occ.shape}")
    if n < 0:
        raise ParameterError(f"n must be >= 0, got {n}")
    labels, count = ndimage.label(~occ, structure=ndimage.generate_binary_structure(2, 1))
    if count == 0:
        raise ParameterError("occupied has no free cell to put a start or goal on")
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    cells = np.argwhere(labels == int(np.argmax(sizes)))
    rng = np.random.default_rng(seed)
    wanted = max(occ.shape) // 4
    pairs = []
    for _ in range(n):
        start = cells[rng.integers(len(cells))]
        goals = cells[rng.integers(len(cells), size=64)]
        dist = np.abs(goals - start).sum(axis=1)
        far = np.flatnonzero(dist >= wanted)
        goal = goals[far[0]] if len(far) else goals[int(np.argmax(dist))]
        pairs.append(((int(start[0]), int(start[1])), (int(goal[0]), int(goal[1]))))
    return pairs
