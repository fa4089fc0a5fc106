"""The live session's edges: ``tasks.py lab`` as root and on Ctrl-C, the live/static switch,
Binder's thread settings (issue 21, item 7). No browser needed."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest
from conftest import ROOT, _tasks

tasks = _tasks()


def test_lab_adds_allow_root_only_for_root():
    assert "--allow-root" in tasks.lab_command([], euid=0)
    assert "--allow-root" not in tasks.lab_command([], euid=1000)
    assert tasks.lab_command(["--allow-root"], euid=0).count("--allow-root") == 1
    cmd = [str(c) for c in tasks.lab_command(["--no-browser"], euid=1000)]
    work = tasks.ROOT / "work"
    assert cmd[1:] == ["lab", f"--ServerApp.root_dir={work}", str(work / "01_introduction.ipynb"),
                       "--no-browser"]


# A stand-in for JupyterLab: on SIGTERM it "shuts its kernels down" for 0.8 s (longer than
# the 0.25 s after which subprocess.run kills a child on Ctrl-C), then removes its runtime
# file and exits 0; a SIGINT of its own (the terminal's Ctrl-C reaching it) is recorded.
FAKE_SERVER = textwrap.dedent("""
    import os, signal, sys, time
    runtime = sys.argv[1]
    open(runtime, "w").write("running")
    got = []
    def stop(sig, frame):
        time.sleep(0.8)
        os.remove(runtime)
        open(runtime + ".log", "w").write(" ".join(got + ["TERM"]))
        sys.exit(0)
    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, lambda s, f: got.append("INT"))
    while True:
        time.sleep(0.05)
""")

RUNNER = textwrap.dedent("""
    import importlib.util, sys
    spec = importlib.util.spec_from_file_location("t", sys.argv[1])
    t = importlib.util.module_from_spec(spec); spec.loader.exec_module(t)
    sys.exit(t.run_until_interrupted([sys.executable, "-c", sys.argv[2], sys.argv[3]]))
""")


@pytest.mark.skipif(os.name == "nt", reason="POSIX signals")
def test_ctrl_c_stops_the_server_cleanly_and_waits_for_it(tmp_path):
    runtime = tmp_path / "jpserver.json"
    # its own process group, like a shell's foreground job: Ctrl-C goes to the whole group
    proc = subprocess.Popen([sys.executable, "-c", RUNNER, str(ROOT / "tasks.py"),
                             FAKE_SERVER, str(runtime)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.monotonic() + 60
    while not runtime.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert runtime.exists(), proc.communicate(timeout=10)
    os.killpg(proc.pid, signal.SIGINT)  # the terminal's Ctrl-C
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, (out, err)
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert "stopping JupyterLab" in out
    # the server got the clean stop (not the Ctrl-C itself: it runs in its own session),
    # and was not killed before it finished it
    assert not runtime.exists()
    assert (tmp_path / "jpserver.json.log").read_text() == "TERM"


# Ctrl-C the moment the server has started, before the runner waits on it: the server
# must still get its stop and the runner must exit cleanly (no orphaned server).
EARLY_RUNNER = textwrap.dedent("""
    import importlib.util, os, signal, subprocess, sys
    spec = importlib.util.spec_from_file_location("t", sys.argv[1])
    t = importlib.util.module_from_spec(spec); spec.loader.exec_module(t)
    real = subprocess.Popen
    def popen(*a, **k):
        p = real(*a, **k)
        os.kill(os.getpid(), signal.SIGINT)
        return p
    t.subprocess.Popen = popen
    sys.exit(t.run_until_interrupted([sys.executable, "-c", sys.argv[2], sys.argv[3]]))
""")


@pytest.mark.skipif(os.name == "nt", reason="POSIX signals")
def test_a_ctrl_c_right_after_the_start_still_stops_the_server(tmp_path):
    runtime = tmp_path / "jpserver.json"
    server = FAKE_SERVER.replace('write("running")', 'write(str(os.getpid()))')
    proc = subprocess.Popen([sys.executable, "-c", EARLY_RUNNER, str(ROOT / "tasks.py"),
                             server, str(runtime)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=60)
        assert proc.returncode == 0, (out, err)
        assert "Traceback" not in err, err
        assert "stopping JupyterLab" in out
        time.sleep(1.5)  # a server that started late has had time to write its pid
        if runtime.exists():  # it started: then it must have been stopped
            pid = int(runtime.read_text())
            with pytest.raises(ProcessLookupError):
                os.kill(pid, 0)
    finally:
        if runtime.exists() and runtime.read_text().isdigit():
            try:
                os.kill(int(runtime.read_text()), signal.SIGKILL)
            except ProcessLookupError:
                pass


def test_live_or_static_rests_on_the_variable_only(monkeypatch):
    from lynxlab.viz import context

    for var in ("LYNXLAB_OUTPUT", "LYNXLAB_3D_MODE"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setattr(context, "in_kernel", lambda: True)
    # a kernel started from a folder whose name holds an executor's name is live
    for parent in ("/usr/bin/python -m ipykernel_launcher -f /home/me/pytest-notes/k.json",
                   "/x/.venv/bin/python /x/.venv/bin/jupyter-book build .", ""):
        monkeypatch.setattr(context, "_parent_cmdline", lambda p=parent: p)
        assert context.static_output() is False, parent
    monkeypatch.setenv("LYNXLAB_OUTPUT", "static")
    assert context.static_output() is True
    monkeypatch.setenv("LYNXLAB_OUTPUT", "live")
    assert context.static_output() is False


def test_every_book_build_sets_the_static_signal(monkeypatch):
    seen = {}

    def fake_run(*cmd, env=None, check=True):
        seen.update(env)
        return 0

    monkeypatch.setattr(tasks, "_run", fake_run)
    tasks.build_book({"PATH": os.environ.get("PATH", "")})
    assert seen["LYNXLAB_OUTPUT"] == "static"
    assert tasks.BOOK_ENV == {"LYNXLAB_OUTPUT": "static"}
    shim = (ROOT / ".ci" / "jb_build.py").read_text()
    assert 'os.environ["LYNXLAB_OUTPUT"] = "static"' in shim


@pytest.mark.skipif(os.name == "nt", reason="bash script")
def test_binder_kernels_get_the_same_thread_settings():
    start = ROOT / "binder" / "start"
    assert os.access(start, os.X_OK), "binder/start must be executable (repo2docker runs it)"
    env = {k: v for k, v in os.environ.items() if k not in tasks.THREAD_VARS}
    out = subprocess.run([str(start), "env"], env=env, capture_output=True, text=True,
                         check=True).stdout
    got = dict(line.split("=", 1) for line in out.splitlines() if "=" in line)
    for var in tasks.THREAD_VARS:
        assert got.get(var) == "1", var
