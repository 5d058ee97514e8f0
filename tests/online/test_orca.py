"""The ORCA solver against the published method's behaviour (iapf.online.orca)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from iapf.online.orca import agent_line, linear_program, orca_velocity, reciprocal_velocities

NONE = np.empty((0, 3))
# CrowdNav's ORCA: neighbours within 10 m, at most 10, horizons of 5 s
CROWDNAV = (10.0, 10, 5.0)


def _walk(agents, goals, seconds, dt=0.1, speed=1.0):
    """RVO2's loop: every agent's velocity from the others' present ones, then move."""
    agents = np.array(agents, dtype=np.float64)
    track = [agents[:, :2].copy()]
    for _ in range(round(seconds / dt)):
        d = goals - agents[:, :2]
        n = np.hypot(d[:, 0], d[:, 1])[:, None]
        pref = np.where(n > speed, d / np.maximum(n, 1e-12) * speed, d)
        v = reciprocal_velocities(agents, np.full(len(agents), speed), pref, *CROWDNAV, dt)
        agents[:, 2:4] = v
        agents[:, :2] += v * dt
        track.append(agents[:, :2].copy())
    return np.array(track), agents


def test_an_agent_alone_goes_straight_at_its_largest_speed():
    vx, vy = orca_velocity(
        1.0, 2.0, 0.0, 0.0, 0.3, 1.0, 3.0, 4.0, np.empty((0, 5)), -1, NONE, 10.0, 10, 5.0, 5.0, 0.1
    )
    assert (vx, vy) == pytest.approx((0.6, 0.8), abs=1e-15)  # the preferred 5 m/s, capped
    track, _ = _walk([[0.0, 0.0, 0.0, 0.0, 0.3]], np.array([[8.0, 0.0]]), 5.0)
    assert track[:, 0, 1].tolist() == [0.0] * len(track)
    assert np.diff(track[:, 0, 0]) == pytest.approx([0.1] * 50)


def test_two_agents_head_on_pass_each_other_reciprocally():
    # 0.1 m off the same line: perfectly head on, ORCA's two half-planes are parallel to
    # the line and both agents only slow down (RVO2 too, without its examples' noise)
    start = [[0.0, 0.0, 0.0, 0.0, 0.3], [10.0, 0.1, 0.0, 0.0, 0.3]]
    goals = np.array([[10.0, 0.0], [0.0, 0.1]])
    track, end = _walk(start, goals, 14.0)
    a, b = track[:, 0], track[:, 1]
    gap = np.hypot(*(a - b).T) - 0.6
    assert gap.min() > 0.0  # never in contact
    assert gap.min() < 0.1  # ... and not by a detour: within 0.1 m as they pass
    # each took half the avoidance: the motion is point-symmetric about the middle
    assert np.abs((a + b) - (a[0] + b[0])).max() < 1e-9
    assert np.abs(a[:, 1]).max() > 0.2  # a real deviation, the same for both
    assert a[:, 1].min() < -0.2 and b[:, 1].max() > 0.3  # to opposite sides
    assert end[:, :2] == pytest.approx(goals, abs=0.05)  # both arrive


def test_an_agent_yields_half_to_one_that_does_not_move():
    # the other is an agent at rest with no wish to move: each is trusted with half, so
    # the walker deviates less than it would around a static disc of the same size
    walker = (0.0, 0.0, 1.0, 0.0, 0.3)
    other = np.array([[3.0, 0.05, 0.0, 0.0, 0.3]])
    reciprocal = orca_velocity(*walker, 1.0, 1.0, 0.0, other, -1, NONE, *CROWDNAV, 5.0, 0.1)
    static = orca_velocity(
        *walker,
        1.0,
        1.0,
        0.0,
        np.empty((0, 5)),
        -1,
        np.array([[3.0, 0.05, 0.3]]),
        *CROWDNAV,
        5.0,
        0.1,
    )
    assert reciprocal[1] < 0.0 and static[1] < reciprocal[1]  # both turn right, alone more


def test_a_static_point_is_never_reached():
    pos, vel = np.array([0.0, 0.0]), np.zeros(2)
    post = np.array([[3.0, 0.02, 0.0]])  # a point nearly on the way to (6, 0)
    dist = []
    for _ in range(100):
        d = np.array([6.0, 0.0]) - pos
        pref = d / max(np.hypot(*d), 1.0)
        vel = np.array(
            orca_velocity(
                *pos, *vel, 0.3, 1.0, *pref, np.empty((0, 5)), -1, post, *CROWDNAV, 5.0, 0.1
            )
        )
        pos = pos + vel * 0.1
        dist.append(math.hypot(pos[0] - 3.0, pos[1] - 0.02))
    assert min(dist) > 0.3  # round it, never touching
    assert pos == pytest.approx([6.0, 0.0], abs=0.1)


def test_the_half_plane_of_two_discs_closing_fast():
    ux, uy, dx, dy = agent_line(1.0, 0.0, 0.8, 0.0, 0.5, 1.0, 0.1, 0.5)
    assert (ux, uy, dx, dy) == pytest.approx((-0.3, 0.0, 0.0, 1.0))
    # already overlapping: separate within one time step (the cut-off circle of 1 / dt)
    ux, uy, _, _ = agent_line(0.4, 0.0, 0.0, 0.0, 0.6, 5.0, 0.25, 0.5)
    assert (ux, uy) == pytest.approx((-(0.6 - 0.4) / 0.25, 0.0))


def test_the_fallback_minimises_the_largest_violation():
    # vx <= -0.5 and vx >= 0.5 leave no velocity: the least violating one is vx = 0
    lines = np.array([[-0.5, 0.0, 0.0, 1.0], [0.5, 0.0, 0.0, -1.0]])
    vx, vy, feasible = linear_program(lines, 2, 0, 1.0, 1.0, 0.0)
    assert not feasible and vx == pytest.approx(0.0, abs=1e-12) and abs(vy) <= 1.0
    # an obstacle's line stays hard: with the first line an obstacle's, vx <= -0.5
    vx, _, feasible = linear_program(lines, 2, 1, 1.0, 1.0, 0.0)
    assert not feasible and vx <= -0.5 + 1e-12


def test_a_dense_crowd_leaves_a_finite_velocity():
    # eight agents in a ring touching the agent's disc, all walking at it
    angles = np.arange(8) * math.pi / 4
    ring = np.column_stack(
        [0.58 * np.cos(angles), 0.58 * np.sin(angles), -np.cos(angles), -np.sin(angles)]
    )
    ring = np.column_stack([ring, np.full(8, 0.3)])
    lines_fail = []
    for pref in ((1.0, 0.0), (0.0, 0.0)):
        vx, vy = orca_velocity(
            0.0, 0.0, 0.0, 0.0, 0.3, 1.0, *pref, ring, -1, NONE, *CROWDNAV, 5.0, 0.1
        )
        assert math.isfinite(vx) and math.isfinite(vy) and math.hypot(vx, vy) <= 1.0 + 1e-12
        lines_fail.append((vx, vy))
    # the ring is symmetric: the least violating velocity is to stand still
    assert lines_fail[1] == pytest.approx((0.0, 0.0), abs=1e-9)


def test_only_the_nearest_neighbours_count():
    walker = (0.0, 0.0, 1.0, 0.0, 0.3)
    near = np.array([[9.0, 0.0, -1.0, 0.0, 0.3]])
    beyond = np.array([[11.0, 0.0, -1.0, 0.0, 0.3]])  # beyond neighbor_dist 10 m
    alone = orca_velocity(*walker, 1.0, 1.0, 0.0, beyond, -1, NONE, *CROWDNAV, 5.0, 0.1)
    assert alone == (1.0, 0.0)
    seen = orca_velocity(*walker, 1.0, 1.0, 0.0, near, -1, NONE, *CROWDNAV, 5.0, 0.1)
    assert seen != (1.0, 0.0)
    both = np.vstack([near, np.array([[0.0, 5.0, 0.0, 0.0, 0.3]])])
    # one neighbour at most: the nearer one (at 5 m, standing aside) hides the other
    one = orca_velocity(*walker, 1.0, 1.0, 0.0, both, -1, NONE, 10.0, 1, 5.0, 5.0, 0.1)
    assert one == (1.0, 0.0)
    # the agent's own row is skipped
    me = np.array([[0.0, 0.0, 1.0, 0.0, 0.3]])
    assert orca_velocity(*walker, 1.0, 1.0, 0.0, me, 0, NONE, *CROWDNAV, 5.0, 0.1) == (1.0, 0.0)


def test_the_velocities_of_rvo2_itself():
    """RVO2's own velocities (tools/rvo2_reference.py: 100 seeded scenes, a third of them
    crowded) after one step with CrowdNav's parameters; RVO2 computes in float32."""
    data = json.loads((Path(__file__).parents[1] / "data" / "rvo2" / "reference.json").read_text())
    errors = []
    for scene in data["scenes"]:
        a = np.array(scene["agents"], dtype=np.float32).astype(np.float64)
        ours = reciprocal_velocities(
            np.ascontiguousarray(a[:, :5]),
            np.ones(len(a)),
            np.ascontiguousarray(a[:, 5:]),
            *CROWDNAV,
            data["meta"]["time_step"],
        )
        theirs = np.array(scene["velocity"], dtype=np.float32).astype(np.float64)
        errors.append(np.hypot(*(ours - theirs).T))
    e = np.concatenate(errors)
    assert len(e) == 694
    assert e.max() < 1e-3  # float32 against float64, where two lines are nearly parallel
    assert (e < 1e-5).mean() >= 0.99
