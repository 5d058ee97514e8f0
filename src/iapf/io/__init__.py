"""Readers and writers of map, scenario and path files. Nothing below io imports it.

Modules: :mod:`~iapf.io.files` (atomic writes, CSV and JSON paths), :mod:`~iapf.io.movingai`
(MovingAI ``.map`` / ``.scen``), :mod:`~iapf.io.ros` (ROS map_server YAML + PGM/PNG),
:mod:`~iapf.io.image` (plain images), :mod:`~iapf.io.maps` (any map file, by suffix),
:mod:`~iapf.io.paths` (``nav_msgs/Path``-like YAML) and :mod:`~iapf.io.scenario_toml`.
"""
