"""The laser people tracker on scans cast by the laser at hand-placed discs: a walker's
velocity, a walker behind a pillar, a post that never walks, two who cross, a track that
times out; and the assignment against scipy's."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from iapf.errors import ParameterError
from iapf.online.assignment import assign, assign_gated
from iapf.online.laser import Laser, sense
from iapf.online.tracking import PeopleTracker, TrackerParams, cv_process_noise
from iapf.world.shapes import ShapeWorld

DT = 0.05
ROBOT = np.array([2.0, 10.0, 0.0])  # facing +x


def _scan(world, people, k, pose=ROBOT, laser=None):
    discs = np.asarray(people, dtype=np.float64).reshape(-1, 3)
    return sense(world.arrays, discs, pose, laser or Laser(), seed=3, step=k, time=DT * k)


def test_a_walker_at_constant_velocity_is_estimated_within_centimetres_per_second():
    world, tracker = ShapeWorld((20.0, 20.0)), PeopleTracker()
    history = []
    for k in range(100):
        t = tracker.update(ROBOT, _scan(world, [(7.0, 7.0 + 1.2 * DT * k * 0.5, 0.25)], k))
        history.append(t)
        if k == 0:
            born = tracker.cov[0].copy()  # the first scan starts a tentative track
    first = next(i for i, t in enumerate(history) if len(t))
    assert 3 <= first <= 25  # confirmed, then seen to walk 0.4 m: a few scans, not the first
    assert all(len(t) == 1 and t.ids[0] == history[first].ids[0] for t in history[first:])
    end = history[-1]
    assert end.velocity[0] == pytest.approx([0.0, 0.6], abs=0.04)
    assert end.position[0] == pytest.approx([7.0, 7.0 + 0.6 * DT * 99], abs=0.03)
    assert end.radius[0] == pytest.approx(0.25, abs=0.05)
    assert end.time == pytest.approx(DT * 99)
    cov0, cov1 = history[first].covariance[0], end.covariance[0]
    assert born[2, 2] == born[3, 3] == 1.5**2  # a newborn's speed is unknown
    assert np.trace(cov1[2:, 2:]) < 0.05 * np.trace(born[2:, 2:])  # the velocity settles
    assert np.trace(cov1) <= np.trace(cov0) + 1e-12
    assert np.all(np.linalg.eigvalsh(cov1) > 0) and np.allclose(cov1, cov1.T)


def test_a_walker_hidden_behind_a_pillar_keeps_its_track_and_its_covariance_grows():
    pillar = ShapeWorld((20.0, 20.0), rectangles=[(5.75, 9.75, 6.25, 10.25)])
    tracker, seen = PeopleTracker(), []
    for k in range(120):  # along x = 10 at 1 m/s, behind the pillar around y = 10
        t = tracker.update(ROBOT, _scan(pillar, [(10.0, 7.5 + DT * k, 0.25)], k))
        seen.append(t)
    hidden = [k for k in range(120) if np.isinf(_hits_near(pillar, k)).all()]
    assert len(hidden) >= 10  # the pillar hides the walker for half a second and more
    ids = {int(t.ids[0]) for t in seen[hidden[0] - 5 :] if len(t)}
    assert ids == {int(seen[hidden[0] - 1].ids[0])}  # one id before, through and after
    assert all(len(seen[k]) == 1 for k in hidden)  # reported while hidden: predicted
    var = [np.trace(seen[k].covariance[0, :2, :2]) for k in hidden]
    assert all(b > a for a, b in zip(var, var[1:], strict=False))
    mid = seen[hidden[len(hidden) // 2]]
    truth_y = 7.5 + DT * hidden[len(hidden) // 2]
    assert mid.position[0] == pytest.approx([10.0, truth_y], abs=0.1)


def _hits_near(world, k):
    """The ranges of the beams that would hit the walker of the pillar test at step ``k``."""
    scan = _scan(world, [(10.0, 7.5 + DT * k, 0.25)], k, laser=Laser(noise=0.0))
    empty = _scan(world, [], k, laser=Laser(noise=0.0))
    return np.where(scan.ranges < empty.ranges - 1e-6, scan.ranges, np.inf)


def test_posts_seen_by_a_robot_driving_past_never_become_people():
    posts = [(5.0, 9.0, 0.1), (7.0, 11.2, 0.15), (9.0, 9.4, 0.08), (11.0, 10.8, 0.3)]
    world, tracker = ShapeWorld((20.0, 20.0)), PeopleTracker()
    for k in range(160):  # at 1 m/s along y = 10, turning slowly
        pose = np.array([1.0 + DT * k, 10.0, 0.3 * np.sin(0.1 * k)])
        assert len(tracker.update(pose, _scan(world, posts, k, pose=pose))) == 0
    assert tracker.count >= 3  # they are followed, as static tracks


def test_two_people_who_cross_keep_their_ids():
    world, tracker = ShapeWorld((20.0, 20.0)), PeopleTracker()
    a0, va = np.array([5.0, 8.0]), np.array([0.7, 0.7])
    b0, vb = np.array([9.0, 8.8]), np.array([-0.7, 0.7])  # 0.8 m apart where they cross
    first = None
    for k in range(100):
        a, b = a0 + va * DT * k, b0 + vb * DT * k
        t = tracker.update(ROBOT, _scan(world, [(*a, 0.25), (*b, 0.25)], k))
        if len(t) == 2:
            near_a = int(t.ids[np.argmin(np.hypot(*(t.position - a).T))])
            near_b = int(t.ids[np.argmin(np.hypot(*(t.position - b).T))])
            assert near_a != near_b
            if first is None:
                first = (near_a, near_b)
            assert (near_a, near_b) == first, k
            np.testing.assert_allclose(t.velocity[t.ids == near_a][0], va, atol=0.25)
    assert first is not None


def test_a_track_is_kept_for_the_timeout_then_dropped():
    world = ShapeWorld((20.0, 20.0))
    tracker = PeopleTracker(TrackerParams(timeout=0.5))
    for k in range(40):
        t = tracker.update(ROBOT, _scan(world, [(6.0, 8.0 + DT * k, 0.25)], k))
    assert len(t) == 1
    gone = 39  # the walker is seen last at step 39 (1.95 s)
    for k in range(40, 60):
        t = tracker.update(ROBOT, _scan(world, [], k))
        assert len(t) == (1 if DT * (k - gone) <= 0.5 + 1e-9 else 0), k
        if len(t):  # predicted along its way
            assert t.position[0, 1] == pytest.approx(8.0 + DT * k, abs=0.05)
    assert tracker.count == 0


def test_a_walker_who_goes_behind_a_270_degree_laser_is_kept_longer_than_one_who_vanishes():
    world, pose = ShapeWorld((20.0, 20.0)), np.array([10.0, 10.0, 0.0])  # facing +x
    params = TrackerParams(timeout=0.5, hidden_timeout=2.0)
    walk = PeopleTracker(params)  # walks -y along x = 9, 1 m behind the robot, at 1 m/s

    def at(k):
        return [(9.0, 13.0 - DT * k, 0.25)]

    steps = range(100)
    kept = [len(walk.update(pose, _scan(world, at(k), k, pose))) for k in steps]
    unseen = [
        k
        for k in steps
        if np.array_equal(_scan(world, at(k), k, pose).ranges, _scan(world, [], k, pose).ranges)
    ]
    gone = unseen[0]  # past 135 degrees off the heading, radius and all: out of sight
    back = next(k for k in range(gone, 100) if k not in unseen)  # in sight again at -135
    assert 44 <= gone <= 50 and unseen[: back - gone] == list(range(gone, back)) and back > 70
    assert kept[gone - 1] == 1  # a person, seen walking
    # kept while it comes nearer, unseen: until it passes closest (y = 10, step 60), then
    # it walks away, and the timeout of one seen to vanish applies (long past by then)
    assert kept[gone:61] == [1] * (61 - gone) and kept[62:back] == [0] * (back - 62)
    # the same walker vanishing in plain view is dropped after the timeout
    gone = PeopleTracker(params)
    for k in range(40):
        t = gone.update(ROBOT, _scan(world, [(6.0, 8.0 + DT * k, 0.25)], k))
    assert len(t) == 1
    left = [len(gone.update(ROBOT, _scan(world, [], k))) for k in range(40, 60)]
    assert left == [1] * 10 + [0] * 10


def test_the_assignment_is_scipys_least_cost_one():
    rng = np.random.default_rng(5)
    for n, m in [(1, 1), (3, 5), (5, 3), (8, 8), (12, 7), (0, 4), (4, 0)]:
        cost = rng.uniform(0, 10, (n, m))
        got = assign(cost)
        rows, cols = linear_sum_assignment(cost)
        want = np.full(n, -1)
        want[rows] = cols
        assert got.tolist() == want.tolist()


def test_the_process_noise_is_the_white_acceleration_model():
    q = cv_process_noise(0.1, 2.0)
    assert q[0, 0] == pytest.approx(2.0 * 0.1**3 / 3) and q[1, 3] == pytest.approx(0.01)
    assert q[3, 3] == pytest.approx(0.2) and q[0, 1] == 0.0 and np.allclose(q, q.T)


def test_tracker_parameters_are_checked_by_name():
    with pytest.raises(ParameterError, match=r"tracker.timeout must lie in \[0, 60\] s"):
        TrackerParams(timeout=-1.0)


def test_the_gated_assignment_is_scipys_with_the_pairs_outside_the_gate_forbidden():
    rng = np.random.default_rng(8)
    for n, m in [(6, 9), (9, 6), (12, 12), (3, 1)]:
        cost = rng.uniform(0, 10, (n, m))
        cost[rng.uniform(size=(n, m)) < 0.7] = 1e12  # most pairs outside the gate
        got = assign_gated(cost, 9.21)
        big = np.where(cost <= 9.21, cost, 1e6)  # forbidden, but a pair must not be forced
        padded = np.block([[big, np.full((n, n), 1e5)], [np.full((m, m), 1e5), np.zeros((m, n))]])
        rows, cols = linear_sum_assignment(padded)
        want = np.full(n, -1)
        for r, c in zip(rows, cols, strict=True):
            if r < n and c < m:
                want[r] = c
        assert got.tolist() == want.tolist()


def test_barns_cylinders_never_become_people_and_would_without_the_walk_required():
    from pathlib import Path

    from iapf.experiments.driving import online_problem
    from iapf.experiments.suites import parse_suite
    from iapf.online.drive import drive
    from iapf.online.messages import Scan

    barn = Path(__file__).parents[1] / "data" / "barn"
    problem = next(q for q in parse_suite(f"barn:{barn}") if q.name == "world_4")
    sc, _ = online_problem(problem, {"preset": "disc"}, {})  # the folder's disc
    res = drive(sc, "iapf", record=True, goal_tolerance=1.0, time_limit=20.0)
    tr = res.trajectory
    assert res.status.value == "reached" and not any(len(t) for t in tr.tracks)
    a = tr.scan_angles
    scans = [
        Scan(a[0], a[-1], a[1] - a[0], *tr.scan_range, tr.scans[i], time=float(tr.time[i]))
        for i in range(len(tr))
    ]
    # the same scans again, with no walk asked for and no speed limit to a jump: clusters
    # of cylinders that slide as the robot's view changes, or a lost track that takes up
    # another cylinder's cluster, pass for people
    loose = PeopleTracker(TrackerParams(min_travel=0.0, max_speed=100.0))
    assert sum(len(loose.update(tr.pose[i], s)) for i, s in enumerate(scans)) > 50
