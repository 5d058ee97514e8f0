"""The local-planning layer: potential fields and the run of a robot through them.

Parameters (:mod:`~iapf.field.config`), the force laws of the classic and the improved
field (:mod:`~iapf.field.forces`), intermediate targets from a grid search
(:mod:`~iapf.field.targets`, thinned by :mod:`~iapf.field.sightlines`), the chain of targets
the attraction slides along (:mod:`~iapf.field.chain`), the compiled stepping loop with the
trap test (:mod:`~iapf.field.walk`; its ``t`` and ``R`` are
:meth:`~iapf.field.config.APFConfig.trap_test`) and the run around it, which replans after a
trap (:mod:`~iapf.field.simulate`). It imports the world and search layers, never the
planners, files, plots or the command line.
"""

from .config import APFConfig, IAPFConfig, Robot
from .simulate import Trajectory, TrapEvent, resultant_force, run_field

__all__ = [
    "APFConfig",
    "IAPFConfig",
    "Robot",
    "Trajectory",
    "TrapEvent",
    "resultant_force",
    "run_field",
]
