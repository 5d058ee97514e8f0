"""The ``iapf`` command line. Exit status: 0 done, 1 planning failed, 2 bad input.

Every command takes ``--json`` (one JSON object on stdout, for scripts); the commands that
plan take the problem from ``--scenario`` (a TOML file or a built-in name) or from
``--map`` (ROS map_server YAML, MovingAI ``.map`` or an image) with ``--start``/``--goal``,
parameters from ``--config FILE.toml`` and ``--set key=value``, in that order.
"""

from __future__ import annotations

from .commands import main

__all__ = ["main"]
