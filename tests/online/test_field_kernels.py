"""The compiled per-step parts of the field controllers and of give_way answer what the
numpy expressions they replace answer, bit for bit."""

import numpy as np
import pytest

from iapf.online.controllers.field_kernels import nearest_obstacles
from iapf.online.controllers.give_way_kernels import judge, reachable


def _numpy_nearest(found, pos, rad, margin, x, y, reach, slots):
    if len(pos) and len(found):
        d = np.hypot(found[:, None, 1] - pos[None, :, 0], found[:, None, 2] - pos[None, :, 1])
        on = ((d <= rad[None, :] + margin) & (found[:, None, 5] <= 2 * rad + 2 * margin)).any(1)
        found = found[~on]
    q = found[:, 1:3]
    dist = np.hypot(q[:, 0] - x, q[:, 1] - y)
    near = np.flatnonzero(dist <= reach)
    near = near[np.argsort(dist[near], kind="stable")[:slots]]
    near.sort()
    return dist[near], q[near, 0], q[near, 1]


@pytest.mark.parametrize("seed", range(6))
def test_nearest_obstacles_as_numpy(seed):
    rng = np.random.default_rng(seed)
    k = int(rng.integers(0, 120))
    found = rng.normal(size=(k, 6)) * 2.0
    found[:, 5] = np.abs(found[:, 5]) * 0.3
    found[: k // 4, 1:3] = np.round(found[: k // 4, 1:3], 1)  # equal distances: ties
    n = int(rng.integers(0, 8))
    pos, rad = rng.normal(size=(n, 2)) * 2.0, np.full(n, 0.3)
    for slots in (3, 64):
        got = nearest_obstacles(found, pos, rad, 0.15, 0.1, -0.2, 2.5, slots)
        want = _numpy_nearest(found, pos, rad, 0.15, 0.1, -0.2, 2.5, slots)
        for g, w in zip(got, want, strict=True):
            assert g.tobytes() == w.tobytes()


def test_reachable_and_judge_as_numpy():
    rng = np.random.default_rng(7)
    pos, vel = rng.normal(size=(12, 2)) * 5.0, rng.normal(size=(12, 2))
    cov = rng.normal(size=(12, 4, 4)) * 0.1
    rad = np.full(12, 0.3)
    near = np.hypot(pos[:, 0] - 0.5, pos[:, 1] - 0.2) - rad - 0.4 - 0.05
    drift = np.hypot(vel[:, 0], vel[:, 1]) + 1.0 * np.sqrt(np.abs(cov[:, 2, 2] + cov[:, 3, 3]))
    want = near <= (1.0 + drift) * 2 * 0.8 + 1.0 * np.sqrt(np.abs(cov[:, 0, 0] + cov[:, 1, 1]))
    assert reachable(pos, vel, cov, rad, 0.5, 0.2, 0.4, 0.05, 1.0, 0.8, 1.0).tolist() == (
        want.tolist()
    )
    times = np.abs(rng.normal(size=(9, 2))) * 3.0
    times[::3, 0] = np.inf
    options = rng.normal(size=(9, 3))
    speed = np.maximum(np.hypot(options[:, 0], options[:, 1]), 0.4)
    walls = times[:, 1] / (speed / (2 * 1.5) + 0.05)
    late = np.minimum(times[:, 0] / 2.0, walls)
    ok, got_late, got_walls = judge(times, options, 0.4, 1.5, 0.05, 2.0)
    assert got_late.tobytes() == late.tobytes()
    assert ok.tolist() == (late >= 1.0).tolist() and got_walls.tolist() == (walls >= 1).tolist()
