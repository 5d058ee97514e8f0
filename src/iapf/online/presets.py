"""Named robots: a robot model and the laser it carries, as shipped.

``jackal`` is the Clearpath Jackal as the BARN challenge (github:Daffan/the-barn-challenge)
runs it in Gazebo, every number from the file that sets it:

- footprint ``[[-0.21, -0.165], [-0.21, 0.165], [0.21, 0.165], [0.21, -0.165]]`` and
  ``footprint_padding: 0.1`` — the challenge's
  ``jackal_helper/configs/params/costmap_common_params.yaml`` (revision bf5a226f, 2026-03-04):
  a 0.62 x 0.53 m box once padded, inscribed radius 0.265 m, circumscribed 0.408 m;
- ``max_velocity: 2.0`` m/s, ``max_acceleration: 20.0`` m/s^2 (linear x) and
  ``max_velocity: 4.0`` rad/s, ``max_acceleration: 25.0`` rad/s^2 (angular z) —
  ``jackal_control/config/control.yaml`` of github:jackal/jackal (``melodic-devel``, which
  the challenge's Singularityfile clones, revision 0d8d76f9, 2022-05-12; the same on
  ``noetic-devel`` at c6ab6cab). The controller would reverse at up to 2.0 m/s ("whenever
  a min_* is unspecified, default to -max_*"); the preset does not (``v_min`` 0), as BARN's
  own planner configuration does not (``base_local_planner_params.yaml``: ``min_vel_x:
  0.1``) and as a robot whose laser sees 270 degrees should not: ``robot.v_min=-2.0`` gives
  the full range;
- the laser: ``run.py`` sets ``JACKAL_LASER_MODEL=ust10`` and
  ``JACKAL_LASER_OFFSET="-0.065 0 0.01"`` on the ``front_mount``, which
  ``jackal_description/urdf/jackal.urdf.xacro`` puts ``mount_spacing`` = 0.120 m ahead of
  the centre: the scanner sits 0.055 m ahead of the centre, facing forward;
  ``urdf/accessories/hokuyo_ust10.urdf.xacro`` gives it ``sample_size`` 720 samples from
  ``min_angle`` -2.35619 to ``max_angle`` 2.35619 rad (270 degrees), ``min_range`` 0.1 m,
  ``max_range`` 30.0 m and Gaussian noise of ``stddev`` 0.001 m.

Examples
--------
>>> p = preset("jackal")
>>> p.robot.v_max, p.robot.omega_max, p.robot.inscribed_radius, p.laser.beams
(2.0, 4.0, 0.265, 720)
>>> preset("husky")
Traceback (most recent call last):
...
iapf.errors.ParameterError: robot: no preset 'husky'; there is jackal
"""

from __future__ import annotations

from dataclasses import dataclass

from .core_robot import ParameterError, did_you_mean
from .laser import Laser
from .robot import RobotModel

__all__ = ["RobotPreset", "PRESETS", "preset", "preset_names", "JACKAL"]


@dataclass(frozen=True)
class RobotPreset:
    """A named robot: its model and its laser."""

    name: str
    robot: RobotModel
    laser: Laser
    description: str = ""


UST10_HALF_ANGLE = 2.35619  # rad: hokuyo_ust10.urdf.xacro's max_angle (min_angle its negative)

JACKAL = RobotPreset(
    "jackal",
    RobotModel(
        kind="unicycle",
        v_max=2.0,
        v_min=0.0,
        omega_max=4.0,
        a_max=20.0,
        alpha_max=25.0,
        footprint=((-0.21, -0.165), (-0.21, 0.165), (0.21, 0.165), (0.21, -0.165)),
        footprint_padding=0.1,
    ),
    Laser(
        beams=720,
        fov=2 * UST10_HALF_ANGLE,
        range_min=0.1,
        range_max=30.0,
        noise=0.001,
        mount_x=0.120 - 0.065,
    ),
    "Clearpath Jackal as BARN runs it: 0.42 x 0.33 m box padded by 0.1 m, 2.0 m/s, "
    "4.0 rad/s, Hokuyo UST-10 (720 beams, 270 degrees, 0.1-30 m) 0.055 m ahead",
)

PRESETS: dict[str, RobotPreset] = {"jackal": JACKAL}


def preset_names() -> tuple[str, ...]:
    """The names of the robot presets."""
    return tuple(PRESETS)


def preset(name: str) -> RobotPreset:
    """The robot preset ``name`` (:data:`PRESETS`); an unknown name is a
    :class:`~iapf.errors.ParameterError` listing the known ones."""
    if name not in PRESETS:
        raise ParameterError(
            f"robot: no preset {name!r}{did_you_mean(name, PRESETS)}; there is {', '.join(PRESETS)}"
        )
    return PRESETS[name]
