"""lynxlab -- modelling and control of the 5-DOF Lynx6 robot arm.

The companion package of the lynxlab course. SI units throughout (m, rad, s,
V, N*m); degrees appear only where a person reads or types them.

Public names are loaded on first use, so ``import lynxlab`` stays quick and
heavy libraries (sympy, scikit-fuzzy, meshcat, ipywidgets) are imported only
by the parts that need them.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

# public name -> submodule that defines it.  Each block belongs to one module.
_API: dict[str, str] = {}


def _export(module: str, *names: str) -> None:
    for name in names:
        _API[name] = module


# --- kinematics -------------------------------------------------------------
_export(
    "lynxlab.kinematics",
    "DHLink", "DHRobot", "Lynx6", "LYNX6", "UnreachableError", "IKResult",
    "ik_numeric", "zyz_euler", "rot_zyz",
)
# --- motor ------------------------------------------------------------------
_export("lynxlab.motor", "DCMotor", "THESIS_MOTOR", "MOTOR5", "LYNX6_MOTORS")
# --- closed-loop engine and metrics -----------------------------------------
# (the engine function is lynxlab.simulate.simulate: a submodule import would shadow a
#  top-level function of the same name)
_export("lynxlab.simulate", "SimResult", "LoadStep")
_export("lynxlab.metrics", "step_metrics", "StepMetrics", "compare_table")
# --- PID and tuning -----------------------------------------------------------
_export("lynxlab.pid", "PID")
# --- fuzzy ------------------------------------------------------------------
_export("lynxlab.fuzzy", "FuzzyController", "thesis_flc")
# --- supervisory --------------------------------------------------------------
_export("lynxlab.supervisory", "FuzzySupervisor", "FuzzySupervisoryPID")

#: Subpackages and modules reachable as attributes (``lynxlab.thesis`` ...).
_MODULES = (
    "thesis", "kinematics", "symbolic", "motor", "simulate", "metrics", "pid", "tuning",
    "feedforward", "ijc", "fuzzy", "supervisory", "lynx6", "trajectory", "takagi_sugeno",
    "robustness", "sliding_mode", "tables", "viz",
)

__all__ = sorted(_API) + list(_MODULES)


def __getattr__(name: str):
    if name in _API:
        value = getattr(importlib.import_module(_API[name]), name)
        globals()[name] = value
        return value
    if name in _MODULES:
        module = importlib.import_module(f"lynxlab.{name}")
        globals()[name] = module
        return module
    raise AttributeError(f"module 'lynxlab' has no attribute {name!r}")


def __dir__():
    return __all__
