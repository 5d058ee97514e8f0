"""The compiled walk: its force is the documented force, and runs are reproducible."""

from __future__ import annotations

import numpy as np
import pytest

import iapf
from iapf import APFConfig, IAPFConfig, Robot, Status
from iapf.field.forces import attraction, classic_repulsion, improved_repulsion, redirect_tangential
from iapf.field.simulate import motion
from iapf.field.walk import force_at


def _motion(cfg, improved=True, radius=0.0, step=0.3):
    return motion(
        cfg if improved else APFConfig(**{k: getattr(cfg, k) for k in APFConfig.field_names()}),
        Robot(radius=radius, step=step),
    )


@pytest.mark.parametrize("improved", [False, True])
def test_force_at_equals_the_array_laws(improved):
    sc = iapf.builtin("indoor")
    cfg = IAPFConfig()
    target = np.array([15.0, 14.0])
    rng = np.random.default_rng(0)
    pts = rng.uniform(0.5, 29.5, size=(300, 2))
    pts = np.array([p for p in pts if sc.world.clearance(p) > 0.05])
    got = force_at(sc.world.arrays, _motion(cfg, improved), pts, *target, *target)
    for p, f in zip(pts, got, strict=True):
        near = sc.world.nearest(p, reach=cfg.rho0)
        grad = (p - near.points) / near.distance[:, None]
        att = attraction(p, target, cfg.xi)
        if improved:
            rep1, rep2 = improved_repulsion(
                near.distance, grad, p, target, cfg.eta, cfg.rho0, cfg.n
            )
            rep1, _ = redirect_tangential(
                rep1, grad, att, np.zeros(len(near.ids)), ramp=cfg.redirect_ramp
            )
            expect = att + rep1.sum(axis=0) + rep2.sum(axis=0)
        else:
            expect = att + classic_repulsion(near.distance, grad, cfg.eta, cfg.rho0).sum(axis=0)
        assert f == pytest.approx(expect, rel=1e-12, abs=1e-9)


def test_jps_as_global_planner_solves_the_problem_cases():
    for name in iapf.builtin_names():
        res = iapf.plan(iapf.builtin(name), "iapf", global_planner="jps")
        assert res.status is Status.REACHED, name
        assert res.metrics.min_clearance > 0.0
    with pytest.raises(iapf.ParameterError, match="global_planner must be one of"):
        IAPFConfig(global_planner="dijkstra")


def test_runs_are_bit_identical_across_processes():
    import json
    import subprocess
    import sys

    code = (
        "import iapf, json; r = iapf.plan(iapf.builtin('indoor'), 'iapf'); "
        "print(json.dumps(r.path.tolist()))"
    )
    outs = [
        subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True
        ).stdout
        for _ in range(2)
    ]
    here = iapf.plan(iapf.builtin("indoor"), "iapf").path.tolist()
    assert json.loads(outs[0]) == json.loads(outs[1]) == here
