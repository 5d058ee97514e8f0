"""Online navigation (docs/guide/online.md): drive a simulated robot closed loop.

A robot (:class:`RobotModel`) with a laser (:class:`Laser`) senses a true world with
moving people (:class:`Pedestrian`), keeps its own map, plans on it and is driven by one
of the registered controllers (:data:`CONTROLLERS`: ``iapf``, ``apf``, ``dwa``, ``rpp``,
``orca``, ``mppi`` and any that :func:`register_controller` or a plugin adds) behind one
Nav2-shaped interface, twenty times a second. :func:`~iapf.online.drive.drive` (also
:func:`iapf.drive`) runs it and returns a :class:`DriveResult`.
interface, twenty times a second. :func:`~iapf.online.drive.drive` (also :func:`iapf.drive`)
runs it and returns a :class:`DriveResult`.

>>> from iapf.online.drive import drive
>>> res = drive("corridor-people", "iapf", time_limit=2.0)
>>> res.status.value, len(res.trajectory) > 0
('timeout', True)
"""

from __future__ import annotations

from .controllers import CONTROLLERS, ControllerPlugin, make_controller, register_controller
from .laser import Laser
from .messages import Command, Scan, Tracks, Twist
from .pedestrians import Pedestrian
from .result import DriveMeasures, DriveResult, DriveStatus
from .robot import RobotModel
from .scenarios import KNOWN, PERCEPTION, OnlineScenario, online_builtin, online_names
from .tracking import PeopleTracker, TrackerParams

__all__ = [
    "CONTROLLERS",
    "Command",
    "ControllerPlugin",
    "DriveMeasures",
    "DriveResult",
    "DriveStatus",
    "KNOWN",
    "Laser",
    "OnlineScenario",
    "PERCEPTION",
    "Pedestrian",
    "PeopleTracker",
    "RobotModel",
    "Scan",
    "Tracks",
    "TrackerParams",
    "Twist",
    "make_controller",
    "online_builtin",
    "online_names",
    "register_controller",
]
