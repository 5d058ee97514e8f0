"""The robot's own map: marking by hits, clearing along rays (iapf.online.belief)."""

import math

import numpy as np

from iapf.online.belief import FREE, OCCUPIED, UNKNOWN, BeliefMap
from iapf.online.messages import Scan
from iapf.world.grid import OccupancyGrid


def _grid(art: str) -> np.ndarray:
    return np.array([[c == "#" for c in row] for row in art.split()], bool)


def _scan(ranges, angle_min=0.0, inc=1.0):
    r = np.array(ranges, float)
    return Scan(angle_min, angle_min + inc * (len(r) - 1), inc, 0.05, 8.0, r)


def test_a_hit_marks_its_cell_and_the_ray_clears_up_to_a_cell_short():
    b = BeliefMap((3, 8), 1.0, (0.0, 0.0))
    b.update(np.array([0.5, 1.5, 0.0]), _scan([5.2]))
    assert b.cells[1].tolist() == [FREE] * 5 + [OCCUPIED, UNKNOWN, UNKNOWN]
    assert (b.cells[[0, 2]] == UNKNOWN).all()


def test_a_beam_that_hits_nothing_clears_to_its_range():
    b = BeliefMap((1, 12), 1.0, (0.0, 0.0), clear_range=20.0)
    b.update(np.array([0.5, 0.5, 0.0]), _scan([math.inf]))
    assert b.cells[0].tolist() == [FREE] * 9 + [UNKNOWN] * 3  # range_max 8 m: x < 8.5


def test_a_person_who_walked_away_is_cleared_and_a_map_only_obstacle_too():
    prior = OccupancyGrid(
        _grid("""
        ........
        ...#....
        ........
    """),
        1.0,
    )
    b = BeliefMap((3, 8), 1.0, (0.0, 0.0), prior)
    assert b.cells[1, 3] == OCCUPIED
    b.update(np.array([0.5, 1.5, 0.0]), _scan([2.5]))  # someone at x = 3 ... marked
    assert b.cells[1, 3] == OCCUPIED
    b.update(np.array([0.5, 1.5, 0.0]), _scan([6.5]))  # ... gone: the ray passes
    assert b.cells[1, 3] == FREE and b.cells[1, 7] == OCCUPIED


def test_hits_of_one_scan_are_not_cleared_by_its_other_beams():
    b = BeliefMap((9, 9), 0.5, (0.0, 0.0))
    # two beams: a short one hits at (2.25, 2.25); a long one passes just by it
    pose = np.array([0.25, 0.25, 0.0])
    a = math.atan2(2.0, 2.0)
    b.update(pose, _scan([math.hypot(2.0, 2.0), 4.0], angle_min=a, inc=0.01))
    hit = b.occupancy().xy_to_rc([2.25, 2.25])
    assert b.cells[hit[0], hit[1]] == OCCUPIED


def test_occupancy_treats_unknown_as_free_unless_told():
    b = BeliefMap((2, 2), 1.0, (0.0, 0.0))
    assert not b.occupancy().occupied.any()
    assert b.occupancy(unknown_is_free=False).occupied.all()


def test_reset_forgets_the_scans_and_keeps_the_prior():
    prior = OccupancyGrid(_grid("........\n...#....\n........"), 1.0)
    b = BeliefMap((3, 8), 1.0, (0.0, 0.0), prior)
    start = b.cells.copy()
    b.update(np.array([0.5, 0.5, 0.0]), _scan([5.2]))
    assert not np.array_equal(b.cells, start)
    b.reset()
    assert np.array_equal(b.cells, start)


def test_a_map_without_a_path_is_cleared_and_planned_again():
    from iapf.online.controllers import GoalChecker, ProgressChecker, make_controller
    from iapf.online.messages import Twist
    from iapf.online.navigator import Navigator
    from iapf.online.planning import PlanningConfig
    from iapf.online.robot import RobotModel

    b = BeliefMap((10, 20), 0.2, (0.0, 0.0))
    b.cells[:, 10] = OCCUPIED  # the marks of people who stood across the corridor
    nav = Navigator(
        b,
        make_controller("iapf", RobotModel(), 0.05),
        (3.5, 1.0),
        0.3,
        PlanningConfig(),
        GoalChecker(),
        ProgressChecker(),
    )
    nothing = Scan(-1.0, 1.0, 1.0, 0.05, 8.0, np.full(3, np.inf))
    cmd, end = nav.tick(np.array([0.5, 1.0, 0.0]), Twist(), nothing, 0.0)
    assert [e.kind for e in nav.events] == ["clear_map", "plan"]  # no path: cleared, planned
    assert nav.plan is not None and end is None and not (b.cells == OCCUPIED).any()


def _walled(n: int) -> OccupancyGrid:
    occ = np.zeros((n, n), bool)
    occ[[0, -1], :] = occ[:, [0, -1]] = True
    return OccupancyGrid(occ, 1.0)


def test_a_hit_on_a_grid_wall_marks_the_wall_cell_not_the_free_cell_before_it():
    # the beams end exactly on the boundary of the wall's cell: the wall is marked, in
    # every direction (a beam going -x or -y leaves the free cell as it enters the wall)
    b = BeliefMap((5, 5), 1.0, (0.0, 0.0))
    b.update(np.array([2.5, 2.5, 0.0]), _scan([1.5, 1.5, 1.5, 1.5], inc=math.pi / 2))
    assert b.cells.tolist() == [
        [UNKNOWN, UNKNOWN, OCCUPIED, UNKNOWN, UNKNOWN],
        [UNKNOWN, UNKNOWN, UNKNOWN, UNKNOWN, UNKNOWN],
        [OCCUPIED, UNKNOWN, FREE, UNKNOWN, OCCUPIED],
        [UNKNOWN, UNKNOWN, UNKNOWN, UNKNOWN, UNKNOWN],
        [UNKNOWN, UNKNOWN, OCCUPIED, UNKNOWN, UNKNOWN],
    ]


def test_noise_free_scans_of_a_walled_map_mark_only_the_walls():
    from iapf.online.laser import Laser, sense
    from iapf.world.gridworld import GridWorld

    truth = _walled(12)
    world = GridWorld(truth).arrays
    laser = Laser(noise=0.0)
    b = BeliefMap(truth.shape, 1.0, (0.0, 0.0), clear_range=20.0)
    for step, pose in enumerate([(1.5, 1.5, 0.3), (1.5, 10.5, -1.0), (6.2, 5.9, 2.0)]):
        scan = sense(world, np.empty((0, 3)), np.array(pose), laser, seed=0, step=step, time=0)
        b.update(np.array(pose), scan)
        assert not (b.cells[~truth.occupied] == OCCUPIED).any()  # the robot's cell included
    assert (b.cells[1:-1, 1:-1] == FREE).all()  # every free cell, those beside walls too
    corners = np.zeros_like(truth.occupied)
    corners[[0, 0, -1, -1], [0, -1, 0, -1]] = True
    assert (b.cells[truth.occupied & ~corners] == OCCUPIED).all()  # every wall but its corners


def test_the_robots_own_cell_is_never_marked():
    b = BeliefMap((3, 3), 1.0, (0.0, 0.0))
    b.update(np.array([1.5, 1.5, 0.0]), _scan([0.2, 1.2], inc=math.pi))  # a hit in its cell
    assert b.cells[1].tolist() == [OCCUPIED, FREE, UNKNOWN]


def test_a_skipped_beam_clears_up_to_its_hit_and_marks_nothing():
    # two beams, one on a tracked person: that one clears to a cell short of the person
    # and leaves the person's cell unknown; the other marks its wall
    b = BeliefMap((3, 8), 1.0, (0.0, 0.0))
    scan = _scan([5.2, 2.2], angle_min=0.0, inc=math.pi / 2)
    b.update(np.array([0.5, 0.5, 0.0]), scan, np.array([False, True]))
    assert b.cells[2].tolist() == [FREE] * 5 + [OCCUPIED, UNKNOWN, UNKNOWN]
    assert b.cells[:, 0].tolist() == [UNKNOWN, FREE, FREE]  # the person's cell: unmarked
    b.update(np.array([0.5, 0.5, 0.0]), scan)  # not skipped: the same hit marks
    assert b.cells[0, 0] == OCCUPIED
