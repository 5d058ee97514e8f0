"""Write RVO2's own ORCA velocities for seeded random scenes, and RVO2's own walk of a
crowded crossing: the references that ``tests/online/test_orca.py`` holds
:mod:`iapf.online.orca` to, and ``tests/online/test_orca_people.py`` the ``orca`` people.

RVO2 (github:snape/RVO2, Apache-2.0) is the C++ library of van den Berg et al.; the
``pyrvo`` package (PyPI) ships its sources with a binding. Run this with a Python that has
``pyrvo`` and numpy (it is not a dependency of iapf)::

    python3 -m venv /tmp/rvo2 && /tmp/rvo2/bin/pip install pyrvo numpy
    /tmp/rvo2/bin/python tools/rvo2_reference.py tests/data/rvo2

Each scene: 2 to 11 agents (rows ``x, y, vx, vy, radius, pref_x, pref_y``), uniform in a
6 m square (every third scene in a 2.4 m one: crowded, where the linear program often
has no solution and ``linearProgram3`` decides), speeds up to 1 m/s and preferred
velocities up to 1.5 m/s per axis. CrowdNav's parameters: time step 0.25 s, neighbours
within 10 m, at most 10, time horizon 5 s, largest speed 1 m/s. RVO2 computes in float32:
the scenes and the velocities RVO2 returns after one ``doStep`` are written as float32
values (the shortest decimals that read back as them).

The crossing (``crossing.json``): six people of radius 0.3 m (0.31 m for ORCA, CrowdNav's
margin) start on CrowdNav's circle crossing (4 m circle, uniform noise of +-0.5 m per
axis, no two starts or goals within 0.8 m; numpy's legacy generator, seed 7) and walk to
the mirror of their starts for 20 s in RVO2 steps of 0.01 s, each step's preferred velocity
CrowdNav's: ``goal - p`` per second, at most 1 m/s. Written: the starts and every
agent's position each second.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

SCENES = 100
SEED = 20


def scenes() -> list[np.ndarray]:
    rng = np.random.default_rng(SEED)
    out = []
    for s in range(SCENES):
        n = int(rng.integers(2, 12))
        pos = rng.uniform(-3.0, 3.0, (n, 2)) * (0.4 if s % 3 == 0 else 1.0)
        vel = rng.uniform(-1.0, 1.0, (n, 2))
        radius = rng.uniform(0.2, 0.4, n)
        pref = rng.uniform(-1.5, 1.5, (n, 2))
        out.append(np.column_stack([pos, vel, radius, pref]).astype(np.float32))
    return out


def _short(a: np.ndarray) -> list[list[float]]:
    """float32 values as the shortest decimals that give them back."""
    return [[float(repr(np.float32(x)).split("(")[-1].rstrip(")")) for x in row] for row in a]


def crossing_starts() -> np.ndarray:
    rs = np.random.RandomState(7)
    starts: list[np.ndarray] = []
    while len(starts) < 6:
        a = rs.random_sample() * 2 * np.pi
        p = np.array(
            [4 * np.cos(a) + rs.random_sample() - 0.5, 4 * np.sin(a) + rs.random_sample() - 0.5]
        )
        if all(np.hypot(*(p - q)) >= 0.8 and np.hypot(*(p + q)) >= 0.8 for q in starts):
            starts.append(p)
    return np.array(starts, dtype=np.float32)


def crossing(folder: Path) -> None:
    import pyrvo

    starts = crossing_starts().astype(np.float64)
    goals = -starts
    sim = pyrvo.RVOSimulator(0.01, 10.0, 10, 5.0, 5.0, 0.31, 1.0)
    for s in starts:
        sim.add_agent((float(s[0]), float(s[1])))
    rows = []
    for k in range(2000):
        p = np.array([sim.get_agent_position(i).to_tuple() for i in range(len(starts))])
        if k % 100 == 0:
            rows.append(_short(p.astype(np.float32)))
        for i in range(len(starts)):
            d = goals[i] - p[i]
            n = float(np.hypot(*d))
            v = d / n if n > 1.0 else d
            sim.set_agent_pref_velocity(i, (float(v[0]), float(v[1])))
        sim.do_step()
    out = {"starts": _short(starts.astype(np.float32)), "every_second": rows}
    (folder / "crossing.json").write_text(json.dumps(out, separators=(",", ":")))


def main(folder: Path) -> None:
    import pyrvo

    rows = []
    for sc in scenes():
        sim = pyrvo.RVOSimulator(0.25, 10.0, 10, 5.0, 5.0, 0.3, 1.0)
        for a in sc:
            sim.add_agent(
                (float(a[0]), float(a[1])), 10.0, 10, 5.0, 5.0, float(a[4]), 1.0, (a[2], a[3])
            )
        for i, a in enumerate(sc):
            sim.set_agent_pref_velocity(i, (float(a[5]), float(a[6])))
        sim.do_step()
        v = np.array([sim.get_agent_velocity(i).to_tuple() for i in range(len(sc))], np.float32)
        rows.append({"agents": _short(sc), "velocity": _short(v)})
    meta = {
        "source": "RVO2 via pyrvo " + getattr(pyrvo, "__version__", "0.4.3"),
        "time_step": 0.25,
        "neighbor_dist": 10.0,
        "max_neighbors": 10,
        "time_horizon": 5.0,
        "max_speed": 1.0,
        "columns": ["x", "y", "vx", "vy", "radius", "pref_x", "pref_y"],
    }
    folder.mkdir(parents=True, exist_ok=True)
    text = json.dumps({"meta": meta, "scenes": rows}, separators=(",", ":"))
    (folder / "reference.json").write_text(text)
    crossing(folder)


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "tests/data/rvo2"))
