"""Tests of iapf.field.forces: forces against hand-computed numbers and against the potentials.

Every expected number is worked out in a comment next to it. The finite-difference tests
build the potential of a robot near point and segment obstacles (``rho = |X - p| - radius``,
``grad = (X - p) / |X - p|``, with ``p`` the obstacle's nearest point) and check that the
forces are its negative gradient.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iapf.field.forces import (
    RHO_FLOOR,
    attraction,
    attractive_potential,
    classic_repulsion,
    classic_repulsive_potential,
    improved_repulsion,
    improved_repulsive_potential,
    redirect_tangential,
)


def vec(*v: float) -> np.ndarray:
    return np.array(v, dtype=np.float64)


# --------------------------------------------------------------------------------------
# attraction


def test_attraction_hand_computed() -> None:
    # xi=25, X=(1, 2), Xg=(4, 6): -25 * (1-4, 2-6) = -25 * (-3, -4) = (75, 100)
    assert attraction(vec(1, 2), vec(4, 6), 25.0).tolist() == [75.0, 100.0]
    # xi=2, X=(3, -1), Xg=(0, 0): -2 * (3, -1) = (-6, 2)
    assert attraction(vec(3, -1), vec(0, 0), 2.0).tolist() == [-6.0, 2.0]
    # at the goal the attraction vanishes
    assert attraction(vec(5, 5), vec(5, 5), 25.0).tolist() == [0.0, 0.0]


def test_attractive_potential_hand_computed() -> None:
    # xi=25, |X - Xg| = |(-3, -4)| = 5: 25 * 25 / 2 = 312.5
    assert attractive_potential(vec(1, 2), vec(4, 6), 25.0) == 312.5


# --------------------------------------------------------------------------------------
# classic (Khatib) repulsion


def test_classic_repulsion_hand_computed() -> None:
    rho = vec(0.5, 1.0, 0.25)
    grad = np.array([[0.6, 0.8], [1.0, 0.0], [0.0, -1.0]])
    f = classic_repulsion(rho, grad, 8.0, 1.5)
    # eta=8, rho0=1.5, rho=0.5: (1/0.5 - 1/1.5) / 0.5**2 = (2 - 2/3) * 4 = 16/3;
    #   * 8 = 128/3 = 42.666..., along (0.6, 0.8): (25.6, 34.1333...)
    # rho=1.0: (1 - 2/3) / 1 = 1/3; * 8 = 8/3, along (1, 0)
    # rho=0.25: (4 - 2/3) / 0.0625 = (10/3) * 16 = 160/3; * 8 = 1280/3, along (0, -1)
    expected = np.array([[128 / 3 * 0.6, 128 / 3 * 0.8], [8 / 3, 0.0], [0.0, -1280 / 3]])
    np.testing.assert_allclose(f, expected, rtol=1e-14, atol=0)


def test_classic_repulsion_exact_binary_values() -> None:
    # eta=8, rho0=2 (all numbers exact in binary):
    # rho=0.5: (2 - 0.5) / 0.25 = 6; * 8 = 48
    # rho=1:   (1 - 0.5) / 1 = 0.5; * 8 = 4
    # rho=0.25: (4 - 0.5) / 0.0625 = 56; * 8 = 448
    f = classic_repulsion(vec(0.5, 1.0, 0.25), np.array([[1.0, 0], [0, 1.0], [-1.0, 0]]), 8.0, 2.0)
    assert f.tolist() == [[48.0, 0.0], [0.0, 4.0], [-448.0, 0.0]]


def test_classic_repulsion_zero_at_and_beyond_rho0() -> None:
    grad = np.array([[1.0, 0.0], [0.0, 1.0], [0.6, 0.8]])
    # rho = rho0 exactly: 1/rho - 1/rho0 = 0; beyond: outside the influence zone
    f = classic_repulsion(vec(1.5, 1.5000001, 40.0), grad, 8.0, 1.5)
    assert f.tolist() == [[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]]
    assert classic_repulsive_potential(vec(1.5, 1.6, 40.0), 8.0, 1.5) == 0.0


def test_classic_repulsion_empty_and_shape() -> None:
    f = classic_repulsion(np.empty(0), np.empty((0, 2)), 8.0, 1.5)
    assert f.shape == (0, 2)
    assert classic_repulsive_potential(np.empty(0), 8.0, 1.5) == 0.0


def test_classic_repulsion_touching_is_finite() -> None:
    # rho = 0 is clamped to RHO_FLOOR, so the force is huge but finite
    f = classic_repulsion(vec(0.0), np.array([[1.0, 0.0]]), 8.0, 1.5)
    expected = 8.0 * (1 / RHO_FLOOR - 1 / 1.5) / RHO_FLOOR**2
    assert np.isfinite(f).all()
    assert f[0, 0] == pytest.approx(expected, rel=1e-12)
    assert f[0, 1] == 0.0


def test_classic_repulsive_potential_hand_computed() -> None:
    # eta=8, rho0=2: rho=0.5: (2 - 0.5)**2 = 2.25; rho=1: 0.25; rho=3: 0 -> 8/2 * 2.5 = 10
    assert classic_repulsive_potential(vec(0.5, 1.0, 3.0), 8.0, 2.0) == 10.0


# --------------------------------------------------------------------------------------
# improved repulsion, eq. 2 and eq. 3


def test_improved_repulsion_n2_hand_computed() -> None:
    # eta=8, rho=0.5, rho0=1.5, X - Xg = (1.2, 1.6) so rho_g = 2, n = 2
    # k = 1/rho - 1/rho0 = 2 - 2/3 = 4/3
    # eq. 2: eta * k / rho**2 * rho_g**n = 8 * (4/3) / 0.25 * 4 = 512/3 = 170.666..., along grad
    # eq. 3: (n/2) * eta * k**2 * rho_g**(n-1) = 1 * 8 * (16/9) * 2 = 256/9 = 28.444...,
    #        along -(X - Xg)/rho_g = (-0.6, -0.8): (-17.0666..., -22.7555...)
    x, g = vec(3.2, 2.6), vec(2.0, 1.0)
    grad = np.array([[-0.8, 0.6]])
    f1, f2 = improved_repulsion(vec(0.5), grad, x, g, 8.0, 1.5, 2.0)
    np.testing.assert_allclose(f1, [[-0.8 * 512 / 3, 0.6 * 512 / 3]], rtol=1e-14)
    np.testing.assert_allclose(f2, [[-0.6 * 256 / 9, -0.8 * 256 / 9]], rtol=1e-14)


def test_improved_repulsion_several_obstacles_hand_computed() -> None:
    # eta=8, rho0=2, X - Xg = (0, -4) so rho_g = 4, n = 2 (exact in binary)
    # obstacle 0: rho=1, k = 1 - 0.5 = 0.5
    #   eq. 2: 8 * 0.5 / 1 * 16 = 64 along (1, 0)
    #   eq. 3: 1 * 8 * 0.25 * 4 = 8 along -(0, -4)/4 = (0, 1)
    # obstacle 1: rho=0.5, k = 2 - 0.5 = 1.5
    #   eq. 2: 8 * 1.5 / 0.25 * 16 = 768 along (0, -1)
    #   eq. 3: 1 * 8 * 2.25 * 4 = 72 along (0, 1)
    # obstacle 2: rho=2.5 > rho0: nothing
    x, g = vec(1.0, 0.0), vec(1.0, 4.0)
    grad = np.array([[1.0, 0.0], [0.0, -1.0], [0.6, 0.8]])
    f1, f2 = improved_repulsion(vec(1.0, 0.5, 2.5), grad, x, g, 8.0, 2.0, 2.0)
    assert f1.tolist() == [[64.0, 0.0], [0.0, -768.0], [0.0, 0.0]]
    assert f2.tolist() == [[0.0, 8.0], [0.0, 72.0], [0.0, 0.0]]


def test_improved_repulsion_n0_is_classic_without_eq3() -> None:
    # n = 0: rho_g**0 = 1, so eq. 2 is Khatib's force, and eq. 3 has the factor n/2 = 0
    # eta=8, rho0=2, rho=0.5: 8 * 1.5 / 0.25 = 48 along grad
    grad = np.array([[0.0, 1.0]])
    f1, f2 = improved_repulsion(vec(0.5), grad, vec(7.0, 3.0), vec(1.0, -5.0), 8.0, 2.0, 0.0)
    assert f1.tolist() == [[0.0, 48.0]]
    assert f2.tolist() == [[0.0, 0.0]]
    np.testing.assert_array_equal(f1, classic_repulsion(vec(0.5), grad, 8.0, 2.0))


def test_improved_repulsion_n3_hand_computed() -> None:
    # eta=8, rho0=2, rho=1 (k = 0.5), X - Xg = (-2, 0) so rho_g = 2, n = 3
    # eq. 2: 8 * 0.5 / 1 * 2**3 = 32 along grad (0, 1)
    # eq. 3: (3/2) * 8 * 0.25 * 2**2 = 12 along -(X - Xg)/rho_g = (1, 0)
    f1, f2 = improved_repulsion(
        vec(1.0), np.array([[0.0, 1.0]]), vec(0.0, 0.0), vec(2.0, 0.0), 8.0, 2.0, 3.0
    )
    assert f1.tolist() == [[0.0, 32.0]]
    assert f2.tolist() == [[12.0, 0.0]]


def test_improved_repulsion_vanishes_at_the_goal() -> None:
    # the GNRON fix: both parts carry a power of rho_g, so at the goal both are zero
    f1, f2 = improved_repulsion(
        vec(0.3), np.array([[1.0, 0.0]]), vec(2.0, 2.0), vec(2.0, 2.0), 8.0, 1.5, 2.0
    )
    assert f1.tolist() == [[0.0, 0.0]]
    assert f2.tolist() == [[0.0, 0.0]]


def test_improved_repulsion_zero_beyond_rho0() -> None:
    grad = np.array([[1.0, 0.0], [0.0, 1.0]])
    f1, f2 = improved_repulsion(vec(1.5, 3.0), grad, vec(5.0, 0.0), vec(0.0, 0.0), 8.0, 1.5, 2.0)
    assert f1.tolist() == [[0.0, 0.0], [0.0, 0.0]]
    assert f2.tolist() == [[0.0, 0.0], [0.0, 0.0]]
    assert improved_repulsive_potential(vec(1.5, 3.0), vec(5.0, 0.0), vec(0, 0), 8, 1.5, 2) == 0


def test_improved_repulsive_potential_hand_computed() -> None:
    # eq. 1: eta/2 * (1/rho - 1/rho0)**2 * rho_g**n; eta=8, rho0=2, rho=1, rho_g=|(3,4)|=5, n=2
    # 4 * 0.25 * 25 = 25
    assert improved_repulsive_potential(vec(1.0), vec(3.0, 4.0), vec(0, 0), 8.0, 2.0, 2.0) == 25.0


# --------------------------------------------------------------------------------------
# forces = - gradient of potentials (central differences)

H = 1e-6


def _closest_on_segment(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = min(max(float((x - a) @ ab) / float(ab @ ab), 0.0), 1.0)
    return a + t * ab


def _rho_grad(
    x: np.ndarray, obstacles: list[tuple[np.ndarray, np.ndarray]], radius: float
) -> tuple[np.ndarray, np.ndarray]:
    """Distances from the robot's boundary and unit directions for point/segment obstacles.

    An obstacle is ``(a, b)``: a point when ``a == b``, else the segment ``a-b``.
    """
    rho, grad = [], []
    for a, b in obstacles:
        p = a if np.array_equal(a, b) else _closest_on_segment(x, a, b)
        d = x - p
        dist = math.hypot(d[0], d[1])
        rho.append(dist - radius)
        grad.append(d / dist)
    return np.array(rho), np.array(grad)


def _num_grad(u, x: np.ndarray) -> np.ndarray:
    e = np.eye(2)
    return np.array([(u(x + H * e[i]) - u(x - H * e[i])) / (2 * H) for i in range(2)])


def _assert_force_is_neg_gradient(force: np.ndarray, u, x: np.ndarray) -> None:
    expected = -_num_grad(u, x)
    scale = float(np.linalg.norm(expected))
    assert scale > 0
    np.testing.assert_allclose(force, expected, rtol=1e-6, atol=1e-6 * scale)


XI, ETA, RHO0 = 25.0, 8.0, 1.5
GOAL = vec(4.0, 1.0)
POINT = (vec(1.0, 1.0), vec(1.0, 1.0))
SEGMENT = (vec(2.0, -1.0), vec(2.0, 3.0))  # vertical wall x = 2, y in [-1, 3]
SLANTED = (vec(-1.0, 3.0), vec(3.0, 4.0))

# (robot position, obstacles, robot radius): every obstacle within rho0 unless noted
FD_CASES = [
    (vec(1.7, 1.4), [POINT], 0.0),
    (vec(0.2, 0.3), [POINT], 0.0),
    (vec(1.3, 0.2), [POINT], 0.4),  # robot with a radius: rho = |X - p| - 0.4
    (vec(1.2, 0.5), [SEGMENT], 0.0),  # nearest point inside the segment
    (vec(2.9, 3.6), [SEGMENT], 0.0),  # nearest point is the end (2, 3)
    (vec(3.1, 2.0), [SEGMENT], 0.3),  # goal side of the wall, radius 0.3
    (vec(1.4, 1.9), [POINT, SEGMENT], 0.1),  # two obstacles at once
    (vec(0.5, 2.5), [POINT, SEGMENT, SLANTED], 0.2),  # three, with a radius
    (vec(-1.0, -1.0), [POINT, SEGMENT], 0.0),  # both beyond rho0 (2.83, 3): attraction only
]


def _classic_potential(obstacles, radius):
    def u(x):
        rho, _ = _rho_grad(x, obstacles, radius)
        return attractive_potential(x, GOAL, XI) + classic_repulsive_potential(rho, ETA, RHO0)

    return u


def _improved_potential(obstacles, radius, n):
    def u(x):
        rho, _ = _rho_grad(x, obstacles, radius)
        return attractive_potential(x, GOAL, XI) + improved_repulsive_potential(
            rho, x, GOAL, ETA, RHO0, n
        )

    return u


@pytest.mark.parametrize(("x", "obstacles", "radius"), FD_CASES)
def test_classic_force_is_negative_gradient(x, obstacles, radius) -> None:
    rho, grad = _rho_grad(x, obstacles, radius)
    force = attraction(x, GOAL, XI) + classic_repulsion(rho, grad, ETA, RHO0).sum(axis=0)
    _assert_force_is_neg_gradient(force, _classic_potential(obstacles, radius), x)


@pytest.mark.parametrize("n", [0.0, 1.0, 2.0, 3.0])
@pytest.mark.parametrize(("x", "obstacles", "radius"), FD_CASES)
def test_improved_force_is_negative_gradient(x, obstacles, radius, n) -> None:
    rho, grad = _rho_grad(x, obstacles, radius)
    rep1, rep2 = improved_repulsion(rho, grad, x, GOAL, ETA, RHO0, n)
    force = attraction(x, GOAL, XI) + rep1.sum(axis=0) + rep2.sum(axis=0)
    _assert_force_is_neg_gradient(force, _improved_potential(obstacles, radius, n), x)


def test_fd_cases_exercise_the_influence_zone() -> None:
    # guard for the cases above: all but the last have every obstacle inside rho0,
    # and the last one has no obstacle inside it (attraction only)
    for x, obstacles, radius in FD_CASES[:-1]:
        rho, _ = _rho_grad(x, obstacles, radius)
        assert (rho > 0).all() and (rho < RHO0).all(), (x, rho)
    rho, _ = _rho_grad(FD_CASES[-1][0], FD_CASES[-1][1], 0.0)
    assert (rho > RHO0).all()


def test_improved_force_is_negative_gradient_random_points() -> None:
    rng = np.random.default_rng(7)
    checked = 0
    while checked < 40:
        x = rng.uniform([-1.0, -1.5], [3.5, 3.5])
        radius = float(rng.choice([0.0, 0.25]))
        obstacles = [POINT, SEGMENT]
        rho, grad = _rho_grad(x, obstacles, radius)
        # keep clear of the kink at rho = rho0 and of the obstacle itself
        if not ((rho > 0.05) & (np.abs(rho - RHO0) > 1e-3)).all():
            continue
        rep1, rep2 = improved_repulsion(rho, grad, x, GOAL, ETA, RHO0, 2.0)
        force = attraction(x, GOAL, XI) + rep1.sum(axis=0) + rep2.sum(axis=0)
        _assert_force_is_neg_gradient(force, _improved_potential(obstacles, radius, 2.0), x)
        checked += 1


# --------------------------------------------------------------------------------------
# tangential redirection


def _paper(rep1, grad, f_att, sides):
    """The paper's rule: an opposing F_rep1 turns all the way to the tangent."""
    return redirect_tangential(rep1, grad, f_att, sides, ramp=0.0)


def test_redirect_hand_computed() -> None:
    # grad = (-1, 0): the robot is left of the obstacle; F_rep1 = 10 * grad = (-10, 0).
    # F_att = (5, 1) points right and a little up: F_rep1 . F_att = -50 < 0, angle > 90 deg.
    # left of grad (grad turned +90 deg) = (-gy, gx) = (0, -1); (0, -1) . F_att = -1 < 0,
    # so the right side (-1) is taken: tangent = 10 * -(0, -1) = (0, 10).
    f, s = _paper(np.array([[-10.0, 0.0]]), np.array([[-1.0, 0.0]]), vec(5.0, 1.0), np.zeros(1))
    assert f.tolist() == [[0.0, 10.0]]
    assert s.tolist() == [-1.0]


def test_redirect_hand_computed_left_side() -> None:
    # grad = (0, 1) (robot above the obstacle), F_rep1 = (0, 6), F_att = (-1, -3):
    # F_rep1 . F_att = -18 < 0. left of (0, 1) = (-1, 0); (-1, 0) . F_att = 1 > 0 -> side +1,
    # tangent = 6 * (-1, 0) = (-6, 0).
    f, s = _paper(np.array([[0.0, 6.0]]), np.array([[0.0, 1.0]]), vec(-1.0, -3.0), np.zeros(1))
    assert f.tolist() == [[-6.0, 0.0]]
    assert s.tolist() == [1.0]


@settings(max_examples=150, deadline=None)
@given(
    angle=st.floats(0.0, 2 * math.pi),
    mag=st.floats(1e-3, 1e3),
    att_angle=st.floats(0.0, 2 * math.pi),
    att_mag=st.floats(1e-3, 1e3),
)
def test_redirect_properties(angle, mag, att_angle, att_mag) -> None:
    grad = np.array([[math.cos(angle), math.sin(angle)]])
    rep1 = mag * grad
    f_att = att_mag * vec(math.cos(att_angle), math.sin(att_angle))
    f, s = _paper(rep1, grad, f_att, np.zeros(1))
    dot = float(rep1[0] @ f_att)
    if dot >= 0.0:  # angle at most 90 deg: untouched, no side remembered
        assert f.tolist() == rep1.tolist()
        assert s.tolist() == [0.0]
        return
    assert abs(s[0]) == 1.0
    assert np.hypot(*f[0]) == pytest.approx(mag, rel=1e-12)
    assert abs(float(f[0] @ grad[0])) <= 1e-12 * mag
    # the tangent is on the side of F_att (or perpendicular to it, in a near-tie)
    assert float(f[0] @ f_att) >= -1e-9 * mag * att_mag


def test_redirect_tie_takes_the_left_side() -> None:
    # F_att = (5, 0) exactly antiparallel to F_rep1 = (-10, 0) (the collinear case of Fig. 1a):
    # both tangents (0, +-10) are perpendicular to F_att; the documented tie-break is the
    # left of grad = (-1, 0), i.e. (0, -1): side +1, force (0, -10).
    f, s = _paper(np.array([[-10.0, 0.0]]), np.array([[-1.0, 0.0]]), vec(5.0, 0.0), np.zeros(1))
    assert f.tolist() == [[0.0, -10.0]]
    assert s.tolist() == [1.0]
    # the same along another axis: grad = (0, 1), left = (-1, 0)
    f, s = _paper(np.array([[0.0, 3.0]]), np.array([[0.0, 1.0]]), vec(0.0, -7.0), np.zeros(1))
    assert f.tolist() == [[-3.0, 0.0]]
    assert s.tolist() == [1.0]


def test_redirect_memory_overrides_the_fresh_choice() -> None:
    # as in test_redirect_hand_computed the fresh side would be -1 (force (0, 10)); a
    # remembered +1 wins, giving 10 * (0, -1) = (0, -10), and is kept
    f, s = _paper(np.array([[-10.0, 0.0]]), np.array([[-1.0, 0.0]]), vec(5.0, 1.0), np.ones(1))
    assert f.tolist() == [[0.0, -10.0]]
    assert s.tolist() == [1.0]
    # a remembered -1 in a tie wins over the left-side tie-break
    f, s = _paper(np.array([[-10.0, 0.0]]), np.array([[-1.0, 0.0]]), vec(5.0, 0.0), -np.ones(1))
    assert f.tolist() == [[0.0, 10.0]]
    assert s.tolist() == [-1.0]


def test_redirect_none_below_90_degrees() -> None:
    rep1 = np.array([[10.0, 0.0], [0.0, 4.0], [0.0, 0.0]])
    grad = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
    # (10, 0) . (5, 1) = 50 > 0 (acute); (0, 4) . (5, 1) = 4 > 0 (acute); zero force: 0
    sides = vec(1.0, -1.0, 0.0)
    f, s = _paper(rep1, grad, vec(5.0, 1.0), sides)
    assert f.tolist() == rep1.tolist()
    assert s.tolist() == [1.0, -1.0, 0.0]  # the memory is left as it was


def test_redirect_none_at_exactly_90_degrees() -> None:
    # (0, 4) . (5, 0) = 0: the angle is 90 deg, not above it
    f, s = _paper(np.array([[0.0, 4.0]]), np.array([[0.0, 1.0]]), vec(5.0, 0.0), np.zeros(1))
    assert f.tolist() == [[0.0, 4.0]]
    assert s.tolist() == [0.0]


def test_redirect_obstacles_independent() -> None:
    # obstacle 0 as in test_redirect_hand_computed (-> (0, 10), side -1);
    # obstacle 1 acute (unchanged); obstacle 2 opposed with a remembered side +1:
    #   grad (-0.6, -0.8), rep1 = 5 * grad; left = (0.8, -0.6); turned = 5 * (0.8, -0.6)
    rep1 = np.array([[-10.0, 0.0], [3.0, 0.0], [-3.0, -4.0]])
    grad = np.array([[-1.0, 0.0], [1.0, 0.0], [-0.6, -0.8]])
    f, s = _paper(rep1, grad, vec(5.0, 1.0), vec(0.0, 0.0, 1.0))
    np.testing.assert_allclose(f, [[0.0, 10.0], [3.0, 0.0], [4.0, -3.0]], rtol=1e-15, atol=1e-15)
    assert s.tolist() == [-1.0, 0.0, 1.0]


def test_redirect_ramp_hand_computed() -> None:
    # grad = (-1, 0), F_rep1 = (-10, 0), F_att = (1, 1): c = cos 45 deg = 0.7071. With
    # ramp 1 the force turns by 90 * 0.7071 = 63.64 deg from grad towards the tangent on
    # F_att's side, (0, 1): 10 * (cos, sin) = (-4.4402, 8.9602); with ramp 0.5, c > 0.5, so
    # all the way: (0, 10).
    rep1, grad, f_att = np.array([[-10.0, 0.0]]), np.array([[-1.0, 0.0]]), vec(1.0, 1.0)
    turn = 0.5 * math.pi * math.sqrt(0.5)
    f, s = redirect_tangential(rep1, grad, f_att, np.zeros(1), ramp=1.0)
    np.testing.assert_allclose(f, [[-10 * math.cos(turn), 10 * math.sin(turn)]], rtol=1e-14)
    assert s.tolist() == [-1.0]
    f, s = redirect_tangential(rep1, grad, f_att, np.zeros(1), ramp=0.5)
    np.testing.assert_allclose(f, [[0.0, 10.0]], atol=1e-14)


@settings(max_examples=150, deadline=None)
@given(
    angle=st.floats(0.0, 2 * math.pi),
    mag=st.floats(1e-3, 1e3),
    att_angle=st.floats(0.0, 2 * math.pi),
    ramp=st.floats(0.05, 1.0),
)
def test_redirect_ramp_properties(angle, mag, att_angle, ramp) -> None:
    grad = np.array([[math.cos(angle), math.sin(angle)]])
    f_att = vec(math.cos(att_angle), math.sin(att_angle))
    f, s = redirect_tangential(mag * grad, grad, f_att, np.zeros(1), ramp=ramp)
    c = -float(grad[0] @ f_att)  # how directly the obstacle lies ahead
    assert np.hypot(*f[0]) == pytest.approx(mag, rel=1e-12)  # the magnitude is kept
    if c <= 0.0:
        assert f.tolist() == (mag * grad).tolist()
        return
    # turned from grad by 90 deg * min(c / ramp, 1), towards F_att's side
    turned = math.degrees(math.acos(max(-1.0, min(1.0, float(f[0] @ grad[0]) / mag))))
    assert turned == pytest.approx(90.0 * min(c / ramp, 1.0), abs=1e-6)
    assert float(f[0] @ f_att) >= -1e-9 * mag


def test_redirect_ramp_is_continuous_where_an_obstacle_comes_abreast() -> None:
    # F_att sweeps through 90 deg to grad: the paper's rule jumps by 90 deg, the ramp not
    grad = np.array([[0.0, 1.0]])
    for eps in (1e-3, 1e-6):
        before = vec(1.0, -eps)  # the obstacle just ahead of abreast: c = eps
        after = vec(1.0, eps)
        paper = [_paper(10 * grad, grad, a, np.zeros(1))[0][0] for a in (before, after)]
        ramped = [
            redirect_tangential(10 * grad, grad, a, np.zeros(1), ramp=1.0)[0][0]
            for a in (before, after)
        ]
        assert np.hypot(*(paper[0] - paper[1])) > 14.0  # (10, 0) against (0, 10)
        assert np.hypot(*(ramped[0] - ramped[1])) < 20 * eps


# -- side memory in the compiled resultant: kept while the nearest point moves with the robot


def _resultant_at(x, y, q, sides, memory, remember=True):
    from iapf.field.forces import resultant

    ids = np.array([0], dtype=np.int64)
    dist = np.array([math.hypot(x - q[0], y - q[1])])
    # attraction to (9, 17.44) from the left of a door whose posts are one obstacle (id 0)
    return resultant(
        x,
        y,
        9.0,
        17.44,
        9.0,
        17.44,
        True,
        25.0,
        8.0,
        1.5,
        2.0,
        0.25,
        0.0,  # the paper's redirection
        ids,
        dist,
        np.array([q[0]]),
        np.array([q[1]]),
        np.ones(1),
        1,
        1,
        sides,
        memory,
        remember,
        np.empty(1),
    )


def _memory():
    from iapf.field.forces import SIDE_COLUMNS

    return np.zeros((1, SIDE_COLUMNS)), np.zeros(2, dtype=np.int64)


def test_side_is_chosen_afresh_when_the_nearest_point_jumps_to_another_part() -> None:
    from iapf.field.forces import SIDE

    sides, memory = _memory()
    # the lower post (5.0, 16.9) is nearest: its tangent turns the robot to one side
    _resultant_at(3.9, 17.4, (5.0, 16.9), sides, memory)
    first = sides[0, SIDE]
    assert first != 0.0 and memory[0] == 1
    # 0.05 m on, the upper post (5.0, 18.0) is nearest: 1.1 m away from the last nearest
    # point, more than the robot moved, so it is another part and gets its own side
    fresh_sides, fresh_memory = _memory()
    fresh = _resultant_at(3.95, 17.43, (5.0, 18.0), fresh_sides, fresh_memory)
    got = _resultant_at(3.95, 17.43, (5.0, 18.0), sides, memory)
    assert got == fresh and sides[0, SIDE] == fresh_sides[0, SIDE] == -first


def test_side_is_kept_while_the_nearest_point_moves_no_more_than_the_robot() -> None:
    from iapf.field.forces import SIDE

    sides, memory = _memory()
    _resultant_at(3.9, 17.4, (5.0, 16.9), sides, memory)
    first = sides[0, SIDE]
    # the robot moves 1.0 m to below the post, its nearest point 0.05 m: the side stays,
    # where a fresh choice would take the other one
    fresh_sides, fresh_memory = _memory()
    _resultant_at(3.9, 16.4, (5.0, 16.85), fresh_sides, fresh_memory)
    _resultant_at(3.9, 16.4, (5.0, 16.85), sides, memory)
    assert sides[0, SIDE] == first
    assert fresh_sides[0, SIDE] == -first  # (so the memory did decide)
