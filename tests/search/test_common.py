"""gridsearch.py: the input checks every grid search shares."""

from __future__ import annotations

import math

import numpy as np
import pytest

import iapf

OCC = np.zeros((6, 8), dtype=bool)


@pytest.mark.parametrize("search", [iapf.astar, iapf.jps])
@pytest.mark.parametrize(
    "cell",
    [
        (math.inf, 0),
        (0, -math.inf),
        (math.nan, 1),
        (-0.5, -0.9),
        (0.5, 1),
        (2, 3.000001),
        (10**30, 0),
        ("a", 1),
        ("1", "2"),
        (1, 2, 3),
        (1,),
        None,
        [[1, 2], [3, 4]],
        (1 + 2j, 0),
    ],
)
def test_cells_that_are_not_integer_pairs_are_refused_by_name(search, cell):
    with pytest.raises(iapf.ParameterError, match=r"^start must be a \(row, col\) pair"):
        search(OCC, cell, (5, 7))
    with pytest.raises(iapf.ParameterError, match=r"^goal must be a \(row, col\) pair"):
        search(OCC, (0, 0), cell)


@pytest.mark.parametrize("search", [iapf.astar, iapf.jps])
def test_integral_cells_of_any_type_are_taken(search):
    for cell in ((5, 7), (5.0, 7.0), np.array([5, 7]), (np.int32(5), np.uint8(7)), [5, 7]):
        res = search(OCC, (0, 0), cell)
        assert res.status is iapf.Status.REACHED and res.cells[-1].tolist() == [5, 7]
    with pytest.raises(iapf.ParameterError, match=r"goal \(6, 0\) lies outside the grid"):
        search(OCC, (0, 0), (6, 0))
    for far in ((2**63, 0), (1e300, 0.0), (-1, 3)):
        with pytest.raises(iapf.ParameterError, match=r"lies outside the grid") as err:
            search(OCC, (0, 0), far)
        assert len(str(err.value)) < 100
