"""The crowd measures of a drive, as CrowdNav and its successors report them.

C. Chen et al., "Crowd-Robot Interaction", ICRA 2019, and its code (github.com/vita-epfl/
CrowdNav, ``crowd_nav/utils/explorer.py``): a step is *in discomfort* ("danger") when a
person comes closer than the discomfort distance (0.2 m) to the robot during it, edge to
edge; the step that ends the episode (at the goal, in a collision, at the time limit)
never is. The discomfort frequency is the number of such steps over all the steps driven
(CrowdNav pools them over its test cases: :func:`iapf.experiments.drive_summary`
does too). The minimum separation is the smallest edge-to-edge distance to any person
over the drive (``DriveMeasures.min_clearance_moving_m``).

One difference: CrowdNav counts a timed-out episode as 25 s of steps (its limit), though
it ends at 24 s; here every episode counts the steps it drove.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["DISCOMFORT_DISTANCE", "discomfort_steps"]

DISCOMFORT_DISTANCE = 0.2
"""Metres between the robot's edge and a person's within which a step is in discomfort
(CrowdNav's ``discomfort_dist``)."""


def discomfort_steps(
    clearance_moving: NDArray[np.float64], distance: float = DISCOMFORT_DISTANCE
) -> int:
    """The control steps in discomfort, from a trajectory's ``clearance_moving`` (one row a
    step, the smallest edge-to-edge distance to a person during it; the last row is the
    final state's, not a step).

    The last step, the one that ended the drive, is not counted (as CrowdNav's loop
    reports the end, not the danger, at it).

    Examples
    --------
    >>> discomfort_steps(np.array([0.5, 0.19, 0.1, 0.3, 0.05, 0.05]))  # 5 steps, the last ends it
    2
    >>> discomfort_steps(np.array([np.inf, np.inf]))  # nobody about
    0
    """
    steps = np.asarray(clearance_moving, dtype=np.float64)[:-1]
    return int(np.count_nonzero(steps[:-1] < distance))
