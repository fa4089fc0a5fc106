"""How ``tasks.py`` makes a fresh .venv (issue 23: the environment's fixed cost)."""

from __future__ import annotations

import subprocess

import pytest
from conftest import _tasks

tasks = _tasks()


def _record(monkeypatch, tmp_path, wheel, rc=0):
    made, calls = [], []

    class Builder:
        def __init__(self, *, with_pip, clear):
            made.append(with_pip)

        def create(self, path):
            pass

    def run(*cmd, check=True, **kw):
        calls.append([str(c) for c in cmd])
        return rc if not check else 0

    monkeypatch.setattr(tasks.venv, "EnvBuilder", Builder)
    monkeypatch.setattr(tasks, "_run", run)
    monkeypatch.setattr(tasks, "_bundled_pip_wheel", lambda: wheel)
    monkeypatch.setattr(tasks, "VENV", tmp_path / ".venv")
    monkeypatch.setattr(tasks, "PY", tmp_path / ".venv" / "bin" / "python")
    tasks._make_venv()
    return made, calls


def test_a_fresh_venv_gets_the_recent_pip_from_the_bundled_wheel(tmp_path, monkeypatch):
    # no ensurepip (it installs and byte-compiles the old pip only for it to be replaced):
    # the bundled wheel installs pip >= MIN_PIP, uncompiled, into a venv made without pip
    wheel = tmp_path / "pip-23.2.1-py3-none-any.whl"
    made, calls = _record(monkeypatch, tmp_path, wheel)
    assert made == [False]
    assert len(calls) == 1
    cmd = calls[0]
    assert cmd[1] == str(wheel / "pip") and cmd[2] == "install" and "--no-compile" in cmd
    assert cmd[-1] == "pip>=" + ".".join(map(str, tasks.MIN_PIP))


def test_without_a_bundled_wheel_or_when_it_fails_venv_uses_ensurepip(tmp_path, monkeypatch):
    made, calls = _record(monkeypatch, tmp_path, None)
    assert made == [True] and calls == []
    made, calls = _record(monkeypatch, tmp_path, tmp_path / "pip-x.whl", rc=1)
    assert made == [False]
    assert calls[-1][1:] == ["-m", "ensurepip", "--upgrade", "--default-pip"]


def test_the_bundled_wheel_is_a_pip_that_runs():
    wheel = tasks._bundled_pip_wheel()
    if wheel is None:  # a Python without ensurepip's wheels: the ensurepip path is taken
        return
    assert wheel.name.startswith("pip-") and wheel.is_file()
    out = subprocess.run([tasks.sys.executable, str(wheel / "pip"), "--version"],
                         capture_output=True, text=True, check=True).stdout
    assert out.startswith("pip ")



def _waits_for(mine, other):
    """A command that marks ``mine`` and exits 0 once ``other`` is marked (1 after 10 s)."""
    return [tasks.sys.executable, "-c",
            "import pathlib, sys, time\n"
            f"pathlib.Path({str(mine)!r}).touch()\n"
            "for _ in range(1000):\n"
            f"    if pathlib.Path({str(other)!r}).exists(): sys.exit(0)\n"
            "    time.sleep(0.01)\n"
            "sys.exit(1)\n"]


def test_commands_run_together_are_running_at_the_same_time(tmp_path):
    # the editable install runs beside environment.txt's (ensure_env): each of these two
    # ends only once it has seen the other start, which one after the other cannot do
    a, b = tmp_path / "a", tmp_path / "b"
    tasks._run_together(_waits_for(a, b), _waits_for(b, a))


def test_a_failure_of_any_command_run_together_raises(tmp_path):
    py = tasks.sys.executable
    with pytest.raises(subprocess.CalledProcessError) as err:
        tasks._run_together([py, "-c", "pass"], [py, "-c", "raise SystemExit(3)"])
    assert err.value.returncode == 3
