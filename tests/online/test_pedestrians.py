"""Pedestrian motion: bouncing, waypoint loops, social force (iapf.online.pedestrians)."""

import math

import numpy as np
import pytest

from iapf.errors import ParameterError
from iapf.online.pedestrians import SOCIAL, Crowd, Pedestrian, random_pedestrians, step_people
from iapf.world.shapes import ShapeWorld

FAR = np.array([1e6, 1e6, 0.0, 0.0, 0.3])  # a robot out of the way


def _run(world, crowd, seconds, dt=0.01, robot=FAR):
    pos, vel, tgt = crowd.initial()
    track = [pos]
    for _ in range(round(seconds / dt)):
        pos, vel, tgt = step_people(
            world.arrays,
            crowd.kind,
            crowd.radius,
            crowd.speed,
            crowd.waypoints,
            crowd.first,
            pos,
            vel,
            tgt,
            robot,
            crowd.sees_robot,
            dt,
            SOCIAL,
        )
        track.append(pos)
    return np.array(track), vel


def test_a_bouncing_disc_reflects_off_a_wall_and_keeps_its_speed():
    w = ShapeWorld((10.0, 4.0))
    crowd = Crowd((Pedestrian("bounce", (8.0, 2.0), velocity=(1.0, 0.0), radius=0.5),))
    track, vel = _run(w, crowd, 3.0)
    assert track[:, 0, 0].max() <= 9.5 + 1e-9  # it never enters the wall at x = 10
    assert vel[0].tolist() == [-1.0, 0.0]
    assert track[-1, 0, 0] == pytest.approx(9.5 - 1.5, abs=0.02)


def test_a_loop_walker_visits_its_waypoints_in_turn():
    w = ShapeWorld((10.0, 10.0))
    loop = ((4.0, 2.0), (4.0, 4.0), (2.0, 2.0))
    crowd = Crowd((Pedestrian("loop", (2.0, 2.0), waypoints=loop, speed=1.0),))
    track, _ = _run(w, crowd, 2.0)
    assert track[200, 0].tolist() == pytest.approx([4.0, 2.0])  # 2 m at 1 m/s
    inputs = crowd.initial()
    step_people(
        w.arrays,
        crowd.kind,
        crowd.radius,
        crowd.speed,
        crowd.waypoints,
        crowd.first,
        *inputs,
        FAR,
        crowd.sees_robot,
        0.1,
        SOCIAL,
    )
    assert inputs[0].tolist() == [[2.0, 2.0]]  # the step is pure


def test_social_walkers_reach_their_waypoint_and_avoid_each_other():
    w = ShapeWorld((16.0, 4.0))
    crowd = Crowd(
        (
            Pedestrian("social", (1.0, 2.0), waypoints=((15.0, 2.05),), speed=1.2),
            Pedestrian("social", (15.0, 2.0), waypoints=((1.0, 1.95),), speed=1.2),
        )
    )
    track, _ = _run(w, crowd, 16.0)
    gap = np.hypot(*(track[:, 0] - track[:, 1]).T) - 0.5
    assert gap.min() > 0.0  # they pass without touching
    assert track[-1, 0, 0] > 13.5 and track[-1, 1, 0] < 2.5


def test_social_walkers_avoid_a_standing_robot():
    w = ShapeWorld((12.0, 4.0))
    crowd = Crowd((Pedestrian("social", (1.0, 2.0), waypoints=((11.0, 2.0),), speed=1.3),))
    robot = np.array([6.0, 2.02, 0.0, 0.0, 0.3])
    track, _ = _run(w, crowd, 12.0, robot=robot)
    assert (np.hypot(track[:, 0, 0] - 6.0, track[:, 0, 1] - 2.02) - 0.55).min() > 0.0


def test_random_pedestrians_are_seeded_and_valid():
    w = ShapeWorld((12.0, 8.0), rectangles=[(5.0, 3.0, 7.0, 5.0)])
    a = random_pedestrians(w.arrays, (0, 0, 12, 8), 4, 3, keep_away=[(1.0, 1.0)])
    assert a == random_pedestrians(w.arrays, (0, 0, 12, 8), 4, 3, keep_away=[(1.0, 1.0)])
    for p in a:
        assert w.clearance(np.array(p.start)) >= p.radius
        assert math.hypot(p.start[0] - 1.0, p.start[1] - 1.0) >= 1.5
    with pytest.raises(ParameterError, match=r"pedestrians must lie in \[0, 200\], got -1"):
        random_pedestrians(w.arrays, (0, 0, 12, 8), -1, 0)


def test_bad_pedestrians_are_refused():
    with pytest.raises(ParameterError, match="needs at least one waypoint"):
        Pedestrian("social", (1.0, 1.0))
    with pytest.raises(ParameterError, match=r"pedestrian.speed must lie in \(0, 3\] m/s, got 0.0"):
        Pedestrian("loop", (1.0, 1.0), waypoints=((2.0, 2.0),), speed=0.0)


def test_random_people_start_apart_and_walk_clear_of_the_walls():
    from iapf.online.core_world import packed_segment_clearance
    from iapf.online.pedestrians import WALK_GAP
    from iapf.scenarios.generate import random_floor

    world = random_floor(3)[0].world
    people = random_pedestrians(world.arrays, world.bounds, 12, 5)
    for i, p in enumerate(people):
        (ax, ay), (bx, by) = p.start, p.waypoints[0]
        gap = packed_segment_clearance(world.arrays, ax, ay, bx, by, 2.0) - p.radius
        assert gap >= WALK_GAP - 1e-9 and math.hypot(bx - ax, by - ay) >= 2.0
        assert all(math.dist(p.start, q.start) >= 1.0 for q in people[:i])
