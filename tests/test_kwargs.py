"""Meta-test: every public callable taking ``**kwargs`` rejects an unknown keyword.

A misspelt option (``u_limt=12``) must raise a TypeError naming it where it is typed -- not
be swallowed, not fail later (at ``reset``) and not surface as another library's
AttributeError.  The walk is the one of ``test_docstrings.py``; each callable found with
a ``**kwargs`` parameter needs an entry in :data:`CALLS` (a cheap valid call to which the
bogus keyword is added), so a new one cannot be forgotten.  The pattern is
python-control's ``kwargs_test.py``.
"""

from __future__ import annotations

import inspect
import warnings

import numpy as np
import pytest
from test_docstrings import DEFINITIONS

BOGUS = "bogus_keyword_xyz"


def _run():
    from lynxlab.engine import simulate
    from lynxlab.motor import LYNX6_MOTORS
    from lynxlab.pid import PID

    return simulate(LYNX6_MOTORS[:1], PID(1.0, 0.0, 0.0), 0.1, t_end=0.005, dt=1e-3)


def _structure():
    # the FLC's system (example_system's structure does not rebuild: its singleton output
    # terms fail Variable's coverage check -- reported, not this test's business)
    from lynxlab.fuzzy.flc import thesis_flc

    return thesis_flc().system.structure()


def _tuner(module, cls):
    import importlib

    return getattr(importlib.import_module(f"lynxlab.viz.{module}"), cls)


def _fsc(**kw):
    from lynxlab.supervisory import FuzzySupervisoryPID

    return FuzzySupervisoryPID((1.0, 2.0), (0.0, 1.0), (0.0, 0.1), **kw)


def _load_deviation(**kw):
    from lynxlab.engine.loads import LoadStep
    from lynxlab.ijc import load_deviation_deg
    from lynxlab.pid import PID

    return load_deviation_deg(lambda: PID(1.0), [LoadStep(0.001, 0.01, 0)], t_end=0.005, **kw)


def _ik_position(**kw):
    from lynxlab.kinematics.lynx6 import LYNX6

    return LYNX6.ik_position([0.2, 0.0, 0.1], 0.0, **kw)


def _ik_position_many(**kw):
    from lynxlab.kinematics.lynx6 import LYNX6

    return LYNX6.ik_position_many([[0.2, 0.0, 0.1]], 0.0, **kw)


def _from_structure(**kw):
    from lynxlab.fuzzy.inference import MamdaniSystem

    return MamdaniSystem.from_structure(_structure(), **kw)


def _thesis_pid(**kw):
    from lynxlab.ijc import course_pid

    return course_pid(**kw)


def _fsc_controller(**kw):
    from lynxlab.motor import LYNX6_MOTORS
    from lynxlab.results.case_study import fsc_controller

    return fsc_controller(LYNX6_MOTORS, **kw)


def _show(**kw):
    from lynxlab.viz import arm3d

    return arm3d.show(**kw)


def _animate(**kw):
    from lynxlab.viz import arm3d

    return arm3d.animate(np.linspace(0.0, 1.0, 3), np.zeros((3, 5)), **kw)


def _widget(**kw):
    from lynxlab.viz.meshcat_widget import MeshcatWidget

    return MeshcatWidget(None, **kw)


def _plot_run(**kw):
    import matplotlib

    matplotlib.use("Agg")
    from lynxlab.viz.runs import plot_run

    return plot_run(_run(), **kw)


def _update(**kw):
    return _tuner("pid_tuner", "PIDTuner")().update(**kw)


def _two_points(**kw):
    from lynxlab.hardware.calibration import ServoCalibration

    return ServoCalibration.from_two_points("base", 0, 0.0, 1500.0, 1.0, 2000.0, **kw)


def _connect(**kw):
    from lynxlab.hardware.driver import connect

    arm = connect(None, **kw)
    arm.close()
    return arm


#: qualified name -> a valid call that accepts the extra keyword arguments it is given
CALLS = {
    "lynxlab.hardware.calibration.ServoCalibration.from_two_points": _two_points,
    "lynxlab.hardware.driver.connect": _connect,
    "lynxlab.engine.result.RunResult.plot": lambda **kw: _run().plot(**kw),
    "lynxlab.fuzzy.inference.MamdaniSystem.from_structure": _from_structure,
    "lynxlab.ijc.course_pid": _thesis_pid,
    "lynxlab.ijc.load_deviation_deg": _load_deviation,
    "lynxlab.kinematics.lynx6.Lynx6.ik_position": _ik_position,
    "lynxlab.kinematics.lynx6.Lynx6.ik_position_many": _ik_position_many,
    "lynxlab.results.case_study.fsc_controller": _fsc_controller,
    "lynxlab.supervisory.controller.FuzzySupervisoryPID": _fsc,
    "lynxlab.viz.arm3d.show": _show,
    "lynxlab.viz.arm3d.animate": _animate,
    "lynxlab.viz.flc_tuner.FLCTuner": lambda **kw: _tuner("flc_tuner", "FLCTuner")(**kw),
    "lynxlab.viz.fsc_tuner.FSCTuner": lambda **kw: _tuner("fsc_tuner", "FSCTuner")(**kw),
    "lynxlab.viz.pid_tuner.PIDTuner": lambda **kw: _tuner("pid_tuner", "PIDTuner")(**kw),
    # the abstract base is reached through a concrete tuner
    "lynxlab.viz.tuner.Tuner": lambda **kw: _tuner("pid_tuner", "PIDTuner")(**kw),
    "lynxlab.viz.tuner.Tuner.update": _update,
    "lynxlab.viz.meshcat_widget.MeshcatWidget": _widget,
    "lynxlab.viz.runs.plot_run": _plot_run,
}

FOUND = sorted(q for q, _, params in DEFINITIONS
               if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params))


def test_every_kwargs_callable_has_a_call():
    assert FOUND == sorted(CALLS), "add a call to CALLS (or remove a stale one)"


@pytest.mark.parametrize("qual", FOUND)
def test_unknown_keyword_is_a_type_error_naming_it(qual):
    with warnings.catch_warnings():
        # a keyword swallowed with only a DeprecationWarning (traitlets) is not rejected
        warnings.simplefilter("error", DeprecationWarning)
        with pytest.raises(TypeError, match=BOGUS):
            CALLS[qual](**{BOGUS: 1})


@pytest.mark.parametrize("qual", ["lynxlab.supervisory.controller.FuzzySupervisoryPID",
                                  "lynxlab.results.case_study.fsc_controller"])
def test_a_misspelt_pid_option_fails_at_construction(qual):
    with pytest.raises(TypeError, match=r"unknown keyword\(s\) 'u_limt' for "
                                        r"FuzzySupervisoryPID; allowed: .*'u_limit'"):
        CALLS[qual](u_limt=12.0)


def test_known_keywords_pass_through():
    from lynxlab.checks import known_keywords

    assert known_keywords("f", {"a": 1}, ("a", "b")) is None
    with pytest.raises(TypeError, match=r"unknown keyword\(s\) 'c', 'd' for f; allowed: 'a'"):
        known_keywords("f", {"d": 1, "c": 2}, ("a",))
