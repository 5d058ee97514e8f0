"""Experiments at scale: suites x methods x parameter grids x seeds, run locally or on a Dask
cluster, recorded as CSV and Parquet, resumable, summarised with confidence intervals.

>>> from iapf.experiments import Design
>>> d = Design(("builtin:wall,u-trap",), methods=("apf", "iapf"), grid={"eta": [4, 8]})
>>> [(e.problem.name, e.method, e.params_text) for e in d.episodes()][:3]
[('wall', 'apf', 'eta=4'), ('wall', 'apf', 'eta=8'), ('wall', 'iapf', 'eta=4')]
"""

from .design import Design, Episode, parse_grid
from .executors import DaskCluster, InProcess, LocalProcesses, make_executor
from .records import RecordStore, load_records
from .runner import Interrupted, RunReport, run_experiment
from .suites import Problem, parse_suite

__all__ = [
    "DaskCluster",
    "Design",
    "Episode",
    "InProcess",
    "Interrupted",
    "LocalProcesses",
    "Problem",
    "RecordStore",
    "RunReport",
    "load_records",
    "make_executor",
    "parse_grid",
    "parse_suite",
    "run_experiment",
]
