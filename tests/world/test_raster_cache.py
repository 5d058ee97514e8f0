"""A shape world keeps the grids it rasterised: a plan asks for the same few every time."""

import pickle

import numpy as np

from iapf.world import shapes
from iapf.world.shapes import ShapeWorld


def _world() -> ShapeWorld:
    return ShapeWorld((6.0, 4.0), rectangles=[(2.0, 1.0, 3.0, 3.0)])


def test_the_same_resolution_and_inflation_give_the_same_read_only_grid():
    w = _world()
    g = w.occupancy(0.5, 0.25)
    assert w.occupancy(0.5, 0.25) is g
    assert w.occupancy(0.5, 0.5) is not g
    assert not g.occupied.flags.writeable
    assert int(g.occupied.sum()) == 56  # the border walls inflate too
    assert int(w.occupancy(0.5, 0.5).occupied.sum()) == 60


def test_the_oldest_grid_goes_first():
    w = _world()
    first = w.occupancy(0.5, 0.0)
    for k in range(1, shapes.RASTERS_KEPT):
        w.occupancy(0.5, 0.1 * k)
    assert w.occupancy(0.5, 0.0) is first
    w.occupancy(0.5, 1.0)  # one more: the first goes
    again = w.occupancy(0.5, 0.0)
    assert again is not first
    assert np.array_equal(again.occupied, first.occupied)


def test_a_grid_over_the_cell_limit_is_not_kept(monkeypatch):
    w = _world()
    monkeypatch.setattr(shapes, "RASTER_KEPT_CELLS", 95)
    g = w.occupancy(0.5, 0.0)
    assert g.occupied.shape == (8, 12)
    assert w.occupancy(0.5, 0.0) is not g  # 96 cells, one over the limit
    monkeypatch.setattr(shapes, "RASTER_KEPT_CELLS", 96)
    assert w.occupancy(0.5, 0.0) is w.occupancy(0.5, 0.0)


def test_a_pickled_world_leaves_its_grids_behind_and_rasterises_the_same():
    w = _world()
    bare = len(pickle.dumps(w))
    g = w.occupancy(0.5, 0.25)
    assert len(pickle.dumps(w)) == bare  # nothing kept rides along
    copy = pickle.loads(pickle.dumps(w))
    again = copy.occupancy(0.5, 0.25)
    assert again is not g
    assert np.array_equal(again.occupied, g.occupied)
    assert copy.occupancy(0.5, 0.25) is again
