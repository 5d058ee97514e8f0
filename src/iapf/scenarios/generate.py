"""Seeded random indoor floors: rooms, doors and furniture, with reachable start/goal pairs.

A floor is a rectangle split into rooms by recursive binary splitting. Every split adds one
straight interior wall, 0.2 m thick, with one door gap in it, so all rooms are connected
(the walls form a tree). Each room then gets a few pieces of furniture (shelves against a
wall, free-standing tables) that keep clear of the doors and leave the room passable.

Everything is drawn from ``numpy.random.default_rng(seed)`` in a fixed order, so one seed
always gives the same floor and the same start/goal pairs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from ..errors import ParameterError, ScenarioError
from ..field.config import Robot
from ..scenario import Scenario
from ..search.astar import astar
from ..world.grid import OccupancyGrid
from ..world.shapes import ShapeWorld

__all__ = [
    "Door",
    "FloorPlan",
    "floor_plan",
    "random_floor",
    "check_floor_arguments",
    "MAX_PAIRS",
    "MAX_FURNITURE",
    "MAX_FLOOR_SIDE",
]

Rect = tuple[float, float, float, float]

WALL = 0.2  # thickness of interior walls, metres
ROOM_SIDE = (4.0, 9.0)  # a room side is split when longer than 9 m; no piece is below 4 m
SMALLEST_ROOM = 3.0  # ... unless doors leave no such cut of a side over 9 m
DOOR_MARGIN = 0.5  # from a door's edge to the end of its wall or to a wall meeting it
DOOR_ZONE = 0.8  # depth of the zone kept free of furniture on both sides of a door
SPLIT_CHANCE = 0.5  # chance of splitting a room that could be split but need not be
RESOLUTION = 0.1  # grid of the passability and reachability checks, metres
PIECE_TRIES = 30  # random placements tried for one piece of furniture
POINT_TRIES = 100  # random points tried for one start or goal
PAIR_TRIES = 200  # start/goal candidates tried for one pair before giving up
MAX_PAIRS = 1000  # start/goal pairs per floor
MAX_FURNITURE = 20  # most pieces per room: a 200 x 200 m floor with 20 a room takes about 8 s
MAX_FLOOR_SIDE = 200.0  # metres: a 0.1 m reachability grid (and a 0.05 m map) of 4,000 cells


@dataclass(frozen=True)
class Door:
    """A gap in an interior wall.

    Attributes
    ----------
    vertical : bool
        True when the wall is vertical (constant x): the door is crossed along x.
    at : float
        Coordinate of the wall's centre line (x when vertical, else y), metres.
    lo, hi : float
        Extent of the gap along the wall, metres.

    Examples
    --------
    >>> Door(vertical=True, at=10.0, lo=4.0, hi=5.2)
    Door(vertical=True, at=10.0, lo=4.0, hi=5.2)
    """

    vertical: bool
    at: float
    lo: float
    hi: float

    @property
    def width(self) -> float:
        return self.hi - self.lo

    def zone(self, depth: float = DOOR_ZONE) -> Rect:
        """The gap with ``depth`` metres of floor on either side: ``(xmin, ymin, xmax, ymax)``.

        Examples
        --------
        >>> Door(vertical=True, at=5.0, lo=2.0, hi=3.0).zone()
        (4.1, 2.0, 5.9, 3.0)
        """
        reach = WALL / 2 + depth
        a, b = round(self.at - reach, 9), round(self.at + reach, 9)
        return (a, self.lo, b, self.hi) if self.vertical else (self.lo, a, self.hi, b)


@dataclass(frozen=True)
class FloorPlan:
    """A generated floor: rooms, the walls between them, their doors, and furniture.

    Attributes
    ----------
    size : (float, float)
        Width and height of the floor, metres; its border is a wall.
    rooms : tuple of (xmin, ymin, xmax, ymax)
        Free interior of every room, between the faces of its walls.
    walls : tuple of (xmin, ymin, xmax, ymax)
        Interior wall pieces (each wall is two pieces, one on each side of its door).
    doors : tuple of Door
        One per interior wall.
    furniture : tuple of (xmin, ymin, xmax, ymax)
    """

    size: tuple[float, float]
    rooms: tuple[Rect, ...]
    walls: tuple[Rect, ...]
    doors: tuple[Door, ...]
    furniture: tuple[Rect, ...]

    def world(self, *, furniture: bool = True) -> ShapeWorld:
        """The floor as a :class:`~iapf.world.shapes.ShapeWorld`, walls first, then furniture."""
        rects = self.walls + (self.furniture if furniture else ())
        return ShapeWorld(self.size, rectangles=rects)

    def room_of(self, xy: tuple[float, float]) -> int | None:
        """Index of the room holding point ``xy``, or None (in a wall or a doorway).

        Examples
        --------
        >>> plan = floor_plan(3)
        >>> plan.room_of(plan.rooms[1][:2]), plan.room_of((-1.0, -1.0))
        (1, None)
        """
        for i, (x0, y0, x1, y1) in enumerate(self.rooms):
            if x0 <= xy[0] <= x1 and y0 <= xy[1] <= y1:
                return i
        return None


# -- rooms and doors ------------------------------------------------------------------------


def _on_boundary(door: Door, box: Rect) -> bool:
    """Whether ``door`` lies in one of the walls bounding ``box``."""
    x0, y0, x1, y1 = box
    faces, (lo, hi) = ((x0, x1), (y0, y1)) if door.vertical else ((y0, y1), (x0, x1))
    walls_at = (faces[0] - WALL / 2, faces[1] + WALL / 2)
    on_face = any(math.isclose(door.at, w) for w in walls_at)
    return on_face and door.lo >= lo - 1e-9 and door.hi <= hi + 1e-9


def _cut_candidates(
    box: Rect, vertical: bool, doors: list[Door], least: float
) -> NDArray[np.float64]:
    """Centre lines where a wall may cut ``box``: both rooms ``least`` wide, no door blocked."""
    x0, y0, x1, y1 = box
    lo, hi = (x0, x1) if vertical else (y0, y1)
    half = WALL / 2
    cuts = np.round(np.arange(lo + least + half, hi - least - half + 1e-9, 0.1), 2)
    keep = np.ones(len(cuts), dtype=bool)
    for d in doors:
        if d.vertical != vertical:  # a door in a wall that the new wall would meet
            keep &= (cuts - half >= d.hi + DOOR_MARGIN) | (cuts + half <= d.lo - DOOR_MARGIN)
    return cuts[keep]


def _choose_cut(
    rng: np.random.Generator, box: Rect, doors: list[Door], door_width: tuple[float, float]
) -> tuple[bool, float] | None:
    """``(vertical, centre line)`` of the wall splitting ``box``, or None to keep it a room."""
    w, h = box[2] - box[0], box[3] - box[1]
    need_wall = door_width[1] + 2 * DOOR_MARGIN  # length of a wall that can hold a door
    axes = [(True, w, h), (False, h, w)]  # (vertical cut, side it cuts, length of the wall)
    axes.sort(key=lambda a: -a[1])  # cut the longer side first
    allowed = [a for a in axes if a[1] >= 2 * ROOM_SIDE[0] + WALL and a[2] >= need_wall]
    if not allowed:
        return None
    too_long = max(w, h) > ROOM_SIDE[1]
    if not too_long and rng.random() >= SPLIT_CHANCE:
        return None
    # doors in the walls around may leave no cut; a room too long then accepts smaller halves
    for least in (ROOM_SIDE[0], SMALLEST_ROOM) if too_long else (ROOM_SIDE[0],):
        for vertical, _, _ in allowed:
            cuts = _cut_candidates(box, vertical, doors, least)
            if len(cuts) and least == ROOM_SIDE[0]:
                return vertical, float(cuts[rng.integers(len(cuts))])
            if len(cuts):  # the cut that keeps the smaller half largest
                lo, hi = (box[0], box[2]) if vertical else (box[1], box[3])
                return vertical, float(cuts[np.argmax(np.minimum(cuts - lo, hi - cuts))])
    return None


def _add_wall(
    rng: np.random.Generator, box: Rect, vertical: bool, at: float, door_width: tuple[float, float]
) -> tuple[Door, list[Rect], Rect, Rect]:
    """The door, the two wall pieces and the two rooms of cutting ``box`` at ``at``."""
    x0, y0, x1, y1 = box
    lo, hi = (y0, y1) if vertical else (x0, x1)
    width = round(float(rng.uniform(*door_width)) / 0.05) * 0.05
    first = lo + DOOR_MARGIN
    last = max(first, hi - DOOR_MARGIN - width)
    d0 = round(float(rng.uniform(first, last)), 2)
    door = Door(vertical, at, d0, round(d0 + width, 2))
    a, b = round(at - WALL / 2, 2), round(at + WALL / 2, 2)
    if vertical:
        pieces = [(a, y0, b, door.lo), (a, door.hi, b, y1)]
        return door, pieces, (x0, y0, a, y1), (b, y0, x1, y1)
    pieces = [(x0, a, door.lo, b), (door.hi, a, x1, b)]
    return door, pieces, (x0, y0, x1, a), (x0, b, x1, y1)


def _partition(
    rng: np.random.Generator, size: tuple[float, float], door_width: tuple[float, float]
) -> tuple[list[tuple[Rect, list[Door]]], list[Rect], list[Door]]:
    """Split the floor recursively: rooms (each with the doors on its walls), walls, doors."""
    rooms: list[tuple[Rect, list[Door]]] = []
    walls: list[Rect] = []
    doors: list[Door] = []
    pending: list[tuple[Rect, list[Door]]] = [((0.0, 0.0, size[0], size[1]), [])]
    while pending:
        box, around = pending.pop()
        cut = _choose_cut(rng, box, around, door_width)
        if cut is None:
            rooms.append((box, around))
            continue
        door, pieces, first, second = _add_wall(rng, box, *cut, door_width)
        walls += pieces
        doors.append(door)
        for half in (second, first):  # the first half is split next
            pending.append((half, [d for d in around if _on_boundary(d, half)] + [door]))
    return rooms, walls, doors


# -- furniture ------------------------------------------------------------------------------


def _rect_distance(a: Rect, b: Rect) -> float:
    dx = max(a[0] - b[2], b[0] - a[2], 0.0)
    dy = max(a[1] - b[3], b[1] - a[3], 0.0)
    return math.hypot(dx, dy)


def _random_piece(rng: np.random.Generator, room: Rect, gap: float) -> Rect | None:
    """A shelf flush against one wall of ``room`` or a table ``gap`` away from all its walls."""
    x0, y0, x1, y1 = room
    if rng.random() < 0.5:  # shelf: long side along the wall
        long, short = float(rng.uniform(1.0, 2.0)), float(rng.uniform(0.4, 0.6))
        side = int(rng.integers(4))  # bottom, top, left, right
        w, h = (long, short) if side < 2 else (short, long)
        lo_x, hi_x = (x0, x1 - w) if side < 2 else ((x0, x0) if side == 2 else (x1 - w, x1 - w))
        lo_y, hi_y = (y0, y1 - h) if side >= 2 else ((y0, y0) if side == 0 else (y1 - h, y1 - h))
    else:  # table
        w, h = (float(v) for v in rng.uniform(0.6, 2.0, size=2))
        lo_x, hi_x = x0 + gap, x1 - gap - w
        lo_y, hi_y = y0 + gap, y1 - gap - h
    if hi_x < lo_x or hi_y < lo_y:
        return None
    x, y = float(rng.uniform(lo_x, hi_x)), float(rng.uniform(lo_y, hi_y))
    w, h = round(w, 2), round(h, 2)
    # rounding to the centimetre must not push a piece through its room's wall
    x = min(max(round(x, 2), x0), round(x1 - w, 2))
    y = min(max(round(y, 2), y0), round(y1 - h, 2))
    return (x, y, round(x + w, 2), round(y + h, 2))


def _room_passable(room: Rect, pieces: list[Rect], doors: list[Door], inflation: float) -> bool:
    """Whether the room, inflated by ``inflation``, keeps its doors and most floor connected.

    The room is rasterised as a closed box; each door is represented by the point in front
    of its middle just beyond the inflated wall. All those points must be free and in one
    4-connected component (8-connected moves without corner cutting reach the same cells),
    which must also hold 90 % of the room's free cells, so no large part is cut off.
    """
    x0, y0, x1, y1 = room
    xs = np.arange(x0 + RESOLUTION / 2, x1, RESOLUTION)
    ys = np.arange(y0 + RESOLUTION / 2, y1, RESOLUTION)
    px, py = np.meshgrid(xs, ys)
    blocked = np.minimum(np.minimum(px - x0, x1 - px), np.minimum(py - y0, y1 - py)) <= inflation
    for a0, b0, a1, b1 in pieces:
        dx = np.maximum(np.maximum(a0 - px, px - a1), 0.0)
        dy = np.maximum(np.maximum(b0 - py, py - b1), 0.0)
        blocked |= np.hypot(dx, dy) <= inflation
    labels, count = ndimage.label(~blocked)
    if count == 0:
        return False
    sizes = np.bincount(labels.ravel())[1:]
    depth = inflation + RESOLUTION
    marks = set()
    for d in doors:
        middle = (d.lo + d.hi) / 2
        side = 1.0 if d.at < (x0 if d.vertical else y0) else -1.0  # +1: wall left of or below
        inside = d.at + side * (WALL / 2 + depth)
        x, y = (inside, middle) if d.vertical else (middle, inside)
        col = min(int((x - x0) / RESOLUTION), len(xs) - 1)
        row = min(int((y - y0) / RESOLUTION), len(ys) - 1)
        marks.add(int(labels[row, col]))
    if not marks:  # a floor that is one room has no doors
        marks = {int(np.argmax(sizes)) + 1}
    if len(marks) > 1 or 0 in marks:
        return False
    return bool(sizes[marks.pop() - 1] >= 0.9 * sizes.sum())


def _furnish(
    rng: np.random.Generator, room: Rect, doors: list[Door], most: int, inflation: float
) -> list[Rect]:
    """Up to ``most`` pieces in ``room``: off every door zone, apart, room still passable."""
    gap = 2 * inflation + 0.2  # the robot passes between two pieces, or a table and a wall
    zones = [d.zone(max(DOOR_ZONE, inflation + 0.5)) for d in doors]
    pieces: list[Rect] = []
    for _ in range(int(rng.integers(0, most + 1))):
        for _ in range(PIECE_TRIES):
            cand = _random_piece(rng, room, gap)
            if cand is None:
                continue
            if any(_rect_distance(cand, z) == 0.0 for z in zones):
                continue
            if any(_rect_distance(cand, p) < gap for p in pieces):
                continue
            if _room_passable(room, pieces + [cand], doors, inflation):
                pieces.append(cand)
                break
    return pieces


# -- public ---------------------------------------------------------------------------------


def check_floor_arguments(
    seed: int,
    size: tuple[float, float],
    robot_radius: float,
    pairs: int,
    furniture: int,
    min_distance: float,
) -> tuple[float, float]:
    """Check the arguments of a random floor before anything is built; ``(width, height)``.

    Examples
    --------
    >>> check_floor_arguments(0, (20, 20), 0.25, 2, 3, 4.0)
    (20.0, 20.0)
    >>> check_floor_arguments(-1, (20, 20), 0.25, 2, 3, 4.0)
    Traceback (most recent call last):
    ...
    iapf.errors.ParameterError: seed must be an integer >= 0, got -1
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError(f"seed must be an integer >= 0, got {seed!r}")
    try:
        w, h = (float(v) for v in size)
    except (TypeError, ValueError):
        raise ParameterError(f"size must be (width, height), got {size!r}") from None
    if not (math.isfinite(w) and math.isfinite(h) and w > 0 and h > 0):
        raise ParameterError(f"size must be two finite numbers > 0, got {tuple(size)!r}")
    if isinstance(robot_radius, bool) or not (
        isinstance(robot_radius, int | float) and math.isfinite(robot_radius)
    ):
        raise ParameterError(f"robot_radius must be a finite number, got {robot_radius!r}")
    if robot_radius < 0:
        raise ParameterError(f"robot_radius must be >= 0, got {robot_radius}")
    try:  # the robot's own range, checked now (not when the floor is built, in a worker)
        Robot(radius=float(robot_radius))
    except ParameterError as exc:
        raise ParameterError(f"robot_{exc}") from None
    for name, value in (("pairs", pairs), ("furniture", furniture)):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(f"{name} must be an integer, got {value!r}")
    if pairs < 1:
        raise ParameterError(f"pairs must be >= 1, got {pairs}")
    if furniture < 0:
        raise ParameterError(f"furniture must be >= 0, got {furniture}")
    # the work of a floor grows with its area times its furniture; both are bounded
    limited: tuple[tuple[str, float, float], ...] = (
        ("pairs", pairs, MAX_PAIRS),
        ("furniture", furniture, MAX_FURNITURE),
        ("size", max(w, h), MAX_FLOOR_SIDE),
    )
    for key, amount, most in limited:
        if amount > most:
            shown = str(amount) if isinstance(amount, int) else f"{amount:g}"
            raise ParameterError(f"{key} is at most {most:g}, got {shown}")
    if isinstance(min_distance, bool) or not (
        isinstance(min_distance, int | float) and math.isfinite(min_distance)
    ):
        raise ParameterError(f"min_distance must be a finite number, got {min_distance!r}")
    if min_distance < 0:
        raise ParameterError(f"min_distance must be >= 0, got {min_distance}")
    return (w, h)


def _door_width(robot_radius: float) -> tuple[float, float]:
    """1.0-1.4 m, widened for robots above 0.25 m so they keep the same margin."""
    low = max(1.0, 2 * robot_radius + 0.5)
    return (low, low + 0.4)


def _build(
    rng: np.random.Generator, size: tuple[float, float], robot_radius: float, furniture: int
) -> FloorPlan:
    rooms, walls, doors = _partition(rng, size, _door_width(robot_radius))
    inflation = robot_radius + 0.05
    pieces = [p for box, around in rooms for p in _furnish(rng, box, around, furniture, inflation)]
    return FloorPlan(
        size=size,
        rooms=tuple(box for box, _ in rooms),
        walls=tuple(walls),
        doors=tuple(doors),
        furniture=tuple(pieces),
    )


def floor_plan(
    seed: int,
    *,
    size: tuple[float, float] = (20.0, 20.0),
    robot_radius: float = 0.25,
    furniture: int = 3,
) -> FloorPlan:
    """The random floor of ``seed``: the same one :func:`random_floor` builds its pairs on.

    Parameters
    ----------
    seed : int
        Seed of ``numpy.random.default_rng``; >= 0.
    size : (float, float)
        Width and height of the floor, metres.
    robot_radius : float
        Metres; doors are widened and furniture spaced for it.
    furniture : int
        Most pieces of furniture per room (each room gets 0 to this many).

    Examples
    --------
    >>> plan = floor_plan(3)
    >>> len(plan.walls) == 2 * len(plan.doors) == 2 * (len(plan.rooms) - 1)
    True
    >>> all(1.0 <= round(d.width, 2) <= 1.4 for d in plan.doors)
    True
    >>> floor_plan(3) == plan
    True
    """
    w, h = check_floor_arguments(seed, size, robot_radius, 1, furniture, 0.0)
    return _build(np.random.default_rng(seed), (w, h), float(robot_radius), furniture)


def _cell(grid: OccupancyGrid, xy: tuple[float, float]) -> tuple[int, int]:
    r, c = grid.xy_to_rc(np.array(xy, dtype=np.float64)).tolist()
    return (int(r), int(c))


def _free_point(
    rng: np.random.Generator,
    plan: FloorPlan,
    world: ShapeWorld,
    grid: OccupancyGrid,
    clearance: float,
) -> tuple[tuple[float, float], int] | None:
    """A point of some room at least ``clearance`` from every obstacle on a free cell."""
    for _ in range(POINT_TRIES):
        x, y = (round(float(v), 2) for v in rng.uniform((0.0, 0.0), plan.size))
        xy = (x, y)
        room = plan.room_of(xy)
        if room is None or world.clearance(np.array(xy)) < clearance:
            continue
        if not grid.occupied[_cell(grid, xy)]:
            return xy, room
    return None


def _find_pair(
    rng: np.random.Generator,
    plan: FloorPlan,
    world: ShapeWorld,
    grid: OccupancyGrid,
    clearance: float,
    min_distance: float,
) -> tuple[tuple[float, float], tuple[float, float]] | None:
    """A start and a goal, ``min_distance`` apart and joined by an A* path on ``grid``.

    The first half of the tries also asks for two different rooms. None when no pair is
    found, or at once when ``POINT_TRIES`` random points miss the free floor: it is too small.
    """
    for attempt in range(PAIR_TRIES):
        start, goal = (_free_point(rng, plan, world, grid, clearance) for _ in range(2))
        if start is None or goal is None:
            return None
        if math.dist(start[0], goal[0]) < min_distance:
            continue
        if start[1] == goal[1] and len(plan.rooms) > 1 and attempt < PAIR_TRIES // 2:
            continue
        if astar(grid.occupied, _cell(grid, start[0]), _cell(grid, goal[0]), heuristic="octile"):
            return start[0], goal[0]
    return None


def random_floor(
    seed: int,
    *,
    size: tuple[float, float] = (20.0, 20.0),
    robot_radius: float = 0.25,
    pairs: int = 1,
    furniture: int = 3,
    min_distance: float = 5.0,
) -> list[Scenario]:
    """Planning problems on a seeded random indoor floor.

    The floor is :func:`floor_plan` of the same arguments: rooms 4 to 9 m on a side
    (unless the floor is smaller), separated by 0.2 m walls each with one door 1.0 to 1.4 m
    wide, and 0 to ``furniture`` pieces per room (shelves and tables, 0.4 to 2.0 m a side)
    kept 0.8 m clear of every door on both sides. Each start and goal lies in a room, at
    least ``robot_radius + 0.35`` m from every obstacle; the two are at least
    ``min_distance`` apart, in different rooms when such a pair is found early enough, and
    joined by an A* path on the floor rasterised at 0.1 m and inflated by
    ``robot_radius + 0.05`` m.

    Parameters
    ----------
    seed : int
        Seed of ``numpy.random.default_rng``; >= 0. One seed, one floor, one set of pairs;
        the floor does not depend on ``pairs``, and the first pairs do not either.
    size : (float, float)
        Width and height of the floor, metres.
    robot_radius : float
        Metres, >= 0. Doors are 1.0-1.4 m up to 0.25 m and widen beyond.
    pairs : int
        Number of start/goal pairs, >= 1; all share one world.
    furniture : int
        Most pieces of furniture per room, >= 0.
    min_distance : float
        Least straight-line distance from a start to its goal, metres.

    Returns
    -------
    list of Scenario
        Named ``floor-<seed>-<k>`` for ``k = 0 .. pairs - 1``, robot
        ``Robot(radius=robot_radius, step=0.3)``.

    Raises
    ------
    ParameterError
        An argument is out of range.
    ScenarioError
        No valid pair was found within a bounded number of tries (a floor too small for
        ``min_distance``, or a robot too large for it).

    Examples
    --------
    >>> scenarios = random_floor(7, pairs=2)
    >>> [s.name for s in scenarios]
    ['floor-7-0', 'floor-7-1']
    >>> s = scenarios[0]
    >>> s.world is scenarios[1].world, s.robot
    (True, Robot(radius=0.25, step=0.3))
    >>> s.world.clearance(np.array(s.start)) >= 0.6, math.dist(s.start, s.goal) >= 5.0
    (True, True)
    >>> random_floor(7)[0].start == s.start
    True
    """
    w, h = check_floor_arguments(seed, size, robot_radius, pairs, furniture, min_distance)
    radius = float(robot_radius)
    rng = np.random.default_rng(seed)
    plan = _build(rng, (w, h), radius, furniture)
    world = plan.world()
    grid = world.occupancy(RESOLUTION, radius + 0.05)
    robot = Robot(radius=radius, step=0.3)
    out = []
    for k in range(pairs):
        pair = _find_pair(rng, plan, world, grid, radius + 0.35, float(min_distance))
        if pair is None:
            raise ScenarioError(
                f"no start/goal pair {k} found on floor seed {seed} in {PAIR_TRIES} tries: "
                f"points must be {radius + 0.35:g} m from obstacles, {min_distance:g} m apart "
                f"and joined by a path; try another seed, a larger size than {(w, h)} "
                f"or a smaller robot_radius than {radius:g}"
            )
        description = (
            f"Random floor (seed {seed}, {w:g} x {h:g} m): {len(plan.rooms)} rooms, "
            f"{len(plan.furniture)} pieces of furniture; pair {k}."
        )
        out.append(
            Scenario(
                f"floor-{seed}-{k}", world, pair[0], pair[1], robot=robot, description=description
            )
        )
    return out
