"""Readers and writers of map, scenario and path files.

No layer below io imports it: only the public surface (:func:`iapf.load_scenario`), the
experiments and the command line do (docs/architecture.md).

Modules: :mod:`~iapf.io.files` (atomic writes, CSV and JSON paths), :mod:`~iapf.io.movingai`
(MovingAI ``.map`` / ``.scen``), :mod:`~iapf.io.ros` (ROS map_server YAML + PGM/PNG),
:mod:`~iapf.io.image` (plain images), :mod:`~iapf.io.maps` (any map file, by suffix),
:mod:`~iapf.io.paths` (``nav_msgs/Path``-like YAML) and :mod:`~iapf.io.scenario_toml`.
"""
