"""Tests of the world geometry: iapf.world.geometry kernels, ShapeWorld, GridWorld, dilate, xy/rc.

Small maps are ASCII art (``#`` blocked, ``.`` free; row 0 on top, y up). Grid distances
are checked against a brute-force computation over every blocked square.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import iapf
from iapf.errors import ScenarioError
from iapf.world.geometry import closest_on_segments, crossings, polygon_is_simple, segments_distance
from iapf.world.grid import OccupancyGrid, rc_to_xy, xy_to_rc
from iapf.world.gridworld import GridWorld, dilate
from iapf.world.shapes import ShapeWorld


def grid(art: str) -> np.ndarray:
    rows = [ln.strip() for ln in art.strip().splitlines()]
    return np.array([[ch == "#" for ch in r] for r in rows], dtype=bool)


def show(occ: np.ndarray) -> str:
    return "\n".join("".join("#" if b else "." for b in row) for row in occ)


def dedent(art: str) -> str:
    return "\n".join(ln.strip() for ln in art.strip().splitlines())


def pt(x: float, y: float) -> np.ndarray:
    return np.array([x, y], dtype=np.float64)


def arr(*rows) -> np.ndarray:
    return np.array(rows, dtype=np.float64)


# --------------------------------------------------------------------------------------
# geometry kernels


def test_closest_on_segments() -> None:
    a = arr([0, 0], [0, 0], [2, 2], [1, 1])
    b = arr([4, 0], [4, 0], [2, 5], [1, 1])  # the last one is a single point
    q, d = closest_on_segments(pt(1, 3), a, b)
    # (1, 3) projects inside the first two segments at (1, 0): distance 3;
    # onto x = 2, y in [2, 5] at (2, 3): distance 1; onto the point (1, 1): distance 2
    assert q.tolist() == [[1, 0], [1, 0], [2, 3], [1, 1]]
    assert d.tolist() == [3.0, 3.0, 1.0, 2.0]
    # beyond an end the closest point is the end: (7, 4) -> (4, 0), distance 5
    q, d = closest_on_segments(pt(7, 4), arr([0, 0]), arr([4, 0]))
    assert q.tolist() == [[4.0, 0.0]] and d.tolist() == [5.0]
    # one point per segment, (N, 2) against (N, 2)
    q, d = closest_on_segments(arr([1, 1], [-3, 0]), arr([0, 0], [0, 0]), arr([2, 0], [0, 2]))
    assert q.tolist() == [[1, 0], [0, 0]] and d.tolist() == [1.0, 3.0]


def test_segments_distance() -> None:
    a = arr([-1, 0], [0, 2], [3, -1], [1, 0], [0, 1], [-2, 3])
    b = arr([1, 0], [4, 2], [3, 1], [4, 4], [0, 5], [-2, 5])
    d = segments_distance(pt(0, -1), pt(0, 1), a, b)
    # against the vertical segment x = 0, y in [-1, 1]:
    # crossing -> 0; (0, 2)-(4, 2) starts 1 above the top end -> 1; parallel x = 3 -> 3;
    # (1, 0)-(4, 4) starts at distance 1 -> 1; collinear (0, 1)-(0, 5) touches -> 0;
    # parallel x = -2, y in [3, 5]: from (0, 1) to (-2, 3) -> 2 sqrt(2)
    np.testing.assert_allclose(d, [0, 1, 3, 1, 0, 2 * math.sqrt(2)], rtol=1e-15, atol=0)
    assert d[0] == 0.0 and d[4] == 0.0


def test_crossings_even_odd() -> None:
    sq = arr([0, 0], [2, 0], [2, 2], [0, 2])
    a, b = sq, np.roll(sq, -1, axis=0)
    assert crossings(pt(1, 1), a, b).sum() == 1  # inside
    assert crossings(pt(3, 1), a, b).sum() == 0  # right of it
    assert crossings(pt(-1, 1), a, b).sum() == 2  # left: the ray crosses twice
    assert crossings(pt(1, 3), a, b).sum() == 0  # above


def test_polygon_is_simple() -> None:
    assert polygon_is_simple(arr([0, 0], [1, 0], [0, 1]))
    assert polygon_is_simple(arr([0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]))
    assert not polygon_is_simple(arr([0, 0], [1, 1], [1, 0], [0, 1]))  # bow-tie
    # figure eight: two triangles meeting at the vertex (1, 1)
    assert not polygon_is_simple(arr([0, 0], [2, 0], [1, 1], [2, 2], [0, 2], [1, 1]))


# --------------------------------------------------------------------------------------
# ShapeWorld: distances


#  y
#  8 +--------------------+
#    |          U: 6..9 x 4..7, notch 7..8 x 5..7
#    |  /\      # . #     |
#    | /__\     #####     |    triangle (1,5) (3,5) (2,7)
#    |                    |
#    |      [rect]        |    rect 4..6 x 1..3
#  0 +--------------------+ x = 10
def indoor() -> ShapeWorld:
    return ShapeWorld(
        (10.0, 8.0),
        rectangles=[(4.0, 1.0, 6.0, 3.0)],
        polygons=[
            [(1, 5), (3, 5), (2, 7)],
            [(6, 4), (9, 4), (9, 7), (8, 7), (8, 5), (7, 5), (7, 7), (6, 7)],
        ],
    )


def test_obstacle_ids_and_outlines() -> None:
    w = indoor()
    # rectangle 0, triangle 1, U 2, then the walls: left 3, right 4, bottom 5, top 6
    assert w.obstacle_count == 7
    assert w.user_obstacle_count == 3
    assert w.bounds == (0.0, 0.0, 10.0, 8.0)
    out = w.outlines()
    assert out[0].tolist() == [[4, 1], [6, 1], [6, 3], [4, 3]]
    assert out[1].tolist() == [[1, 5], [3, 5], [2, 7]]
    assert len(out[2]) == 8
    assert out[3].tolist() == [[-1, -1], [0, -1], [0, 9], [-1, 9]]  # 1 m thick, left


@pytest.mark.parametrize(
    ("xy", "distances", "point_of"),
    [
        # (2, 2): rect 2 (to its left edge x = 4), triangle 3 (to its base y = 5),
        # U sqrt(4^2 + 2^2) = 4.4721... (to (6, 4)), walls: left 2, right 8, bottom 2, top 6
        ((2.0, 2.0), [2, 3, math.sqrt(20), 2, 8, 2, 6], {0: (4, 2), 1: (2, 5), 2: (6, 4)}),
        # inside the rectangle: 0 and the point itself
        ((5.0, 2.0), [0, math.sqrt(13), math.sqrt(5), 5, 5, 2, 6], {0: (5, 2)}),
        # inside the triangle
        ((2.0, 6.0), [math.sqrt(13), 0, 4, 2, 8, 6, 2], {1: (2, 6)}),
        # in the notch of the U: 0.4 from its inner wall x = 7
        ((7.4, 6.0), [math.hypot(1.4, 3), math.hypot(4.4, 1), 0.4, 7.4, 2.6, 6, 2], {2: (7, 6)}),
        # left of the triangle: its nearest point is the vertex (1, 5): sqrt(0.7^2 + 1^2)
        ((0.3, 4.0), [math.hypot(3.7, 1), math.hypot(0.7, 1), 5.7, 0.3, 9.7, 4, 4], {1: (1, 5)}),
    ],
)
def test_nearest_exact(xy, distances, point_of) -> None:
    near = indoor().nearest(pt(*xy))
    assert near.ids.tolist() == list(range(7))
    np.testing.assert_allclose(near.distance, distances, rtol=1e-12, atol=1e-12)
    for i, p in point_of.items():
        np.testing.assert_allclose(near.points[i], p, rtol=0, atol=1e-12)
    # the reported distance is the distance to the reported point
    np.testing.assert_allclose(
        np.hypot(*(near.points - pt(*xy)).T), near.distance, rtol=1e-12, atol=1e-12
    )


def test_nearest_with_reach() -> None:
    near = indoor().nearest(pt(2.0, 2.0), reach=2.5)
    # rect (2), left wall (2) and bottom wall (2) are within 2.5; the triangle (3) is not
    assert near.ids.tolist() == [0, 3, 5]
    assert near.distance.tolist() == [2.0, 2.0, 2.0]
    assert near.points.tolist() == [[4.0, 2.0], [0.0, 2.0], [2.0, 0.0]]
    empty = indoor().nearest(pt(2.0, 2.0), reach=1.0)
    assert empty.ids.shape == (0,) and empty.points.shape == (0, 2)


def test_border_walls() -> None:
    w = ShapeWorld((5.0, 4.0))
    assert w.obstacle_count == 4 and w.user_obstacle_count == 0
    assert w.clearance(pt(0.3, 2.0)) == pytest.approx(0.3)  # left wall
    assert w.clearance(pt(4.9, 2.0)) == pytest.approx(0.1)  # right wall
    assert w.clearance(pt(2.5, 3.75)) == 0.25  # top wall
    assert w.clearance(pt(0.2, 0.1)) == pytest.approx(0.1)  # the corner: bottom is closer
    assert w.clearance(pt(2.5, 2.0)) == 2.0  # the centre: the floor is 4 high
    assert w.clearance(pt(0.0, 2.0)) == 0.0  # on the edge
    assert w.clearance(pt(-0.5, 2.0)) == 0.0  # inside the wall
    near = w.nearest(pt(1.0, 0.5))
    assert near.distance.tolist() == [1.0, 4.0, 0.5, 3.5]
    assert near.points.tolist() == [[0.0, 0.5], [5.0, 0.5], [1.0, 0.0], [1.0, 4.0]]


def test_segment_clearance() -> None:
    w = ShapeWorld((10.0, 10.0), rectangles=[(4.0, 1.0, 6.0, 3.0)])
    # straight through the rectangle
    assert w.segment_clearance(pt(3, 2), pt(7, 2)) == 0.0
    # parallel, 1.5 above its top edge y = 3 (walls: 2 left/right, 4.5 bottom, 5.5 top)
    assert w.segment_clearance(pt(2, 4.5), pt(8, 4.5)) == 1.5
    # parallel, 0.5 below it (the bottom wall is 0.5 away too)
    assert w.segment_clearance(pt(3, 0.5), pt(7, 0.5)) == 0.5
    # through the corner (6, 3) exactly
    assert w.segment_clearance(pt(5, 4), pt(7, 2)) == 0.0
    # along the diagonal, through two opposite corners and the inside
    assert w.segment_clearance(pt(3, 0), pt(7, 4)) == 0.0
    # past the corner (6, 3) on the line x + y = 9.5: 0.5 / sqrt(2) = sqrt(2) / 4
    assert w.segment_clearance(pt(5, 4.5), pt(8, 1.5)) == pytest.approx(math.sqrt(2) / 4)
    # wholly inside the rectangle
    assert w.segment_clearance(pt(4.5, 1.5), pt(5.5, 2.5)) == 0.0
    # along the left wall, 0.5 from it
    assert w.segment_clearance(pt(0.5, 5), pt(0.5, 9)) == 0.5
    # a single point
    assert w.segment_clearance(pt(5, 5), pt(5, 5)) == 2.0


def test_segment_clearance_polygon() -> None:
    w = indoor()
    # into the notch of the U from above: touches nothing until y = 5 (the notch floor)
    assert w.segment_clearance(pt(7.5, 7.9), pt(7.5, 5.5)) == pytest.approx(0.1)  # top wall
    assert w.segment_clearance(pt(7.5, 7.5), pt(7.5, 5.2)) == pytest.approx(0.2)  # notch floor
    assert w.segment_clearance(pt(7.5, 7.5), pt(7.5, 4.5)) == 0.0
    # across the triangle's apex region, above it
    assert w.segment_clearance(pt(1.0, 7.5), pt(3.0, 7.5)) == pytest.approx(0.5)


# --------------------------------------------------------------------------------------
# ShapeWorld: occupancy


def test_occupancy_indoor() -> None:
    occ = indoor().occupancy(1.0, 0.0)
    assert occ.shape == (8, 10) and occ.resolution == 1.0 and occ.origin == (0.0, 0.0)
    # cell centres at x = 0.5, 1.5, ...; row 0 is y = 7.5
    assert show(occ.occupied) == dedent(
        """
        ..........
        ......#.#.
        .##...#.#.
        ......###.
        ..........
        ....##....
        ....##....
        ..........
        """
    )


def test_occupancy_inflation_and_border() -> None:
    w = ShapeWorld((5.0, 4.0), rectangles=[(2.0, 1.0, 3.0, 2.0)])
    # no centre is within 0.49 of anything but the rectangle's own cell (2.5, 1.5)
    assert show(w.occupancy(1.0, 0.49).occupied) == dedent(
        """
        .....
        .....
        ..#..
        .....
        """
    )
    # at 0.5 the four side neighbours are in (0.5 away; the diagonal ones are 0.707),
    # and so is every border cell (its centre is 0.5 from the wall)
    assert show(w.occupancy(1.0, 0.5).occupied) == dedent(
        """
        #####
        #.#.#
        #####
        #####
        """
    )


def test_occupancy_of_a_floor_that_is_not_a_whole_number_of_cells() -> None:
    # 2.5 x 1.2 at 1 m: 2 rows x 3 cols; the centres (2.5, *) lie on the right wall and
    # (*, 1.5) inside the top wall, so they are blocked
    occ = ShapeWorld((2.5, 1.2)).occupancy(1.0, 0.0)
    assert show(occ.occupied) == dedent(
        """
        ###
        ..#
        """
    )


def test_occupancy_half_metre() -> None:
    w = ShapeWorld((3.0, 2.0), polygons=[[(0.5, 0.5), (2.0, 0.5), (0.5, 1.5)]])
    # centres at 0.25, 0.75, ...; the triangle's hypotenuse is x + 1.5 y = 2.75
    assert show(w.occupancy(0.5, 0.0).occupied) == dedent(
        """
        ......
        .#....
        .##...
        ......
        """
    )


# --------------------------------------------------------------------------------------
# ShapeWorld: validation


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"size": (0.0, 5.0)}, r"size must be two numbers > 0, got \[0.0, 5.0\]"),
        ({"size": (5.0, -1.0)}, r"size must be two numbers > 0"),
        ({"size": (5.0, math.nan)}, r"size must be two numbers > 0"),
        ({"size": (5.0,)}, r"size must be \[width, height\]"),
        ({"size": (5.0, 5.0, 5.0)}, r"size must be \[width, height\]"),
        ({"rectangles": [(1, 1, 2, 2), (3, 1, 2, 2)]}, r"rectangle 1 must have xmax > xmin"),
        ({"rectangles": [(1, 2, 2, 2)]}, r"rectangle 0 must have xmax > xmin and ymax > ymin"),
        ({"rectangles": [(1, 1, 2)]}, r"rectangle 0 must be 4 finite numbers"),
        ({"rectangles": [(1, 1, 2, math.inf)]}, r"rectangle 0 must be 4 finite numbers"),
        ({"polygons": [[(0, 0), (3, 0), (3, 3), (1, -1)]]}, r"polygon 0 is not simple"),
        ({"polygons": [[(0, 0), (1, 0)]]}, r"polygon 0 must have at least 3 \[x, y\] points"),
        ({"polygons": [[(0, 0), (1, 0), (2, 0)]]}, r"polygon 0 has zero area"),
        ({"polygons": [[(0, 0), (1, 0), (1, math.nan)]]}, r"polygon 0 has a non-finite"),
        ({"polygons": [["ab"]]}, r"polygon 0 must be a list of \[x, y\] points"),
    ],
)
def test_shapeworld_validation(kwargs, match) -> None:
    kwargs = {"size": (5.0, 5.0), **kwargs}
    with pytest.raises(ScenarioError, match=match):
        ShapeWorld(**kwargs)


# --------------------------------------------------------------------------------------
# GridWorld: hand-computed


def test_gridworld_hand_computed() -> None:
    occ = grid(
        """
        .....
        .....
        ..#..
        .....
        .....
        """
    )
    w = GridWorld(OccupancyGrid(occ, 1.0))
    # the blocked square is [2, 3] x [2, 3]; the map's edge is a wall
    assert w.obstacle_count == 2  # the edge, the square
    assert w.clearance(pt(1.5, 2.5)) == 0.5  # 0.5 left of the square, 1.5 from the edge
    assert w.clearance(pt(0.5, 2.5)) == 0.5  # 0.5 from the edge
    assert w.clearance(pt(1.2, 1.2)) == pytest.approx(math.hypot(0.8, 0.8))  # square corner
    assert w.clearance(pt(2.5, 2.5)) == 0.0  # inside the square
    near = w.nearest(pt(1.2, 1.2), reach=1.19)
    assert near.distance.tolist() == pytest.approx([math.hypot(0.8, 0.8)])
    assert near.points.tolist() == [[2.0, 2.0]]
    # segments
    assert w.segment_clearance(pt(1.5, 2.5), pt(3.5, 2.5)) == 0.0  # through the square
    assert w.segment_clearance(pt(1.5, 3.5), pt(3.5, 3.5)) == 0.5  # above it
    # on the line x + y = 3.6, past the corner (2, 2): (4 - 3.6) / sqrt(2) = 0.2 sqrt(2)
    # (the ends are 0.6 from the map's edge)
    assert w.segment_clearance(pt(0.6, 3.0), pt(3.0, 0.6)) == pytest.approx(0.2 * math.sqrt(2))


def test_gridworld_components() -> None:
    occ = grid(
        """
        .......
        .#.....
        ..#.#..
        ....#..
        ......#
        """
    )
    # (1,1)-(2,2) touch diagonally: one region; (2,4)-(3,4) another; (4,6) is part of the
    # map's edge, which is the third
    w = GridWorld(OccupancyGrid(occ, 1.0))
    assert w.obstacle_count == 3
    near = w.nearest(pt(3.5, 2.5), reach=10.0)
    assert len(near.ids) == 3 and len(set(near.ids.tolist())) == 3


def test_gridworld_resolution_and_origin() -> None:
    occ = grid(
        """
        ....
        .#..
        ....
        """
    )
    # res 0.5, origin (-1, 2): the map spans x in [-1, 1], y in [2, 3.5];
    # cell (1, 1) is the square x in [-0.5, 0], y in [2.5, 3]
    w = GridWorld(OccupancyGrid(occ, 0.5, origin=(-1.0, 2.0)))
    assert w.bounds == (-1.0, 2.0, 1.0, 3.5)
    assert w.clearance(pt(0.4, 2.75)) == pytest.approx(0.4)  # right of the square
    assert w.clearance(pt(0.9, 2.75)) == pytest.approx(0.1)  # the right edge of the map
    assert w.clearance(pt(-0.25, 2.75)) == 0.0


def test_gridworld_occupancy_is_dilate() -> None:
    occ = grid(
        """
        ......
        ..#...
        ......
        ......
        """
    )
    g = OccupancyGrid(occ, 0.5)
    w = GridWorld(g)
    np.testing.assert_array_equal(w.occupancy(0.5, 0.3).occupied, dilate(g, 0.3).occupied)
    with pytest.raises(ValueError, match=r"rasterises only at its own resolution 0.5, got 1.0"):
        w.occupancy(1.0, 0.0)


# --------------------------------------------------------------------------------------
# dilate


def test_dilate_ascii() -> None:
    g = OccupancyGrid(
        grid(
            """
            .......
            .......
            ...#...
            .......
            .......
            """
        ),
        1.0,
    )
    assert dilate(g, 0.0) is g
    assert dilate(g, -1.0) is g
    assert show(dilate(g, 0.49).occupied) == show(g.occupied)
    # 0.5: the side neighbours (0.5 away) and the border (0.5 from the edge)
    assert show(dilate(g, 0.5).occupied) == dedent(
        """
        #######
        #..#..#
        #.###.#
        #..#..#
        #######
        """
    )
    # 0.75: also the diagonal neighbours (sqrt(0.5) = 0.707 away), not those 1.5 away
    assert show(dilate(g, 0.75).occupied) == dedent(
        """
        #######
        #.###.#
        #.###.#
        #.###.#
        #######
        """
    )
    out = dilate(OccupancyGrid(g.occupied, 2.0, origin=(3.0, -1.0)), 1.0)
    assert out.resolution == 2.0 and out.origin == (3.0, -1.0)


def _dilate_by_footprint(g: OccupancyGrid, inflation: float) -> np.ndarray:
    """The definition, the slow way: a binary dilation by every offset within reach (as the
    count of blocked cells at those offsets, a convolution: by FFT, for the structures of up
    to 83 x 83 offsets that a direct dilation took seconds over)."""
    from scipy import signal

    k = int(np.ceil(inflation / g.resolution + 0.5))
    off = np.arange(-k, k + 1)
    di, dj = np.meshgrid(off, off, indexing="ij")
    gap = np.hypot(np.maximum(np.abs(di) - 0.5, 0), np.maximum(np.abs(dj) - 0.5, 0))
    padded = np.pad(g.occupied, k, constant_values=True).astype(float)
    reach = (gap * g.resolution <= inflation).astype(float)  # symmetric: no flip needed
    blocked_in_reach = signal.fftconvolve(padded, reach, mode="same")
    return (blocked_in_reach > 0.5)[k:-k, k:-k]


def test_dilate_equals_the_dilation_by_the_disc_of_squares() -> None:
    rng = np.random.default_rng(7)
    for _ in range(300):
        occ = rng.random((int(rng.integers(1, 40)), int(rng.integers(1, 40)))) < rng.random() * 0.3
        res = float(rng.choice([0.05, 0.1, 0.3, 1.0]))
        inflation = float(rng.choice([0.15, 0.25, 0.3, 0.45, 0.5, 1.0, 2.0]))
        inflation *= 1.0 if rng.random() < 0.7 else float(rng.random())
        g = OccupancyGrid(occ, res)
        np.testing.assert_array_equal(
            dilate(g, inflation).occupied, _dilate_by_footprint(g, inflation)
        )


# --------------------------------------------------------------------------------------
# brute-force references on random grids


def _boxes(g: OccupancyGrid) -> tuple[np.ndarray, np.ndarray]:
    """Squares ``(K, 4)`` ``xmin, ymin, xmax, ymax`` of every blocked cell of the grid padded
    by one blocked ring (outside the grid is blocked), and each square's region label."""
    padded = np.pad(g.occupied, 1, constant_values=True)
    labels = _label8(padded)
    rr, cc = np.nonzero(padded)
    h = g.shape[0]
    res = g.resolution
    x0, y0 = g.origin
    xmin = x0 + (cc - 1) * res
    ymin = y0 + (h - rr) * res
    boxes = np.stack([xmin, ymin, xmin + res, ymin + res], axis=1)
    return boxes, labels[rr, cc]


def _label8(occ: np.ndarray) -> np.ndarray:
    """8-connected labels of the True cells (breadth-first search; 0 = free)."""
    labels = np.zeros(occ.shape, dtype=np.int64)
    n = 0
    for start in zip(*np.nonzero(occ), strict=True):
        if labels[start]:
            continue
        n += 1
        labels[start] = n
        todo = deque([start])
        while todo:
            r, c = todo.popleft()
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    q = (r + dr, c + dc)
                    if (
                        0 <= q[0] < occ.shape[0]
                        and 0 <= q[1] < occ.shape[1]
                        and occ[q]
                        and not labels[q]
                    ):
                        labels[q] = n
                        todo.append(q)
    return labels


def _point_box(p: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """Distance from points ``(..., 2)`` to each box, shape ``(..., K)``."""
    x, y = p[..., 0:1], p[..., 1:2]
    dx = np.maximum(np.maximum(boxes[:, 0] - x, x - boxes[:, 2]), 0.0)
    dy = np.maximum(np.maximum(boxes[:, 1] - y, y - boxes[:, 3]), 0.0)
    return np.hypot(dx, dy)


def _segment_box(a: np.ndarray, b: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """Distance from segment a-b to each box: t -> dist(a + t (b - a), box) is convex, so a
    ternary search on [0, 1], run for all boxes at once, finds its minimum."""

    def f(t: np.ndarray) -> np.ndarray:  # distance of the point at t[k] to box k
        p = a + t[:, None] * (b - a)
        dx = np.maximum(np.maximum(boxes[:, 0] - p[:, 0], p[:, 0] - boxes[:, 2]), 0.0)
        dy = np.maximum(np.maximum(boxes[:, 1] - p[:, 1], p[:, 1] - boxes[:, 3]), 0.0)
        return np.hypot(dx, dy)

    lo = np.zeros(len(boxes))
    hi = np.ones(len(boxes))
    for _ in range(120):
        m1 = lo + (hi - lo) / 3
        m2 = hi - (hi - lo) / 3
        left = f(m1) < f(m2)
        hi = np.where(left, m2, hi)
        lo = np.where(left, lo, m1)
    return np.minimum(f(0.5 * (lo + hi)), np.minimum(f(np.zeros_like(lo)), f(np.ones_like(lo))))


@st.composite
def grid_worlds(draw):
    rows = draw(st.integers(1, 10))
    cols = draw(st.integers(1, 10))
    density = draw(st.floats(0.0, 0.5))
    seed = draw(st.integers(0, 2**32 - 1))
    res = draw(st.sampled_from([1.0, 0.5, 0.25, 2.0]))
    origin = (draw(st.floats(-5, 5)), draw(st.floats(-5, 5)))
    occ = np.random.default_rng(seed).random((rows, cols)) < density
    return OccupancyGrid(occ, res, origin=origin), seed


def _points_inside(g: OccupancyGrid, rng: np.random.Generator, k: int) -> np.ndarray:
    x0, y0, x1, y1 = g.bounds
    return rng.uniform([x0, y0], [x1, y1], size=(k, 2))


@settings(max_examples=60, deadline=None)
@given(grid_worlds())
def test_gridworld_clearance_and_nearest_vs_brute_force(case) -> None:
    g, seed = case
    w = GridWorld(g)
    boxes, labels = _boxes(g)
    assert w.obstacle_count == labels.max()
    rng = np.random.default_rng(seed + 1)
    for p in _points_inside(g, rng, 12):
        dist = _point_box(p, boxes)
        assert w.clearance(p) == pytest.approx(dist.min(), rel=1e-12, abs=1e-12)
        per_region = {int(lab): float(dist[labels == lab].min()) for lab in np.unique(labels)}
        reach = float(rng.uniform(0.0, 2.0 * g.resolution * max(g.shape)))
        near = w.nearest(p, reach=reach)
        # each returned nearest point names its region: it lies on the squares of one region
        found = {}
        for i, d, q in zip(near.ids, near.distance, near.points, strict=True):
            on = (
                (boxes[:, 0] - 1e-9 <= q[0])
                & (q[0] <= boxes[:, 2] + 1e-9)
                & (boxes[:, 1] - 1e-9 <= q[1])
                & (q[1] <= boxes[:, 3] + 1e-9)
            )
            regions = set(labels[on].tolist())
            assert len(regions) == 1
            region = regions.pop()
            assert region not in found, "a region reported twice"
            found[region] = int(i)
            assert d == pytest.approx(per_region[region], rel=1e-12, abs=1e-12)
            assert d == pytest.approx(math.dist(p, q), rel=1e-12, abs=1e-12)
        assert set(found) == {lab for lab, d in per_region.items() if d <= reach}
        assert len(set(found.values())) == len(found)  # distinct ids for distinct regions


@settings(max_examples=40, deadline=None)
@given(grid_worlds())
def test_gridworld_segment_clearance_vs_brute_force(case) -> None:
    g, seed = case
    w = GridWorld(g)
    boxes, _ = _boxes(g)
    rng = np.random.default_rng(seed + 2)
    pts = _points_inside(g, rng, 16)
    for a, b in zip(pts[:8], pts[8:], strict=True):
        # also short steps, as the simulation makes
        for end in (b, a + 0.1 * (b - a)):
            ref = float(_segment_box(a, end, boxes).min())
            assert w.segment_clearance(a, end) == pytest.approx(ref, rel=1e-9, abs=1e-9)


@settings(max_examples=60, deadline=None)
@given(grid_worlds(), st.sampled_from([0.3, 0.6, 1.0, 1.2, 1.6, 2.3, 3.1]))
def test_dilate_vs_brute_force(case, inflation_cells) -> None:
    g, _ = case
    inflation = inflation_cells * g.resolution  # in cells, clear of the exact boundaries
    boxes, _ = _boxes(g)
    rr, cc = np.indices(g.shape)
    centres = g.rc_to_xy(np.stack([rr, cc], axis=-1))
    expected = _point_box(centres, boxes).min(axis=-1) <= inflation
    out = dilate(g, inflation)
    assert show(out.occupied) == show(expected)
    assert out.resolution == g.resolution and out.origin == g.origin


def test_brute_force_helpers() -> None:
    # the references above, on the hand example of test_gridworld_hand_computed
    occ = np.zeros((5, 5), bool)
    occ[2, 2] = True
    boxes, labels = _boxes(OccupancyGrid(occ, 1.0))
    assert sorted(set(labels.tolist())) == [1, 2]
    assert _point_box(pt(1.5, 2.5), boxes).min() == 0.5
    assert _segment_box(pt(1.5, 3.5), pt(3.5, 3.5), boxes).min() == pytest.approx(0.5)
    assert _segment_box(pt(1.5, 2.5), pt(3.5, 2.5), boxes).min() == pytest.approx(0, abs=1e-12)


# --------------------------------------------------------------------------------------
# xy <-> rc


def test_xy_rc_hand_computed() -> None:
    # 4 rows x 5 cols, res 0.5, origin (-2, 1.5): x in [-2, 0.5], y in [1.5, 3.5]
    g = OccupancyGrid(np.zeros((4, 5), bool), 0.5, origin=(-2.0, 1.5))
    # cell (0, 0) is the top left: centre (-2 + 0.25, 1.5 + 3.5 * 0.5) = (-1.75, 3.25)
    assert g.rc_to_xy([0, 0]).tolist() == [-1.75, 3.25]
    # cell (3, 4) is the bottom right: centre (-2 + 4.5 * 0.5, 1.5 + 0.25) = (0.25, 1.75)
    assert g.rc_to_xy([3, 4]).tolist() == [0.25, 1.75]
    assert g.xy_to_rc([-1.75, 3.25]).tolist() == [0, 0]
    assert g.xy_to_rc([-2.0, 1.5]).tolist() == [3, 0]  # the lower-left corner
    assert g.xy_to_rc([[0.49, 3.49], [-1.0, 2.0]]).tolist() == [[0, 4], [2, 2]]
    assert xy_to_rc([0.25, 1.75], 0.5, (-2.0, 1.5), rows=4).tolist() == [3, 4]
    assert rc_to_xy([[1, 2]], 0.5, (-2.0, 1.5), rows=4).tolist() == [[-0.75, 2.75]]


@pytest.mark.parametrize(
    ("shape", "res", "origin"),
    [((4, 5), 0.5, (-2.0, 1.5)), ((7, 3), 0.05, (10.3, -4.7)), ((1, 1), 2.0, (0.0, 0.0))],
)
def test_xy_rc_round_trips(shape, res, origin) -> None:
    g = OccupancyGrid(np.zeros(shape, bool), res, origin=origin)
    rr, cc = np.indices(shape)
    rc = np.stack([rr.ravel(), cc.ravel()], axis=1)
    # every cell's centre lies in that cell
    assert g.xy_to_rc(g.rc_to_xy(rc)).tolist() == rc.tolist()
    # every point maps to a cell whose centre is within half a cell of it
    rng = np.random.default_rng(3)
    x0, y0, x1, y1 = g.bounds
    xy = rng.uniform([x0, y0], [x1, y1], size=(200, 2))
    cells = g.xy_to_rc(xy)
    assert ((cells >= 0) & (cells < np.array(shape))).all()
    back = g.rc_to_xy(cells)
    assert (np.abs(back - xy) <= res / 2 + 1e-12).all()


def test_off_the_floor_is_inside_the_border_wall():
    w = ShapeWorld((5.0, 5.0))
    assert w.clearance(np.array([-3.0, 2.0])) == 0.0
    assert w.clearance(np.array([2.0, 9.0])) == 0.0
    assert w.segment_clearance(np.array([-3.0, 2.0]), np.array([-2.0, 2.0])) == 0.0
    g = GridWorld(OccupancyGrid(np.zeros((5, 5), bool), 1.0))
    assert g.clearance(np.array([-3.0, 2.0])) == 0.0
    assert g.clearance(np.array([2.5, 2.5])) == 2.5


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"rectangles": [("a", 0, 1, 1)]}, "rectangle 0 must be 4 numbers"),
        ({"rectangles": [5]}, "rectangle 0 must be 4 numbers"),
        ({"polygons": 5}, "polygons must be a list, got 5"),
        ({"polygons": [[(0, 0), (1, 1), (1, 0), (0, 1)]]}, "polygon 0 is not simple"),
    ],
)
def test_malformed_shapes_raise_scenario_error(kwargs, message):
    with pytest.raises(ScenarioError, match=message):
        ShapeWorld((5.0, 5.0), **kwargs)


def test_rasterising_needs_a_positive_resolution():
    with pytest.raises(iapf.ParameterError, match="resolution must be > 0, got 0.0"):
        ShapeWorld((5.0, 5.0)).occupancy(0.0, 0.0)
    g = GridWorld(OccupancyGrid(np.zeros((5, 5), bool), 1.0))
    with pytest.raises(iapf.ParameterError, match="only at its own resolution 1.0"):
        g.occupancy(0.5, 0.0)
