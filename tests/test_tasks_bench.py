"""``python3 tasks.py bench``: a check that fails when a goal is missed (issue 23)."""

from __future__ import annotations

import sys

from conftest import ROOT, _tasks

sys.path.insert(0, str(ROOT / "benchmarks"))
from _report import goal_line, parse  # noqa: E402

tasks = _tasks()


def test_a_missed_goal_makes_bench_fail(capsys):
    met = goal_line("fast thing", 1.0, "ms", 2.0)
    missed = goal_line("slow thing", 3.0, "ms", 2.0, note="max 4 ms")
    speedup = goal_line("speed-up", 60.0, "x", 50.0, at_most=False)
    assert "load " in met and "max 4 ms; load " in missed  # every line carries the load
    assert " ms/1e6 loop" in met  # and the host's speed when it was printed
    rows = [["bench_x", *r] for r in parse("\n".join([met, speedup]))]
    assert tasks.bench_summary(rows) == 0
    rows = [["bench_x", *r] for r in parse("\n".join([met, missed, speedup]))]
    assert tasks.bench_summary(rows) == 1
    out = capsys.readouterr().out
    assert "1 of 3 goals NOT met" in out and "slow thing" in out
    assert tasks.bench_summary([]) == 1  # nothing measured is no pass


def test_a_fresh_environment_upgrades_pip_only_when_it_is_old(tmp_path, monkeypatch):
    # pip 26 installs environment.txt in half the time of the pip venv bundles (issue 23):
    # an older pip is upgraded first, a recent one is not (the upgrade costs ~9 s)
    t = tasks  # (monkeypatch puts its paths back)
    venv_dir = tmp_path / ".venv"
    site = venv_dir / "lib" / "python3.11" / "site-packages"
    site.mkdir(parents=True)
    (venv_dir / "bin").mkdir()
    (venv_dir / "bin" / "python").write_text("")
    monkeypatch.setattr(t, "VENV", venv_dir)
    monkeypatch.setattr(t, "PY", venv_dir / "bin" / "python")
    monkeypatch.setattr(t, "STAMP", venv_dir / ".stamp")
    calls = []
    monkeypatch.setattr(t, "_run", lambda *cmd, **kw: calls.append([str(c) for c in cmd]))
    monkeypatch.setattr(t, "_run_together",
                        lambda *cmds: calls.extend([str(c) for c in cmd] for cmd in cmds))

    def upgrades(pip_dist):
        for old in site.glob("pip-*"):
            old.rmdir()
        (site / pip_dist).mkdir()
        calls.clear()
        t.STAMP.unlink(missing_ok=True)
        t.ensure_env()
        assert any("environment.txt" in c for c in calls)  # the install itself runs
        return any("--upgrade" in c and "pip" in c for c in calls)

    assert t._pip_version() == (0,)
    assert not upgrades("pip-26.3.1.dist-info")
    assert t._pip_version() == (26, 3)
    assert upgrades("pip-23.2.1.dist-info")


def _imports_from_lynxlab(script):
    import ast

    tree = ast.parse(script.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("lynxlab"):
            for alias in node.names:
                yield node.module, alias.name


def test_every_benchmark_imports_names_the_package_has():
    # `tasks.py bench` runs every script, and a script that no longer imports fails it
    # (bench_learning still imported inference_study from where it had moved away)
    import importlib.util

    scripts = sorted((ROOT / "benchmarks").glob("bench_*.py"))
    assert scripts
    missing = [f"{s.name}: from {mod} import {name}" for s in scripts
               for mod, name in _imports_from_lynxlab(s)
               if not hasattr(importlib.import_module(mod), name)
               and importlib.util.find_spec(f"{mod}.{name}") is None]
    assert not missing, missing


def test_the_hardware_benchmark_runs_on_the_strict_emulator():
    # it streams to a fresh emulator as to a board just switched on (no pulse yet: the
    # pose is confirmed) at a baud rate whose wire carries its rates; one it cannot carry
    # is refused and reported, not a crash. Only the exit status is checked (no timing).
    import subprocess

    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_hardware.py"),
                          "0.05"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "quintic move at 50 Hz:" in out.stdout
