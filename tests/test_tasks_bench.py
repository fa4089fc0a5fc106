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
