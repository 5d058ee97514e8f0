"""Footprint polygons: padding and radii as costmap_2d computes them, the Jackal preset
against the files it quotes, and the swept check of a turning polygon."""

import math

import numpy as np
import pytest

from iapf.errors import ParameterError
from iapf.online.footprint import footprint_gap, footprint_radii, pad_footprint
from iapf.online.messages import Twist
from iapf.online.pedestrians import Crowd, Pedestrian
from iapf.online.presets import JACKAL, preset
from iapf.online.robot import RobotModel, robot_with
from iapf.online.sim import Truth, initial_state, step
from iapf.online.sweep import footprint_clearance
from iapf.world.grid import OccupancyGrid
from iapf.world.gridworld import GridWorld
from iapf.world.queries import part_buffer
from iapf.world.shapes import ShapeWorld

BOX = ((-0.3, -0.2), (-0.3, 0.2), (0.3, 0.2), (0.3, -0.2))
CORNER = math.hypot(0.3, 0.2)  # the box's circumscribed radius, 0.36056 m


def test_padded_jackal_radii_by_hand():
    # costmap_common_params.yaml: footprint [[-0.21, -0.165], [-0.21, 0.165], [0.21, 0.165],
    # [0.21, -0.165]], footprint_padding 0.1 -> the box of half-sides 0.31 x 0.265
    v = pad_footprint(((-0.21, -0.165), (-0.21, 0.165), (0.21, 0.165), (0.21, -0.165)), 0.1)
    assert np.allclose(v, [[-0.31, -0.265], [-0.31, 0.265], [0.31, 0.265], [0.31, -0.265]])
    inscribed, circumscribed = footprint_radii(v)
    assert inscribed == pytest.approx(0.265, abs=1e-12)  # the nearer side, 0.165 + 0.1
    assert circumscribed == pytest.approx(math.sqrt(0.31**2 + 0.265**2), abs=1e-12)  # 0.40783
    robot = JACKAL.robot
    assert robot.radius == pytest.approx(0.265) and robot.inscribed_radius == robot.radius
    assert robot.circumscribed_radius == pytest.approx(0.4078296, abs=1e-7)


def test_padding_moves_vertices_off_the_axes_only():
    # a vertex on an axis keeps its zero coordinate (costmap_2d's sign0)
    v = pad_footprint(((0.5, 0.0), (-0.2, 0.3), (-0.2, -0.3)), 0.1)
    assert v.tolist() == [[0.6, 0.0], [-0.30000000000000004, 0.4], [-0.30000000000000004, -0.4]]


def test_jackal_preset_quotes_its_files():
    """The numbers of the files the preset cites (module docstring of iapf.online.presets).

    the-barn-challenge bf5a226f jackal_helper/configs/params/costmap_common_params.yaml:
        footprint: [[-0.21, -0.165], [-0.21, 0.165], [0.21, 0.165], [0.21, -0.165]]
        footprint_padding: 0.1
    jackal/jackal melodic-devel 0d8d76f9 jackal_control/config/control.yaml:
        linear: x: max_velocity: 2.0, max_acceleration: 20.0
        angular: z: max_velocity: 4.0, max_acceleration: 25.0
    the-barn-challenge run.py: JACKAL_LASER_MODEL "ust10", JACKAL_LASER_OFFSET "-0.065 0 0.01";
    jackal.urdf.xacro: mount_spacing 0.120 (front_mount ahead of mid_mount, at the centre);
    hokuyo_ust10.urdf.xacro: sample_size 720, min_angle -2.35619, max_angle 2.35619,
        min_range 0.1, max_range 30.0, noise stddev 0.001
    """
    p = preset("jackal")
    r, laser = p.robot, p.laser
    assert r.footprint == ((-0.21, -0.165), (-0.21, 0.165), (0.21, 0.165), (0.21, -0.165))
    assert r.footprint_padding == 0.1
    assert (r.v_max, r.a_max, r.omega_max, r.alpha_max) == (2.0, 20.0, 4.0, 25.0)
    assert r.kind == "unicycle" and r.v_min == 0.0
    assert laser.beams == 720 and laser.fov == pytest.approx(2 * 2.35619)
    assert laser.angles()[0] == pytest.approx(-2.35619) and laser.angles()[-1] == pytest.approx(
        2.35619
    )
    assert (laser.range_min, laser.range_max, laser.noise) == (0.1, 30.0, 0.001)
    assert (laser.mount_x, laser.mount_y, laser.mount_yaw) == (pytest.approx(0.055), 0.0, 0.0)


def test_footprint_errors_name_the_problem():
    with pytest.raises(ParameterError, match=r"robot.footprint must be at least 3"):
        RobotModel(footprint=((0.1, 0.1), (-0.1, 0.1)))
    with pytest.raises(ParameterError, match=r"not simple"):
        RobotModel(footprint=((0.2, 0.2), (-0.2, -0.2), (0.2, -0.2), (-0.2, 0.2)))
    with pytest.raises(ParameterError, match=r"footprint_padding pads a footprint polygon"):
        RobotModel(footprint_padding=0.1)
    with pytest.raises(ParameterError, match=r"robot.radius: this robot has a footprint"):
        robot_with(JACKAL.robot, {"radius": 0.2})
    disc = robot_with(JACKAL.robot, {"footprint": (), "footprint_padding": 0.0})
    assert not disc.polygon and disc.radius == pytest.approx(0.265)  # the inscribed disc


def test_footprint_gap_turns_with_the_robot():
    v = np.array(BOX)
    pts = np.array([[0.0, 0.5]])
    assert footprint_gap(v, pts, 0.0, 0.0, 0.0, CORNER, 5.0) == pytest.approx(0.3)
    assert footprint_gap(v, pts, 0.0, 0.0, math.pi / 2, CORNER, 5.0) == pytest.approx(0.2)
    assert footprint_gap(v, np.array([[0.1, 0.1]]), 0.0, 0.0, 0.0, CORNER, 5.0) == 0.0


def _turn_past_a_post(gap: float) -> tuple[str, int]:
    """A box turning in place at 2 rad/s whose corner passes a standing disc (radius 0.15 m)
    at 60 degrees, ``gap`` metres beyond the corner's circle."""
    robot = RobotModel(footprint=BOX, omega_max=2.0, alpha_max=100.0)
    d, a = CORNER + 0.15 + gap, math.radians(60.0)
    post = Pedestrian("bounce", (5.0 + d * math.cos(a), 5.0 + d * math.sin(a)), radius=0.15)
    truth = Truth(ShapeWorld((10.0, 10.0)), crowd=Crowd((post,)), robot=robot)
    s = initial_state(truth, (5.0, 5.0, 0.0))
    for k in range(40):  # 2 s: more than a half turn
        s = step(truth, s, Twist(0.0, 0.0, 2.0))
        if s.contact:
            return s.contact, k
    return s.contact, 40


def test_box_corner_grazing_a_cylinder():
    # the corner's circle passes 2 micrometres off the post: clear; 2 micrometres into it:
    # a contact, found between the sampled poses (the corner is there for no sub-step's end)
    assert _turn_past_a_post(2e-6) == ("", 40)
    contact, k = _turn_past_a_post(-2e-6)
    assert contact == "moving" and k == 4  # yaw passes 60 - 33.7 = 26.3 degrees at 0.23 s


def test_box_corner_grazing_a_wall_corner_while_turning():
    # a box obstacle whose corner sits on the robot's corner circle at 50 degrees
    for gap, hit in ((1e-5, ""), (-1e-5, "static")):
        d = CORNER + gap
        cx, cy = 5.0 + d * math.cos(math.radians(50)), 5.0 + d * math.sin(math.radians(50))
        world = ShapeWorld((10.0, 10.0), rectangles=[(cx, cy, cx + 0.5, cy + 0.5)])
        truth = Truth(world, robot=RobotModel(footprint=BOX, omega_max=1.0, alpha_max=100.0))
        s = initial_state(truth, (5.0, 5.0, 0.0))
        for _ in range(10):  # half a radian: the corner passes 50 degrees at 0.29 rad
            s = step(truth, s, Twist(0.0, 0.0, 1.0))
        assert s.contact == hit


def test_fits_a_gap_only_when_turned():
    # a 0.5 m gap in a wall across the way: the 0.6 x 0.4 box passes lengthwise (heading
    # along the way), not broadside, though a disc of its inscribed radius (0.2) would pass
    world = ShapeWorld((10.0, 10.0), rectangles=[(0.0, 4.0, 4.75, 4.2), (5.25, 4.0, 10.0, 4.2)])
    robot = RobotModel(kind="holonomic", footprint=BOX, v_max=1.0, a_max=100.0)
    assert robot.inscribed_radius == pytest.approx(0.2)
    truth = Truth(world, robot=robot)
    for yaw, command, hit in (
        (math.pi / 2, Twist(1.0, 0.0, 0.0), ""),
        (0.0, Twist(0.0, 1.0, 0.0), "static"),
    ):
        s = initial_state(truth, (5.0, 3.0, yaw))
        for _ in range(60):  # 3 s at 1 m/s along +y: through the wall at y = 4 .. 4.2
            s = step(truth, s, command)
            if s.contact:
                break
        assert s.contact == hit
        assert s.pose[1] == pytest.approx(6.0 if not hit else 4.0 - 0.2, abs=1e-5)


def test_clearance_of_a_footprint_to_grid_cells_and_inside():
    occ = np.zeros((40, 40), dtype=bool)
    occ[20, 20] = True  # the cell [1.0, 1.05] x [0.95, 1.0] (row 20 from the top at 2 m)
    world = GridWorld(OccupancyGrid(occ, 0.05))
    w = world.arrays
    v = np.array(BOX)
    buf = part_buffer(w)
    # the robot's centre 0.4 m left of the cell's left side, heading +x: the front edge
    # at 0.9, so 0.1 m of gap
    assert footprint_clearance(w, v, 0.6, 0.975, 0.0, np.inf, buf) == pytest.approx(0.1)
    # the cell wholly inside the footprint: a contact though no edge meets it
    assert footprint_clearance(w, v, 1.025, 0.975, 0.0, np.inf, buf) == 0.0
    # turned a quarter, the front edge is 0.2 from the centre: 0.2 m of gap
    assert footprint_clearance(w, v, 0.6, 0.975, math.pi / 2, np.inf, buf) == pytest.approx(0.2)


def test_free_arc_and_stops_clear_check_the_turning_polygon():
    from iapf.online.controllers.points import free_arc, point_grid, stops_clear

    v = np.array(BOX)
    g = point_grid(np.array([[2.0, 0.0]]), 0.0, 0.0, 3.0, CORNER + 0.2)
    # the front edge (0.3 ahead) comes within 0.1 of the hit at x = 1.6 (+- one step)
    assert free_arc(g, 0.0, 0.0, 0.0, 0.0, 3.0, 0.2 + 0.1, 0.01, v, 0.2, 0.0) == pytest.approx(
        1.6, abs=0.011
    )
    # moving sideways (the body turned a quarter from the way): the side, 0.2 ahead
    assert free_arc(g, 0.0, 0.0, 0.0, 0.0, 3.0, 0.3, 0.01, v, 0.2, math.pi / 2) == pytest.approx(
        1.7, abs=0.011
    )
    # turning in place beside a post near the corner's circle is unsafe; a disc would not care
    post = np.array([[0.0, 0.3]])  # 0.1 above the long side, within the corner's 0.36 circle
    g = point_grid(post, 0.0, 0.0, 3.0, CORNER + 0.2)
    lim = RobotModel(omega_max=2.0, alpha_max=100.0).limits()
    # 2 rad/s for 0.5 s: the corner (33.7 degrees up) sweeps past the post at 90 degrees
    turning = stops_clear(g, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.5, 1.0, lim, 0.25, 0.01, v, 0.2)
    assert turning == (False, 0.2)  # the corner met the post: a gap of 0, plus the radius
    still = stops_clear(g, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 1.0, lim, 0.25, 0.01, v, 0.2)
    assert still == (True, pytest.approx(0.3))  # standing still: 0.1 of gap
    disc = stops_clear(g, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.5, 1.0, lim, 0.25, 0.01, DISC, 0.0)
    assert disc == (True, pytest.approx(0.3))  # a disc turns freely


DISC = np.empty((0, 2))


def test_rpp_and_dwa_refuse_what_only_the_polygon_hits():
    from iapf.online.controllers.dwa import _gap
    from iapf.online.controllers.points import distance_grid
    from iapf.online.controllers.rpp import _collides

    v = np.array(BOX)
    post = np.array([[0.55, 0.0]])  # 0.25 ahead of the front edge, outside a 0.2 disc's way
    # 0.3 m forward: the front edge (0.3) passes 0.55; a disc of the inscribed 0.2 would not
    assert _collides(post, CORNER, np.zeros(3), 1.0, 0.0, 0.0, 0.3, 0.05, v)
    assert not _collides(post, 0.2, np.zeros(3), 1.0, 0.0, 0.0, 0.3, 0.05, DISC)
    g = distance_grid(post, 0.0, 0.0, 2.0, CORNER + 0.5)
    assert _gap(g, v, CORNER, 0.0, 0.0, 1.0, 0.0) == pytest.approx(0.25)  # from the front edge
    assert _gap(g, v, CORNER, 0.0, 0.0, 0.0, 1.0) == pytest.approx(0.35)  # turned: the side
    assert _gap(g, DISC, 0.2, 0.0, 0.0, 1.0, 0.0) == pytest.approx(0.35)  # a disc of 0.2


def test_planning_prefers_the_circumscribed_radius_then_the_inscribed():
    from iapf.online.planning import PlanningConfig, plan_path

    occ = np.zeros((40, 40), dtype=bool)  # 4 x 4 m at 0.1 m; row 0 on top
    occ[:, 20] = True  # a wall at x in [2.0, 2.1] ...
    occ[40 - 16 : 40 - 6, 20] = False  # ... with a 1 m gap at y in [0.6, 1.6]
    occ[40 - 38 : 40 - 24, 20] = False  # ... and a 1.4 m one at y in [2.4, 3.8]
    grid = OccupancyGrid(occ, 0.1)
    start, goal = np.array([1.05, 1.05]), np.array([3.05, 1.05])
    cfg = PlanningConfig(margin=0.1)
    # the padded Jackal: 0.265 + 0.1 fits the narrow gap, 0.408 + 0.1 only the wide one
    disc = plan_path(grid, start, goal, 0.265, cfg)
    box = plan_path(grid, start, goal, 0.265, cfg, outer=0.408)
    assert disc is not None and box is not None
    assert disc[:, 1].max() < 1.6 and box[:, 1].max() > 2.4
    # where the wide way is closed too, the inscribed radius plans through the narrow gap
    occ = occ.copy()
    occ[40 - 38 : 40 - 24, 20] = True
    narrow = plan_path(OccupancyGrid(occ, 0.1), start, goal, 0.265, cfg, outer=0.408)
    assert narrow is not None and narrow[:, 1].max() < 1.6


def test_the_laser_sees_from_its_mount_and_the_scan_says_where():
    from iapf.online.laser import Laser, sense
    from iapf.online.messages import scan_points

    world = ShapeWorld((10.0, 4.0)).arrays
    laser = Laser(beams=3, fov=math.pi, noise=0.0, mount_x=0.5, mount_y=0.25)
    scan = sense(world, np.empty((0, 3)), np.array([2.0, 2.0, 0.0]), laser, seed=0, step=0, time=0)
    assert scan.ranges.tolist() == [2.25, 7.5, 1.75]  # right wall, ahead, left wall
    assert scan.origin == (0.5, 0.25, 0.0)
    assert scan_points(scan, np.array([2.0, 2.0, 0.0])).tolist() == [
        [2.5, 0.0],
        [10.0, 2.25],
        [2.5, 4.0],
    ]
