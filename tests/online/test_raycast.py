"""The cell index casts the same ranges as a brute-force caster (iapf.online.raycast)."""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.online.laser import Laser, cast_rays, cast_reference, index_of, sense
from iapf.online.messages import beam_units
from iapf.online.raycast import build_index, scan_ranges
from iapf.world.grid import OccupancyGrid
from iapf.world.gridworld import GridWorld
from iapf.world.shapes import ShapeWorld

NONE = np.empty((0, 3))


def _brute(world, discs, x, y, angles, reach):
    """Every box face, polygon edge and disc against every beam, by numpy; 0 from inside
    a box or a disc (a box is solid to the slab test, a polygon is its edges)."""
    w = world.arrays
    b = w.box
    inside = np.any((b[:, 0] <= x) & (x <= b[:, 2]) & (b[:, 1] <= y) & (y <= b[:, 3]))
    inside |= any(math.hypot(x - cx, y - cy) <= r for cx, cy, r in discs)
    if inside:
        return np.zeros(len(angles))
    seg = [np.stack([w.ax, w.ay, w.bx, w.by], axis=1)]
    for x0, y0, x1, y1 in w.box:
        c = np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
        seg.append(np.hstack([c, np.roll(c, -1, axis=0)]))
    e = np.vstack(seg)
    out = []
    for a in angles:
        d = np.array([math.cos(a), math.sin(a)])
        s = e[:, 2:] - e[:, :2]
        den = d[0] * s[:, 1] - d[1] * s[:, 0]
        q = e[:, :2] - (x, y)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            t = (q[:, 0] * s[:, 1] - q[:, 1] * s[:, 0]) / den
            u = (q[:, 0] * d[1] - q[:, 1] * d[0]) / den
        ok = (den != 0) & (t >= 0) & (u >= -1e-12) & (u <= 1 + 1e-12)
        best = float(np.min(t[ok], initial=math.inf))
        for cx, cy, r in discs:
            f = np.array([x - cx, y - cy])
            half, c = d @ f, f @ f - r * r
            if half * half - c >= 0 and -half - math.sqrt(half * half - c) >= 0:
                best = min(best, -half - math.sqrt(half * half - c))
        out.append(best if best <= reach else math.inf)
    return np.array(out)


def _scan(world, discs, x, y, yaw, laser):
    angles = laser.angles()
    ca, sa = beam_units(float(angles[0]), laser.increment, laser.beams)
    new = scan_ranges(
        index_of(world.arrays),
        discs,
        x,
        y,
        yaw,
        ca,
        sa,
        angles[0],
        laser.increment,
        laser.range_max,
        laser.noise,
        3,
        11,
    )
    old = cast_reference(
        world.arrays, discs, x, y, yaw, ca, sa, laser.range_max, laser.noise, 3, 11
    )
    return new, old


def _same(a, b):
    return np.array_equal(a.view(np.int64), b.view(np.int64))  # bit for bit, -0.0 apart


def _squares(rng, n, side, size):
    out = []
    for _ in range(n):
        cx, cy = rng.uniform(1, size[0] - 1), rng.uniform(1, size[1] - 1)
        th, h = rng.uniform(0, math.pi / 2), side / 2
        out.append(
            [
                (
                    cx + h * math.cos(th + k * math.pi / 2) - h * math.sin(th + k * math.pi / 2),
                    cy + h * math.sin(th + k * math.pi / 2) + h * math.cos(th + k * math.pi / 2),
                )
                for k in range(4)
            ]
        )
    return out


def _worlds(seed):
    rng = np.random.default_rng(seed)
    size = (float(rng.uniform(4, 15)), float(rng.uniform(4, 15)))
    rects = []
    for _ in range(int(rng.integers(0, 12))):
        x, y = rng.uniform(0, size[0] - 0.3), rng.uniform(0, size[1] - 0.3)
        rects.append(
            (x, y, min(x + rng.uniform(0.05, 3), size[0]), min(y + rng.uniform(0.05, 3), size[1]))
        )
    shapes = ShapeWorld(
        size, rectangles=rects, polygons=_squares(rng, int(rng.integers(0, 10)), 0.6, size)
    )
    occ = rng.random((int(rng.integers(5, 40)), int(rng.integers(5, 40)))) < rng.uniform(0, 0.4)
    grid = GridWorld(OccupancyGrid(occ, float(rng.choice([0.05, 0.1, 0.25])), (-1.0, 2.0)))
    return rng, [shapes, grid]


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31))
def test_random_worlds_and_people_cast_as_the_brute_caster(seed):
    rng, worlds = _worlds(seed)
    for world in worlds:
        x0, y0, x1, y1 = world.bounds
        discs = np.column_stack(
            [rng.uniform(x0, x1, 10), rng.uniform(y0, y1, 10), rng.uniform(0.1, 0.4, 10)]
        )
        laser = Laser(
            beams=int(rng.choice([181, 1081])),
            fov=float(rng.choice([1.5 * math.pi, 2 * math.pi])),
            range_max=float(rng.uniform(2, 12)),
            noise=float(rng.choice([0.0, 0.01])),
        )
        for _ in range(6):
            x, y, yaw = (
                rng.uniform(x0 - 0.5, x1 + 0.5),
                rng.uniform(y0 - 0.5, y1 + 0.5),
                rng.uniform(-4, 4),
            )
            new, old = _scan(world, discs, x, y, yaw, laser)
            assert _same(new, old), (x, y, yaw)
            if laser.noise == 0.0:
                want = _brute(world, discs, x, y, yaw + laser.angles(), laser.range_max)
                np.testing.assert_allclose(new, want, rtol=0, atol=1e-9)


def test_beams_that_graze_corners_and_touch_discs():
    w = ShapeWorld((10.0, 10.0), rectangles=[(4.0, 4.0, 5.0, 5.0), (5.0, 6.0, 6.0, 7.0)])
    o = (2.0, 2.0)
    corners = [(4.0, 5.0), (5.0, 4.0), (4.0, 4.0), (5.0, 6.0), (6.0, 6.0), (5.0, 7.0)]
    angles = [math.atan2(cy - o[1], cx - o[0]) for cx, cy in corners]
    disc = np.array([[2.0, 5.0, 1.0]])
    tangent = math.pi / 2 + math.asin(1.0 / 3.0)  # from (2, 2): tangent to the disc's left
    angles += [tangent, tangent - 1e-12, math.pi / 2]
    got = cast_rays(w.arrays, disc, *o, 0.0, np.array(angles), 20.0)
    assert _same(
        got,
        cast_reference(w.arrays, disc, *o, 0.0, np.cos(angles), np.sin(angles), 20.0, 0.0, 0, 0),
    )
    want = _brute(w, disc, *o, angles, 20.0)
    # the beam to (5, 4) only touches that corner: hit or missed by the slab test's
    # rounding (missed here, past the box to the wall), and the same by both casters
    assert got[1] == pytest.approx(9.614803401237305)
    np.testing.assert_allclose(np.delete(got, 1), np.delete(want, 1), rtol=0, atol=1e-9)
    assert got[2] == pytest.approx(math.hypot(2.0, 2.0))  # the near corner, head on
    assert got[-1] == pytest.approx(2.0)  # straight into the disc


def test_origin_inside_a_box_a_polygon_and_a_disc():
    w = ShapeWorld(
        (10.0, 10.0),
        rectangles=[(2.0, 2.0, 4.0, 4.0)],
        polygons=[[(6.0, 6.0), (8.0, 6.0), (7.0, 8.0)]],
    )
    a = np.linspace(-math.pi, math.pi, 37)
    assert cast_rays(w.arrays, NONE, 3.0, 3.0, 0.0, a, 10.0).tolist() == [0.0] * 37
    inside = cast_rays(w.arrays, NONE, 7.0, 6.5, 0.0, a, 10.0)  # the far side of the triangle
    assert _same(
        inside, cast_reference(w.arrays, NONE, 7.0, 6.5, 0.0, np.cos(a), np.sin(a), 10.0, 0.0, 0, 0)
    )
    assert inside[18] == pytest.approx(0.75)  # ahead: the edge from (8, 6) to (7, 8)
    person = np.array([[5.0, 5.0, 0.5]])
    assert cast_rays(w.arrays, person, 5.1, 5.0, 0.0, a, 10.0).tolist() == [0.0] * 37


def test_beams_along_the_cell_boundaries_of_the_index():
    occ = np.zeros((40, 40), bool)
    occ[10:12, 25:27] = True
    occ[30, :] = True
    w = GridWorld(OccupancyGrid(occ, 0.1))
    ix = index_of(w.arrays)
    x = ix.x0 + 12 * ix.cell  # on a vertical boundary of the index's cells
    y = ix.y0 + 9 * ix.cell  # and a horizontal one
    a = np.array([0.0, math.pi / 2, math.pi, -math.pi / 2, math.pi / 4, -3 * math.pi / 4])
    for px, py in [(x, y), (x, 1.05), (1.0, y), (x, 2.0)]:
        got = cast_rays(w.arrays, NONE, px, py, 0.0, a, 10.0)
        assert _same(
            got, cast_reference(w.arrays, NONE, px, py, 0.0, np.cos(a), np.sin(a), 10.0, 0.0, 0, 0)
        )
        np.testing.assert_allclose(got, _brute(w, NONE, px, py, a, 10.0), rtol=0, atol=1e-9)


def test_the_range_limit():
    w = ShapeWorld((10.0, 4.0), rectangles=[(6.0, 1.0, 7.0, 3.0)])
    a = np.array([0.0, math.pi])
    assert cast_rays(w.arrays, NONE, 2.0, 2.0, 0.0, a, 4.0).tolist() == [4.0, 2.0]
    assert cast_rays(w.arrays, NONE, 2.0, 2.0, 0.0, a, 3.999).tolist() == [math.inf, 2.0]
    far = np.array([[9.0, 2.0, 0.5], [2.0, 2.0 - 3.0, 0.2]])  # beyond reach, behind
    assert cast_rays(w.arrays, far, 2.0, 2.0, 0.0, a, 3.999).tolist() == [math.inf, 2.0]


def test_the_origin_outside_the_index_tries_every_part():
    w = ShapeWorld((6.0, 4.0), rectangles=[(2.0, 1.0, 3.0, 2.0)])
    ix = build_index(w.arrays)
    x = ix.x0 + ix.nx * ix.cell + 5.0  # outside every cell, inside the right border wall
    a = np.array([0.0, math.pi])
    got = cast_rays(w.arrays, NONE, x, 2.0, 0.0, a, 100.0)
    assert got.tolist() == [0.0, 0.0]


def test_a_scan_is_unchanged_by_the_index_with_noise_and_people():
    w = ShapeWorld((8.0, 8.0), polygons=_squares(np.random.default_rng(5), 20, 0.6, (8.0, 8.0)))
    people = np.array([[4.0, 4.5, 0.3], [1.0, 1.0, 0.3], [6.5, 2.0, 0.25]])
    laser = Laser(fov=2 * math.pi, beams=720)
    s = sense(w.arrays, people, np.array([3.0, 3.0, 2.5]), laser, seed=9, step=4, time=0.2)
    ca, sa = beam_units(s.angle_min, laser.increment, laser.beams)
    ref = cast_reference(w.arrays, people, 3.0, 3.0, 2.5, ca, sa, 10.0, laser.noise, 9, 4)
    assert _same(s.ranges, ref) and np.isfinite(s.ranges).all()


def _both(world, discs, x, y, yaw, laser, seed=3, step=11):
    """The fan's, the cell walk's and the bucket walk's ranges of one scan."""
    angles = laser.angles()
    ca, sa = beam_units(float(angles[0]), laser.increment, laser.beams)
    ix = index_of(world.arrays)
    args = (ca, sa, angles[0], laser.increment, laser.range_max, laser.noise, seed, step)
    fan = scan_ranges(ix, discs, x, y, yaw, *args, method="fan")
    cells = scan_ranges(ix, discs, x, y, yaw, *args, method="cells")
    ref = cast_reference(
        world.arrays, discs, x, y, yaw, ca, sa, laser.range_max, laser.noise, seed, step
    )
    return fan, cells, ref


def _kinds(rng):
    """A box world, a polygon world, a random grid world and a BARN world."""
    from iapf.io.maps import read_any_map

    rects = []
    for _ in range(25):
        x, y = rng.uniform(0.5, 14, 2)
        rects.append((x, y, x + rng.uniform(0.1, 2.0), y + rng.uniform(0.1, 2.0)))
    occ = rng.random((60, 45)) < 0.15
    barn = Path(__file__).resolve().parents[1] / "data" / "barn" / "world_4.yaml"
    return {
        "boxes": ShapeWorld((16.0, 16.0), rectangles=rects),
        "polygons": ShapeWorld((10.0, 10.0), polygons=_squares(rng, 40, 0.6, (10.0, 10.0))),
        "grid": GridWorld(OccupancyGrid(occ, 0.1, (-2.0, 1.0))),
        "barn": GridWorld(read_any_map(barn)),
    }


def test_the_fan_casts_the_cell_walk_and_the_bucket_walk_bit_for_bit_on_every_kind():
    rng = np.random.default_rng(22)
    lasers = [
        Laser(noise=0.0),
        Laser(noise=0.01),
        Laser(beams=720, fov=2 * math.pi, range_max=6.0, noise=0.0),
        Laser(beams=37, fov=math.pi, range_max=30.0, noise=0.0),
    ]
    fans = 0
    for name, world in _kinds(rng).items():
        x0, y0, x1, y1 = world.bounds
        for k in range(40):
            x, y = rng.uniform(x0 - 1.0, x1 + 1.0), rng.uniform(y0 - 1.0, y1 + 1.0)
            yaw = rng.uniform(-4, 4)
            people = int(rng.choice([0, 10]))
            discs = np.column_stack(
                [
                    x + rng.uniform(-4, 4, people),
                    y + rng.uniform(-4, 4, people),
                    rng.uniform(0.1, 0.4, people),
                ]
            )
            laser = lasers[k % len(lasers)]
            fan, cells, ref = _both(world, discs, x, y, yaw, laser)
            assert _same(fan, ref), (name, x, y, yaw)
            assert _same(cells, ref), (name, x, y, yaw)
            fans += int(np.isfinite(fan).any())
    assert fans > 100  # most scans hit something


def test_the_fan_on_beams_through_corners_along_faces_and_from_a_face():
    w = ShapeWorld((10.0, 10.0), rectangles=[(4.0, 4.0, 5.0, 5.0), (5.0, 6.0, 6.0, 7.0)])
    ix = index_of(w.arrays)
    corners = [(4.0, 5.0), (5.0, 4.0), (4.0, 4.0), (5.0, 6.0), (6.0, 6.0), (5.0, 7.0)]
    origins = [(2.0, 2.0), (4.0, 2.0), (2.0, 4.0), (4.0, 4.0), (4.5, 5.0), (5.0, 5.5), (0.5, 9.5)]
    for ox, oy in origins:
        for cx, cy in corners:
            a0 = math.atan2(cy - oy, cx - ox) if (cx, cy) != (ox, oy) else 0.0
            ca, sa = beam_units(a0, 1e-3, 5)  # beam 0 straight at the corner
            for inc in (1e-3, 0.0):
                how = "fan" if inc else "cells"
                got = scan_ranges(ix, NONE, ox, oy, 0.0, ca, sa, a0, inc, 20.0, method=how)
                ref = cast_reference(w.arrays, NONE, ox, oy, 0.0, ca, sa, 20.0, 0.0, 0, 0)
                assert _same(got, ref), (ox, oy, cx, cy, inc)
    ca, sa = beam_units(-math.pi, math.pi / 2, 4)  # along the faces from a corner
    got = scan_ranges(ix, NONE, 4.0, 4.0, 0.0, ca, sa, -math.pi, math.pi / 2, 20.0, method="fan")
    assert got.tolist() == [0.0, 0.0, 0.0, 0.0]


def test_the_fan_is_chosen_for_evenly_spread_beams_and_asked_for_by_name():
    w = ShapeWorld((10.0, 4.0), rectangles=[(6.0, 1.0, 7.0, 3.0)])
    ix = index_of(w.arrays)
    a = np.array([0.0, math.pi])
    args = (2.0, 2.0, 0.0, np.cos(a), np.sin(a), 0.0, math.pi, 10.0)
    for method in ("auto", "fan", "cells"):
        assert scan_ranges(ix, NONE, *args, method=method).tolist() == [4.0, 2.0]
    with pytest.raises(ValueError, match="increment must be > 0"):
        scan_ranges(ix, NONE, *args[:5], 0.0, 0.0, 10.0, method="fan")
    with pytest.raises(ValueError, match="method must be 'auto', 'fan' or 'cells', got 'x'"):
        scan_ranges(ix, NONE, *args, method="x")


def test_the_fan_from_a_hair_beside_a_long_edge_at_any_slope():
    # the part subtends all but a hair of half a turn: which half, the polynomial atan2
    # cannot tell, so every beam tries it
    ca, sa = beam_units(-math.pi, 2 * math.pi / 1440, 1440)
    for deg in range(1, 90, 4):
        th = math.radians(deg)
        a, b = (1.0, 1.0), (1.0 + 8.0 * math.cos(th), 1.0 + 8.0 * math.sin(th))
        nx, ny = -math.sin(th), math.cos(th)
        apex = (a[0] + 3 * nx + 0.5 * math.cos(th), a[1] + 3 * ny + 0.5 * math.sin(th))
        w = ShapeWorld((12.0, 12.0), polygons=[[a, b, apex]])
        ix = index_of(w.arrays)
        for off in (1e-6, 3e-6, 1e-5, 3e-5, 1e-3):
            x, y = (a[0] + b[0]) / 2 - nx * off, (a[1] + b[1]) / 2 - ny * off
            got = scan_ranges(
                ix, NONE, x, y, 0.0, ca, sa, -math.pi, 2 * math.pi / 1440, 10.0, method="fan"
            )
            ref = cast_reference(w.arrays, NONE, x, y, 0.0, ca, sa, 10.0, 0.0, 0, 0)
            assert _same(got, ref), (deg, off)
