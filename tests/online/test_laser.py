"""Laser ranges equal exact ray-shape intersections (iapf.online.laser)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.errors import ParameterError
from iapf.online.laser import Laser, cast_rays, sense
from iapf.world.grid import OccupancyGrid
from iapf.world.gridworld import GridWorld
from iapf.world.shapes import ShapeWorld

NONE = np.empty((0, 3))


def _cast(world, x, y, yaw, angles, reach=50.0, discs=NONE):
    return cast_rays(world.arrays, discs, x, y, yaw, np.asarray(angles, float), reach)


def test_hand_cases_box_polygon_disc():
    w = ShapeWorld(
        (10.0, 6.0),
        rectangles=[(6.0, 2.0, 7.0, 4.0)],
        polygons=[[(2.0, 4.5), (4.0, 4.5), (3.0, 5.5)]],
    )
    r = _cast(w, 3.0, 3.0, 0.0, [0.0, math.pi / 2, math.pi, -math.pi / 2])
    assert r.tolist() == pytest.approx([3.0, 1.5, 3.0, 3.0])  # box, polygon edge, walls
    d = _cast(w, 3.0, 3.0, 0.0, [0.0], discs=np.array([[4.0, 3.0, 0.25]]))
    assert d.tolist() == pytest.approx([0.75])
    assert _cast(w, 3.0, 3.0, 0.0, [0.0], reach=2.0).tolist() == [math.inf]


def test_grid_world_cells_are_squares():
    occ = np.zeros((5, 8), bool)
    occ[2, 5] = True  # the cell x in [5, 6], y in [2, 3]
    w = GridWorld(OccupancyGrid(occ, 1.0))
    r = _cast(w, 1.5, 2.5, 0.0, [0.0, math.atan2(0.25, 3.5), math.pi])
    assert r[0] == pytest.approx(3.5)
    assert r[1] == pytest.approx(math.hypot(3.5, 0.25))  # the square's left face
    assert r[2] == pytest.approx(1.5)  # outside the map is blocked


def test_the_scan_is_seeded_and_noisy_only_where_it_hits():
    w = ShapeWorld((6.0, 6.0))
    laser = Laser(beams=90, noise=0.05)
    pose = np.array([3.0, 3.0, 0.3])
    a = sense(w.arrays, NONE, pose, laser, seed=1, step=7, time=0.35)
    b = sense(w.arrays, NONE, pose, laser, seed=1, step=7, time=0.35)
    c = sense(w.arrays, NONE, pose, laser, seed=1, step=8, time=0.4)
    assert np.array_equal(a.ranges, b.ranges) and not np.array_equal(a.ranges, c.ranges)
    exact = sense(w.arrays, NONE, pose, Laser(beams=90, noise=0.0), seed=1, step=7, time=0.0)
    assert np.all(np.abs(a.ranges - exact.ranges) < 0.3)
    assert a.angle_min == pytest.approx(-0.75 * math.pi) and len(a.ranges) == 90


def _reference(rects, polys, discs, size, x, y, a):
    """Ray against every edge and disc, by numpy, without buckets."""
    w, h = size
    edges = []
    for x0, y0, x1, y1 in [*rects, (0, 0, w, h)]:
        c = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        edges += [(c[i], c[(i + 1) % 4]) for i in range(4)]
    for p in polys:
        edges += [(p[i], p[(i + 1) % len(p)]) for i in range(len(p))]
    e = np.array(edges, float)
    d = np.array([math.cos(a), math.sin(a)])
    s = e[:, 1] - e[:, 0]
    den = d[0] * s[:, 1] - d[1] * s[:, 0]
    q = e[:, 0] - (x, y)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t = (q[:, 0] * s[:, 1] - q[:, 1] * s[:, 0]) / den
        u = (q[:, 0] * d[1] - q[:, 1] * d[0]) / den
    ok = (den != 0) & (t >= 0) & (u >= 0) & (u <= 1)
    best = float(np.min(t[ok], initial=math.inf))
    for cx, cy, r in discs:
        f = np.array([x - cx, y - cy])
        half, c = d @ f, f @ f - r * r
        if half * half - c >= 0 and -half - math.sqrt(half * half - c) >= 0:
            best = min(best, -half - math.sqrt(half * half - c))
    return best


@settings(max_examples=50, deadline=None)
@given(
    data=st.data(),
    # a beam a subnormal angle off an axis grazes a vertex on that axis by 1e-311 m: the
    # kernel's miss and the reference's hit are both right to rounding, so leave it out
    a=st.floats(-math.pi, math.pi).filter(lambda a: a == 0.0 or abs(a) > 1e-12),
)
def test_ranges_equal_an_independent_intersection(data, a):
    size = (12.0, 9.0)
    rects = [
        (x, y, x + data.draw(st.floats(0.2, 3.0)), y + data.draw(st.floats(0.2, 3.0)))
        for x, y in data.draw(
            st.lists(st.tuples(st.floats(0.5, 8.5), st.floats(0.5, 5.5)), max_size=4)
        )
    ]
    cx, cy = data.draw(st.floats(2.0, 10.0)), data.draw(st.floats(2.0, 7.0))
    tri = [(cx, cy), (cx + 1.0, cy + 0.3), (cx + 0.4, cy + 1.2)]
    discs = [(data.draw(st.floats(1, 11)), data.draw(st.floats(1, 8)), 0.3)]
    w = ShapeWorld(size, rectangles=rects, polygons=[tri])
    x, y = data.draw(st.floats(0.1, 11.9)), data.draw(st.floats(0.1, 8.9))
    inside = (
        w.clearance(np.array([x, y])) == 0.0 or math.hypot(x - discs[0][0], y - discs[0][1]) <= 0.3
    )
    if inside:
        return
    got = float(_cast(w, x, y, 0.0, [a], discs=np.array(discs))[0])
    want = _reference(rects, [tri], discs, size, x, y, a)
    assert got == pytest.approx(want, rel=1e-9, abs=1e-9)


def test_bad_lasers_are_refused():
    with pytest.raises(ParameterError, match=r"laser\.beams must lie in \[2, 10000\]"):
        Laser(beams=1)
    with pytest.raises(ParameterError, match=r"fov must lie in \(0, 2 pi\]"):
        Laser(fov=7.0)
    with pytest.raises(ParameterError, match="laser.range_min must be < laser.range_max"):
        Laser(range_min=5.0, range_max=1.0)
