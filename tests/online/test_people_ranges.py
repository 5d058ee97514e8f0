"""People have ranges (iapf.online.pedestrians.PEDESTRIAN_RANGES) and places: each hostile
person is one ``iapf: error:`` line naming the person, the key, the range and the value."""

from __future__ import annotations

import re

import pytest

import iapf
from iapf.cli import main
from iapf.errors import ParameterError, ScenarioError
from iapf.online import OnlineScenario, Pedestrian
from iapf.world.shapes import ShapeWorld

ROOM = """
[world]
size = [10, 4]
rectangles = [[4, 0, 5, 2]]
[task]
start = [1, 3]
goal = [9, 3]
[online]
time_limit = 0.5
"""


def _person(**keys: object) -> str:
    body = {"kind": '"bounce"', "start": "[7, 2]", "velocity": "[0.5, 0.2]", **keys}
    return "[[pedestrians]]\n" + "".join(f"{k} = {v}\n" for k, v in body.items())


@pytest.mark.parametrize(
    ("keys", "message"),
    [
        (
            {"velocity": "[30, -10]"},
            r"\[\[pedestrians\]\] 0: pedestrian.velocity must have a speed in \[0, 3\] m/s, "
            r"got \[30, -10\] \(31.6 m/s\)",
        ),
        ({"velocity": "[1e300, 1e300]"}, r"pedestrian.velocity must have a speed in \[0, 3\]"),
        (
            {"radius": "1e300"},
            r"\[\[pedestrians\]\] 0: pedestrian.radius must lie in \[0.1, 1\] m, got 1e\+300",
        ),
        (
            {"kind": '"social"', "waypoints": "[[8, 3]]", "speed": "40"},
            r"pedestrian.speed must lie in \(0, 3\] m/s, got 40",
        ),
        (
            {"start": "[50, 50]"},
            r"pedestrians\[0\].start must lie inside the map \[0, 10\] x \[0, 4\], got \(50, 50\)",
        ),
        (
            {"kind": '"loop"', "waypoints": "[[8, 3], [12, 3]]"},
            r"pedestrians\[0\].waypoints must lie inside the map .* got \(12, 3\)",
        ),
        (
            {"start": "[4.5, 1]"},
            r"pedestrians\[0\].start \(4.5, 1\) lies inside an obstacle or within its radius "
            r"0.25 m of one \(clearance 0 m\)",
        ),
        (
            {"start": "[1.3, 3]"},
            r"pedestrians\[0\].start \(1.3, 3\) overlaps the robot at its start \(1, 3\): "
            r"0.3 m apart, at least 0.55 m \(the two radii\)",
        ),
    ],
)
def test_each_hostile_person_is_one_error_line(tmp_path, capsys, keys, message):
    f = tmp_path / "p.toml"
    f.write_text(ROOM + _person(**keys))
    code = main(["drive", "--scenario", str(f)])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("iapf: error: ") and err.count("\n") == 1, err
    assert f"{f}: " in err
    assert re.search(message, err), err


def test_explicit_people_are_capped_as_random_ones_are(tmp_path, capsys):
    people = "".join(
        _person(start=f"[{6 + 0.6 * (i % 6):g}, {0.5 + 0.6 * (i // 6):g}]") for i in range(6)
    )
    f = tmp_path / "p.toml"
    f.write_text(ROOM + people)  # 40 m^2: at most 5 people
    code = main(["drive", "--scenario", str(f)])
    err = capsys.readouterr().err
    assert (
        code == 2 and "pedestrians: at most 5 people on a map of 10 x 4 m (one per 8 m^2, " in err
    )
    f.write_text(ROOM + people.rsplit("[[pedestrians]]", 1)[0])
    assert main(["drive", "--scenario", str(f)]) == 1  # five drive (to the time limit)


def test_both_ends_of_the_people_ranges_drive():
    w = ShapeWorld((10.0, 4.0))
    people = (
        Pedestrian("bounce", (5.0, 1.0), velocity=(3.0, 0.0), radius=1.0),
        Pedestrian("loop", (8.0, 1.0), waypoints=((9.0, 1.0),), speed=3.0, radius=0.1),
    )
    sc = OnlineScenario("p", w, w, (1.0, 3.0, 0.0), (9.0, 3.0), people=people)
    res = iapf.drive(sc, time_limit=0.5)
    assert res.status.value in ("timeout", "collided") and res.trajectory.people.shape[1] == 2
    xs = res.trajectory.people[:, 0, 0]
    assert xs.max() <= 10.0 - 1.0 + 1e-9  # it bounced off the wall, it did not leave


def test_a_bouncing_person_too_fast_for_the_rate_is_refused():
    w = ShapeWorld((10.0, 4.0))
    fast = (Pedestrian("bounce", (5.0, 2.0), velocity=(3.0, 0.0), radius=0.1),)
    sc = OnlineScenario("p", w, w, (1.0, 3.0, 0.0), (9.0, 3.0), people=fast)
    with pytest.raises(
        ParameterError,
        match=r"drive.rate: pedestrians\[0\] \(bounce, 3 m/s\) moves 0.6 m in a physics "
        r"sub-step of 0.2 s, more than its radius 0.1 m .*: drive.rate must be at least 6 Hz",
    ):
        iapf.drive(sc, rate=1.0, time_limit=2.0)
    assert iapf.drive(sc, rate=6.0, time_limit=0.5).status.value == "timeout"


def test_people_in_the_api_are_checked_as_in_files():
    w = ShapeWorld((10.0, 4.0))
    with pytest.raises(ScenarioError, match=r"pedestrians\[1\].start must lie inside the map"):
        OnlineScenario(
            "p",
            w,
            w,
            (1.0, 3.0, 0.0),
            (9.0, 3.0),
            people=(Pedestrian("bounce", (5.0, 2.0)), Pedestrian("bounce", (-1.0, 2.0))),
        )


def test_times_are_whole_control_steps():
    res = iapf.drive("corridor-people", time_limit=13.7)
    assert res.measures.time_s == 13.7 and res.as_dict()["time_s"] == 13.7
    assert res.trajectory.time[3] == 0.15 and repr(float(res.trajectory.time[-1])) == "13.7"
