"""A footprint polygon's way out when no command is safe (turning.turn_in_place)."""

import pytest

from iapf.online.controllers.turning import turn_in_place
from iapf.online.messages import Twist
from iapf.online.robot import RobotModel

BOX = ((-0.3, -0.2), (-0.3, 0.2), (0.3, 0.2), (0.3, -0.2))
M = RobotModel(footprint=BOX, omega_max=2.0)


def test_the_commanded_turn_first_then_the_other_way_then_straight_on():
    tried: list[tuple[float, float]] = []

    def only(v0: float, w0: float):
        def check(v: float, w: float) -> tuple[bool, float]:
            tried.append((v, w))
            return (v, w) == (v0, w0), M.radius  # least = touching: only `ok` lets it go

        return check

    assert turn_in_place(Twist(0.0, 0.0, -1.0), Twist(), M, only(0.0, -1.0), 0.01) == Twist(
        0.0, 0.0, -1.0
    )
    tried.clear()
    out = turn_in_place(Twist(0.0, 0.0, -1.0), Twist(), M, only(0.1, 2.0), 0.01)
    assert out == Twist(0.1, 0.0, 2.0)
    # the commanded side at its rate and at full rate, each at 0, 0.1, 0.25 m/s, then the
    # other side at the commanded rate, then at full rate
    assert tried[:7] == [(0.0, -1.0), (0.1, -1.0), (0.25, -1.0), (0.0, -2.0), (0.1, -2.0),
                         (0.25, -2.0), (0.0, 1.0)]  # fmt: skip
    assert turn_in_place(Twist(0.0, 0.0, -1.0), Twist(), M, only(0.25, 0.0), 0.01) == Twist(
        0.25, 0.0, 0.0
    )
    assert turn_in_place(Twist(0.0, 0.0, -1.0), Twist(), M, only(9.0, 9.0), 0.01) == Twist()


def test_a_turn_that_keeps_the_margin_is_taken_and_the_last_way_out_is_kept():
    # never ok by the strict rule, but the left turn keeps 0.02 m (> the 0.01 margin)
    def check(v: float, w: float) -> tuple[bool, float]:
        return False, M.radius + (0.02 if w > 0 else 0.0)

    assert turn_in_place(Twist(0.0, 0.0, -1.0), Twist(), M, check, 0.01) == Twist(0.0, 0.0, 1.0)
    assert turn_in_place(Twist(0.0, 0.0, -1.0), Twist(), M, check, 0.05) == Twist()
    free = lambda v, w: (True, 1.0)  # noqa: E731
    # the last way out was to the left: it goes on left though the command says right
    assert turn_in_place(Twist(0.0, 0.0, -1.0), Twist(), M, free, 0.01, prefer=2.0) == Twist(
        0.0, 0.0, 1.0
    )
    assert M.radius == pytest.approx(0.2)
