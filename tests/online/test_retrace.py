"""A box that backs out of a wedge along the way it came (turning.Retrace, iapf's hook),
and the speed regulation's room that shrinks with the speed (iapf's margin_speed)."""

import math

import numpy as np
import pytest

from iapf.online.controllers.iapf import make_iapf
from iapf.online.controllers.turning import Retrace
from iapf.online.laser import Laser, sense
from iapf.online.messages import Twist
from iapf.online.robot import RobotModel
from iapf.world.shapes import ShapeWorld

BOX = ((-0.3, -0.2), (-0.3, 0.2), (0.3, 0.2), (0.3, -0.2))
UP = math.pi / 2


def _scan(world, pose):
    return sense(
        world.arrays, np.empty((0, 3)), np.asarray(pose, float), Laser(noise=0.0), seed=0,
        step=0, time=0.0,
    )  # fmt: skip


def test_the_trail_is_recorded_every_spacing_and_not_while_backing():
    r = Retrace(length=1.0, speed=0.4, spacing=0.1, keep=3)
    for y in (0.0, 0.05, 0.1, 0.15, 0.2, 0.32, 0.45):
        r.record((0.0, y, UP))
    assert [p[1] for p in r.trail] == [0.2, 0.32, 0.45]  # every 0.1 m, the last 3
    assert r.start((0.0, 0.45, UP)) and r.active
    r.record((5.0, 5.0, 0.0))
    assert len(r.trail) == 3  # backing: the way in is not overwritten
    assert not Retrace().start((0.0, 0.0, 0.0))  # no trail, no way back


def test_it_backs_along_a_bent_trail_turning_its_rear_towards_it_and_stops_after_length():
    r = Retrace(length=0.3, speed=0.4, aim=0.2, spacing=0.05)
    # drove east along y = 0, then north up x = 1: backing goes south, then west
    for x in np.arange(0.0, 1.0, 0.05):
        r.record((float(x), 0.0, 0.0))
    for y in np.arange(0.0, 1.01, 0.05):
        r.record((1.0, float(y), UP))
    assert r.start((1.0, 1.0, UP))
    t = r.command((1.0, 1.0, UP), omega_max=4.0)
    assert t.linear_x == pytest.approx(-0.4) and t.angular_z == pytest.approx(0.0)
    # the trail's point 0.2 m behind lies to the robot's right-rear: the rear turns that way
    t = r.command((1.0, 0.9, UP - 0.3), omega_max=4.0)
    assert t.linear_x < 0.0 and t.angular_z > 0.0
    assert r.command((1.0, 0.65, UP), omega_max=4.0) == Twist()  # 0.35 m backed: done
    assert not r.active


def test_a_trapped_box_that_may_reverse_backs_out_one_that_may_not_stays():
    world = ShapeWorld((4.0, 6.0), rectangles=[(1.2, 3.05, 2.8, 3.3)])  # a wall ahead
    plan = np.array([[2.0, 1.0], [2.0, 5.0]])
    for v_min, backs in ((-0.5, True), (0.0, False)):
        c = make_iapf(RobotModel(footprint=BOX, v_min=v_min), 0.05, {})
        c.set_plan(plan)
        for y in np.arange(1.0, 2.51, 0.05):  # the way in, up x = 2
            pose = np.array([2.0, y, UP])
            assert c._retrace(pose, _scan(world, pose), trapped=False) is None
        pose = np.array([2.0, 2.5, UP])
        out = c._retrace(pose, _scan(world, pose), trapped=True)
        if backs:
            assert out is not None and out.linear_x == pytest.approx(-0.3)
            assert c.retrace.active
        else:
            assert out is None and not c.retrace.active


def test_backing_out_stops_for_a_post_seen_on_the_way_in_that_the_laser_no_longer_sees():
    # the box came up x = 2 past a post at its right; now turned 1.2 rad to the left, its
    # rear would swing into the post, which lies in the laser's blind sector behind it
    world = ShapeWorld((4.0, 6.0), rectangles=[(2.34, 2.64, 2.39, 2.69)])
    c = make_iapf(RobotModel(footprint=BOX, v_min=-0.5), 0.05, {"retrace_speed": 0.5})
    c.set_plan(np.array([[2.0, 1.0], [2.0, 5.0]]))
    for y in np.arange(1.0, 2.81, 0.05):
        pose = np.array([2.0, y, UP])
        c._retrace(pose, _scan(world, pose), trapped=False)
    pose = np.array([2.0, 2.8, UP + 1.2])
    scan = _scan(world, pose)
    angles = scan.angles() + pose[2]
    hx = pose[0] + np.cos(angles) * scan.ranges
    hy = pose[1] + np.sin(angles) * scan.ranges
    assert not np.any((np.abs(hx - 2.365) < 0.15) & (np.abs(hy - 2.665) < 0.15))  # unseen now
    assert c._retrace(pose, scan, trapped=True) is None  # the remembered post stops it
    assert not c.retrace.active and c.follow_left == pytest.approx(c.params.retrace_follow)


def test_slow_a_box_that_can_back_out_may_pass_nearer_than_the_polygon_margin():
    # a post 0.09 m beyond the box's right side, a little ahead: driving on brings the
    # side nearer. At full margin (margin_speed 0, or a robot that cannot back out of
    # where it squeezes in) nothing forward is safe; with the margin shrinking with the
    # speed, it creeps on
    world = ShapeWorld((6.0, 6.0), rectangles=[(3.0, 2.6, 3.2, 2.71)])
    pose = np.array([2.7, 3.0, 0.0])
    scan = _scan(world, pose)
    out = {}
    for v_min, ms in ((-0.5, 0.0), (-0.5, 1.0), (0.0, 1.0)):
        c = make_iapf(RobotModel(footprint=BOX, v_min=v_min), 0.05, {"margin_speed": ms})
        c.set_plan(np.array([[2.7, 3.0], [5.5, 3.0]]))
        out[v_min, ms] = c._regulate(pose, Twist(), Twist(1.0, 0.0, 0.0), scan)
    assert out[-0.5, 0.0].linear_x == 0.0
    assert 0.0 < out[-0.5, 1.0].linear_x <= 0.3
    assert out[0.0, 1.0].linear_x == 0.0
