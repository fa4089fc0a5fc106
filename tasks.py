#!/usr/bin/env python3
"""One entry point for everything the course needs, on any machine with python3.

    python3 tasks.py book    # build the executed static book into _build/html
                             # (re-runs only changed notebooks; --force runs them all)
    python3 tasks.py test    # the whole test suite (package, notebooks, book with -W)
    python3 tasks.py lab     # open the notebooks in JupyterLab (working copies in work/;
                             # --refresh NOTEBOOK replaces one with a fresh copy)
    python3 tasks.py bench   # run the benchmarks
    python3 tasks.py api     # regenerate book/api/ (one page per public module)
    python3 tasks.py clean   # remove _build and the virtual environment
    python3 tasks.py grade <folder> [--out grades.csv] [--assignment a.toml] [--roster r.csv]
                             # grade saved student notebooks against the exercise catalog
    python3 tasks.py release <assignment.toml> <out> [--students a,b] [--roster r.csv]
                             # the assessment build: student notebooks without solutions

Each command first makes (or refreshes) its own virtual environment in .venv from
the pinned environment.txt and installs lynxlab into it, so nothing but python3
and the package registries is needed. The Makefile only forwards to this file.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
PY = BIN / "python"
STAMP = VENV / ".lynxlab-stamp"


def _argv(cmd) -> list[str]:
    """A command as strings, echoed the way the shell's ``set -x`` does."""
    argv = [str(c) for c in cmd]
    print("+", " ".join(argv), flush=True)
    return argv


def _run(*cmd, env=None, check=True) -> int:
    return subprocess.run(_argv(cmd), cwd=ROOT, env=env, check=check).returncode


def _run_together(*cmds) -> None:
    """Run independent commands at once (a core each) and wait for all; raise
    ``subprocess.CalledProcessError`` for the first that failed."""
    procs = [subprocess.Popen(_argv(cmd), cwd=ROOT) for cmd in cmds]
    for p in procs:
        p.wait()
    for p in procs:
        if p.returncode:
            raise subprocess.CalledProcessError(p.returncode, p.args)


#: The course kernel always draws with matplotlib's inline backend: a kernel that inherits
#: MPLBACKEND=Agg (from a CI job, a shell profile) shows no figure at all, in the book
#: build and in JupyterLab alike.
KERNEL_ENV = {"MPLBACKEND": "module://matplotlib_inline.backend_inline"}


#: One BLAS/OpenMP thread per process (see ensure_env); binder/start exports the same.
THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _kernel_install_args() -> list[str]:
    args = ["-m", "ipykernel", "install", "--sys-prefix", "--name", "python3",
            "--display-name", "Python 3 (lynxlab)"]
    for key, value in KERNEL_ENV.items():
        args += ["--env", key, value]
    return args


def _fingerprint() -> str:
    h = hashlib.sha256()
    for name in ("environment.txt", "pyproject.toml"):
        h.update((ROOT / name).read_bytes())
    h.update(" ".join(_kernel_install_args()).encode())
    return h.hexdigest()


#: ensure_env upgrades an older pip first (see there): the oldest pip measured fast
MIN_PIP = (26, 0)


def _pip_version() -> tuple:
    """The version of the pip in .venv, as a tuple of ints ((0,) if it cannot be read)."""
    found = []
    for info in [*VENV.glob("lib*/python*/site-packages/pip-*.dist-info"),
                 *VENV.glob("Lib/site-packages/pip-*.dist-info")]:  # (Windows layout)
        try:
            found.append(tuple(int(p) for p in info.name[4:-10].split(".")[:2]))
        except ValueError:
            continue
    return max(found, default=(0,))


def _bundled_pip_wheel() -> Path | None:
    """The pip wheel this Python's ``ensurepip`` carries (None if it has none)."""
    try:
        import ensurepip
    except ImportError:  # some distributions split it off (python3-venv)
        return None
    found = sorted(Path(ensurepip.__file__).parent.glob("_bundled/pip-*.whl"))
    return found[-1] if found else None


def _make_venv() -> None:
    """A new .venv with a pip of at least MIN_PIP.

    ``venv`` with pip runs ensurepip, which installs and byte-compiles its bundled (old)
    pip and setuptools, only for ensure_env to replace that pip: 4.5 s of CPU, then 1 s
    for the upgrade. Instead the venv is made without pip and the bundled wheel itself
    (pip runs from its wheel: ``python pip.whl/pip``) installs the recent pip, without
    byte-compiling it: 2.5 s of CPU, 8 s instead of 16 s wall at load 5 (issue 23).
    Without a bundled wheel, or if that fails, it is venv's own ensurepip as before.
    """
    wheel = _bundled_pip_wheel()
    venv.EnvBuilder(with_pip=wheel is None, clear=True).create(VENV)
    if wheel is not None:
        pip_spec = "pip>=" + ".".join(str(p) for p in MIN_PIP)
        rc = _run(PY, wheel / "pip", "install", "--quiet", "--disable-pip-version-check",
                  "--no-compile", pip_spec, check=False)
        if rc != 0:
            _run(PY, "-m", "ensurepip", "--upgrade", "--default-pip")


def ensure_env() -> dict:
    """Create or refresh .venv from environment.txt; return the environment to run in."""
    if not PY.exists():
        print(f"creating virtual environment in {VENV}", flush=True)
        _make_venv()
    if not STAMP.exists() or STAMP.read_text() != _fingerprint():
        # A recent pip installs environment.txt twice as fast: into a fresh venv (load
        # 14.6) pip 23.2.1, which venv bundles with Python 3.11.7, took 185 s, pip 26.3.1
        # 94 s, and the upgrade 9 s. A pip that is already that recent is kept as it is.
        if _pip_version() < MIN_PIP:
            _run(PY, "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
                 "--no-compile", "--upgrade", "pip")
        # --no-compile: byte-compiling all 750 MB of site-packages costs ~40 s of CPU per
        # fresh environment; instead each module is compiled once, on its first import,
        # into the venv (the environment below lets Python write those .pyc files)
        # (--disable-pip-version-check: no look-up of pip's newest version at each call)
        # The package's own editable install takes nothing from environment.txt (--no-deps;
        # its build backend comes in pip's isolated build environment) and touches none of
        # its files, so it runs beside that install, on the other core: pip spends the
        # install's ~20 s mostly on one core, reading every release of each project's index
        # page, and the editable build took another 4.5 s after it (issue 23).
        # (--no-warn-conflicts: lynxlab's own dependencies are still being installed)
        _run_together(
            [PY, "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
             "--no-compile", "-r", "environment.txt"],
            [PY, "-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--no-deps",
             "--no-warn-conflicts", "-e", "."])
        # The notebooks name the kernel "python3": make that this environment's Python,
        # whatever kernels the machine or the user already has.
        _run(PY, *_kernel_install_args())
        STAMP.write_text(_fingerprint())
    env = dict(os.environ)
    env["PATH"] = f"{BIN}{os.pathsep}{env.get('PATH', '')}"
    env["VIRTUAL_ENV"] = str(VENV)
    env["JUPYTER_PATH"] = str(VENV / "share" / "jupyter")
    env["PYTHONHASHSEED"] = "0"
    # The simulations multiply tiny matrices once per sample: a multi-threaded BLAS only
    # adds overhead there (measured 25x slower on 2 cores), and the book build already
    # runs a notebook per core and one more.
    for var in THREAD_VARS:
        env.setdefault(var, "1")
    # No MPLBACKEND here: kernels choose the inline backend (KERNEL_ENV), and scripts and
    # the test process fall back to Agg by themselves on a machine without a display.
    env.pop("MPLBACKEND", None)
    env.pop("PYTHONPATH", None)
    # a shell that sets PYTHONDONTWRITEBYTECODE would make every process compile every
    # module from source again (the venv's packages are installed without .pyc files)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


#: The book build's explicit signal to the kernels it starts (lynxlab.viz.context): leave
#: pictures, not widgets. Set by every build (build_book, cmd_test, .ci/jb_build.py).
BOOK_ENV = {"LYNXLAB_OUTPUT": "static"}


def book_command(out: Path | None = None, *, execute: str = "force",
                 python: Path | str = PY) -> list:
    """The command line that builds the HTML book, warnings as errors (see build_book)."""
    # .ci/jb_build.py is `jupyter-book build` with Sphinx's parallel read (a process per
    # core and one more), so that many notebooks execute at once.
    cmd = [python, ROOT / ".ci" / "jb_build.py", "--execute", execute, "build", ".", "-W",
           "--keep-going"]
    if execute == "force":
        cmd.append("--all")
    if out is not None:
        cmd += ["--path-output", out]
    return cmd


def build_book(env: dict, out: Path | None = None, *, execute: str = "force",
               python: Path | str = PY) -> int:
    """Build the HTML book, warnings as errors.

    ``execute="force"`` runs every notebook (CI, the tests); ``"cache"`` re-runs only the
    notebooks whose code changed since the last build (jupyter-cache, in
    ``_build/.jupyter_cache``) and reuses the stored outputs of the others. ``python``
    is the interpreter that runs the build (the tests pass their own).
    """
    return _run(*book_command(out, execute=execute, python=python), env={**env, **BOOK_ENV},
                check=False)


def cmd_book(args) -> int:
    """``book [--force]``: build the course, re-executing only changed notebooks."""
    unknown = [a for a in args if a != "--force"]
    if unknown:
        print(f"book: unknown option(s) {unknown}; allowed: --force")
        return 2
    import time

    t0 = time.perf_counter()
    env = ensure_env()
    t1 = time.perf_counter()
    rc = build_book(env, execute="force" if "--force" in args else "cache")
    t2 = time.perf_counter()
    # where the time went (the build's own table, per notebook: _build/exec_times.txt)
    print(f"\ntasks.py book: environment {t1 - t0:.1f} s, book build {t2 - t1:.1f} s "
          f"(load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)")
    if rc == 0:
        print(f"The course is in {ROOT / '_build' / 'html' / 'index.html'}")
    return rc


def _nice() -> list:
    """``nice -n 10`` where the system has it (a lower CPU priority), else nothing."""
    nice = shutil.which("nice")
    return [nice, "-n", "10"] if nice and os.name != "nt" else []


def cmd_test(args) -> int:
    """``test [pytest args]``: the whole suite, or the pytest selection given."""
    env = ensure_env()
    script = ROOT / ".ci" / "install_browser.sh"
    if script.exists():
        # Headless Chromium for the browser tests (Debian's package; needs root/apt).
        _run("bash", script, env=env, check=False)
    if args:
        return _run(PY, "-m", "pytest", *args, env=env, check=False)
    # The whole suite. Building the book (every notebook executed) is its longest single
    # step, so it starts first and the tests that do not need it run beside it (niced: the
    # build is the longest path, they fill the idle core), the live-browser ones in a
    # process of their own. The book's own tests (marker
    # "book") start the moment the build is done, beside whatever package tests are still
    # running, and read that build exactly as the built_book fixture would have made it
    # (tests/conftest.py, LYNXLAB_BUILT_BOOK). Nothing in the suite asserts a wall-clock
    # time (a busy machine must not fail a correct course): the speed goals are
    # `tasks.py bench`'s.
    out = ROOT / "_build" / "test-book"
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    log_path, book_log = out / "build.log", out / "book-tests.log"
    browser_log = out / "browser-tests.log"
    print(f"+ (background) book build -> {out}, log {log_path}", flush=True)
    procs = []

    def start(cmd, run_env, **kw):
        procs.append(subprocess.Popen(_argv(cmd), cwd=ROOT, env=run_env, **kw))
        return procs[-1]

    try:
        with open(log_path, "w") as log:
            build = start(book_command(out), {**env, **BOOK_ENV}, stdout=log,
                          stderr=subprocess.STDOUT)
        # the live-browser tests mostly wait (on JupyterLab, kernels, Chromium): in a second
        # process of their own they fill the time the others and the build leave idle
        with open(browser_log, "w") as wlog:
            browser = start([*_nice(), PY, "-m", "pytest", "-m", "browser and not book",
                             "-p", "no:cacheprovider", "--basetemp", out / "pytest-browser"],
                            env, stdout=wlog, stderr=subprocess.STDOUT)
        tests = start([*_nice(), PY, "-m", "pytest", "-m", "not book and not browser"], env)
        build_rc = build.wait()
        book_rc = None
        if build_rc == 0:
            print(f"+ (background) book built; the book's tests run beside the package "
                  f"tests, log {book_log}", flush=True)
            book_env = dict(env, LYNXLAB_BUILT_BOOK=str(out / "_build" / "html"))
            with open(book_log, "w") as blog:
                book = start([PY, "-m", "pytest", "-m", "book", "-p", "no:cacheprovider",
                              "--basetemp", out / "pytest-book"], book_env, stdout=blog,
                             stderr=subprocess.STDOUT)
            book_rc = book.wait()
        rc = tests.wait() | browser.wait()
    finally:
        for proc in procs:  # Ctrl-C or an error here: leave nothing running
            if proc.poll() is None:
                proc.terminate()
                proc.wait()
    print(f"\n--- the live-browser tests ({browser_log}) ---")
    print(browser_log.read_text(), flush=True)
    if build_rc != 0:
        print(log_path.read_text()[-20000:])
        print(f"book build failed (exit {build_rc}): the book's tests cannot run")
        return build_rc
    print(f"\n--- the book's tests ({book_log}) ---")
    print(book_log.read_text(), flush=True)
    return rc | book_rc


#: The working copies ``tasks.py lab`` opens: made from book/ on the first start, then the
#: student's (never overwritten once changed; lynxlab/exercises/working_copy.py), so that
#: running and saving a page never changes the repository's own notebooks.
WORK = ROOT / "work"


def lab_command(args, *, euid: int | None = None) -> list:
    """The JupyterLab command line of ``tasks.py lab``: the working copies in ``work/``, on
    the first chapter (``--allow-root`` when run as root, as on many lab machines and
    containers, where JupyterLab refuses to start without it)."""
    if euid is None:
        euid = os.geteuid() if hasattr(os, "geteuid") else -1
    cmd = [BIN / "jupyter", "lab", f"--ServerApp.root_dir={WORK}",
           WORK / "01_introduction.ipynb", *args]
    if euid == 0 and "--allow-root" not in args:
        cmd.append("--allow-root")
    return cmd


def split_refresh(args) -> tuple[list, list]:
    """``(notebooks to refresh, the other args)`` of ``tasks.py lab [--refresh NB] ...``."""
    refresh, rest, it = [], [], iter(args)
    for a in it:
        if a == "--refresh":
            value = next(it, None)
            if value is None:
                raise ValueError("--refresh needs a notebook, e.g. "
                                 "--refresh 03_pid_control/05_live_pid_tuner.ipynb (or all)")
            refresh.append(value)
        elif a.startswith("--refresh="):
            refresh.append(a.split("=", 1)[1])
        else:
            rest.append(a)
    return refresh, rest


def run_until_interrupted(cmd, env=None, *, stop_timeout: float = 60.0) -> int:
    """Run a server until it ends or Ctrl-C; then stop it cleanly and wait for it.

    The server runs in its own session (so the terminal's Ctrl-C reaches only this
    process) with no terminal input (so it never asks "Shutdown this Jupyter server?").
    Ctrl-C is passed on as SIGTERM, Jupyter's clean stop: it shuts its kernels down and
    removes its runtime files, and this process waits for that, up to ``stop_timeout``
    seconds (a second Ctrl-C passes the stop on again); only a server still running then
    is killed. No KeyboardInterrupt traceback is printed. Returns the server's exit code
    (0 after a stop on Ctrl-C).
    """
    import signal
    import time

    # Ctrl-C only sets a flag, from before the server starts: a KeyboardInterrupt raised
    # between starting it and waiting on it would leave the server running, orphaned
    interrupts = []
    previous = signal.signal(signal.SIGINT, lambda sig, frame: interrupts.append(sig))
    try:
        proc = subprocess.Popen(_argv(cmd), cwd=ROOT, env=env,
                                stdin=subprocess.DEVNULL, start_new_session=os.name != "nt")
        last_stop = None  # when the last Ctrl-C passed the stop on
        while True:
            try:
                rc = proc.wait(timeout=0.1)
                return 0 if last_stop is not None and rc in (0, -signal.SIGTERM) else rc
            except subprocess.TimeoutExpired:
                pass
            if interrupts:
                interrupts.clear()
                if last_stop is None:
                    print("\nCtrl-C: stopping JupyterLab and its kernels ...", flush=True)
                last_stop = time.monotonic()
                proc.send_signal(signal.SIGTERM if os.name != "nt" else signal.CTRL_BREAK_EVENT)
            elif last_stop is not None and time.monotonic() - last_stop > stop_timeout:
                print(f"JupyterLab did not stop within {stop_timeout:g} s: killing it",
                      flush=True)
                proc.kill()
                return proc.wait()
    finally:
        signal.signal(signal.SIGINT, previous)


def cmd_lab(args) -> int:
    """``lab [--refresh NOTEBOOK] [jupyter lab options]``: JupyterLab in the course
    environment on the working copies in work/ (made or updated from book/ first; a copy
    you changed is kept; ``--refresh`` replaces one, keeping yours beside it); Ctrl-C
    stops it."""
    try:
        refresh, rest = split_refresh(args)
    except ValueError as exc:
        print(f"lab: {exc}")
        return 2
    env = ensure_env()
    extra = [a for r in refresh for a in ("--refresh", r)]
    rc = _run(PY, "-m", "lynxlab.exercises.working_copy", ROOT / "book", WORK, *extra,
              env=env, check=False)
    if rc:
        return rc
    print(f"JupyterLab opens your working copies in {WORK} (the book's notebooks in "
          f"{ROOT / 'book'} stay as they are). A copy you have run or edited is yours: it "
          "is never overwritten. For a fresh copy of a page: python3 tasks.py lab --refresh "
          "03_pid_control/05_live_pid_tuner.ipynb (yours is kept beside it).", flush=True)
    return run_until_interrupted(lab_command(rest), env=env)


def cmd_bench(args) -> int:
    """``bench [name ...]``: run benchmarks/bench_*.py (all, or those named); end with one
    table of each goal line they print, the machine's load beside each.

    Exits non-zero when a script fails or any goal line says "NOT met", so that it can be
    run as a check -- on a quiet machine (the load is printed to judge that).
    """
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from _report import parse  # the benchmarks' own line format (not part of the package)

    env = ensure_env()  # (one BLAS thread: small matrices only)
    scripts = sorted((ROOT / "benchmarks").glob("bench_*.py"))
    if args:
        wanted = {a.removeprefix("bench_").removesuffix(".py") for a in args}
        unknown = wanted - {s.stem.removeprefix("bench_") for s in scripts}
        if unknown:
            print(f"bench: no benchmark named {sorted(unknown)}; there are "
                  f"{[s.stem.removeprefix('bench_') for s in scripts]}")
            return 2
        scripts = [s for s in scripts if s.stem.removeprefix("bench_") in wanted]
    rc, goals = 0, []
    for script in scripts:
        print("+", PY, script, flush=True)
        proc = subprocess.run([str(PY), str(script)], cwd=ROOT, env=env, text=True,
                              stdout=subprocess.PIPE)
        print(proc.stdout, end="", flush=True)
        if proc.returncode:
            print(f"{script.name} failed (exit {proc.returncode})")
            rc = 1
        goals += [[script.stem, *row] for row in parse(proc.stdout)]
    return bench_summary(goals) or rc


def bench_summary(goals) -> int:
    """Print the table of goal lines ``[script, what, value, goal, met, note]``; 1 if any
    goal is missed (or none was measured), else 0."""
    if not goals:
        print("\nno goal line was printed")
        return 1
    print("\nSummary (each benchmark's goal lines with the load when measured; load "
          f"average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores at the end)")
    widths = [max(len(r[i]) if i < len(r) else 0 for r in goals) for i in range(6)]
    for r in goals:
        print("  ".join(c.ljust(w) for c, w in zip(r[:6], widths, strict=False)))
    missed = [r for r in goals if len(r) < 5 or r[4] != "met"]
    if missed:
        print(f"\n{len(missed)} of {len(goals)} goals NOT met (on a busy machine, run again "
              "when it is quiet)")
        return 1
    return 0


#: API reference sections: (heading, module-name prefixes), in page order; a module goes to the
#: first section that names it or its package. Sections are sized so that no page's first view
#: passes 2 MB (tests/test_browser_book.py): ~400 KB of autodoc HTML broke it.
API_SECTIONS = (
    ("Kinematics, dynamics and symbolic derivations (Chapter 2, Appendix A, §7)",
     ("lynxlab.kinematics", "lynxlab.dynamics", "lynxlab.symbolic")),
    ("Motor, closed-loop engine and metrics (Chapters 2-3)",
     ("lynxlab.motor", "lynxlab.engine", "lynxlab.metrics")),
    ("PID control (Chapter 3, Appendix B)",
     ("lynxlab.pid", "lynxlab.tuning", "lynxlab.feedforward", "lynxlab.ijc")),
    ("Fuzzy sets, inference and defuzzification (Chapter 4, Appendix C)",
     tuple(f"lynxlab.fuzzy.{m}" for m in ("sets", "membership", "inference", "defuzz", "fast",
                                         "skfuzzy_bridge", "examples", "claims"))),
    ("Fuzzy controllers and learned rule bases (Chapters 4, 7)", ("lynxlab.fuzzy",)),
    ("Fuzzy supervisory control (Chapter 5)", ("lynxlab.supervisory",)),
    ("The book's studies (Chapters 6-7)", ("lynxlab.results",)),
    ("Beyond the thesis (Chapter 7)",
     ("lynxlab.trajectory", "lynxlab.robustness", "lynxlab.sliding_mode")),
    ("Driving the real arm: the SSC-32 (Section 7.9)", ("lynxlab.hardware",)),
    ("Exercises", ("lynxlab.exercises",)),
    ("Live tuners and widgets",
     tuple(f"lynxlab.viz.{m}" for m in ("tuner", "pid_tuner", "flc_tuner", "fsc_tuner",
                                       "context"))),
    ("Visualisation: plots, diagrams and the 3D arm", ("lynxlab.viz",)),
    ("Data, errors and checks", ("lynxlab.thesis", "lynxlab.tables", "lynxlab.checks",
                                 "lynxlab.errors")),
)


def cmd_api(args) -> int:
    """``api``: write the API reference: one page per section of API_SECTIONS.

    Each public module of the package gets its own heading and ``automodule`` on the page of
    its section, and book/api.md indexes them. (One page per section, not per module: every
    page of the book carries the whole navigation, so 90 small pages cost the build more
    than their content.)
    """
    import ast

    pages = ROOT / "book" / "api"
    for old in pages.glob("*.md"):
        old.unlink()
    modules = []
    for path in sorted((ROOT / "lynxlab").rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = rel.parts if rel.name != "__init__" else rel.parts[:-1]
        if any(p.startswith("_") for p in parts) or rel.name == "__init__":
            continue
        modules.append((".".join(parts), ast.get_docstring(ast.parse(path.read_text())) or ""))
    sections: dict[str, list[tuple[str, str]]] = {h: [] for h, _ in API_SECTIONS}
    for name, doc in modules:
        head = next((h for h, prefixes in API_SECTIONS
                     if any(name == p or name.startswith(p + ".") for p in prefixes)), None)
        if head is None:
            print(f"api: {name} fits no section of API_SECTIONS in tasks.py")
            return 1
        summary = re.sub(r":\w+:`~?([^`]+)`", r"`\1`", doc.split("\n\n")[0].replace("\n", " "))
        sections[head].append((name, summary))
    index = ["# API reference", "",
             "Every public module of the `lynxlab` package is documented from its docstrings",
             "when the book is built (`python3 tasks.py api` rewrites these pages). Units are",
             "SI throughout (m, rad, s, V, N·m) unless a name ends in `_deg`. The most used",
             "names are also available at the top level, for example `lynxlab.LYNX6`,",
             "`lynxlab.DCMotor`, `lynxlab.PID` and `lynxlab.simulate` (the engine).", ""]
    for k, (head, mods) in enumerate(sections.items(), start=1):
        if not mods:
            continue
        slug = f"{k:02d}_" + re.sub(r"[^a-z0-9]+", "_", head.split(" (")[0].lower()).strip("_")
        body = [f"# {head}", ""]
        for name, _summary in mods:
            anchor = name.replace(".", "-")
            body += [f"({anchor})=", f"## `{name}`", "", "```{eval-rst}",
                     f".. automodule:: {name}", "   :members:", "   :show-inheritance:",
                     "```", ""]
        (pages / f"{slug}.md").write_text("\n".join(body))
        index += [f"## [{head}](api/{slug}.md)", ""]
        index += [f"- {{ref}}`{name} <{name.replace('.', '-')}>`: {summary}"
                  for name, summary in mods]
        index.append("")
    (ROOT / "book" / "api.md").write_text("\n".join(index))
    print(f"wrote {len(modules)} modules on {sum(bool(m) for m in sections.values())} API pages")
    return 0


#: Options of grade/release whose value is a path (made absolute before _run).
_PATH_OPTIONS = ("--out", "--assignment", "--roster")


def cmd_grade(args) -> int:
    """``grade <folder> [--out grades.csv]``: grade saved student notebooks (nothing is run).

    The answers are read from the check outputs the students saved and checked again
    against lynxlab.exercises.CATALOG in the course environment (see README.md).
    """
    if not args or args[0].startswith("-"):
        print("usage: python3 tasks.py grade <folder> [--out grades.csv] "
              "[--assignment a.toml] [--roster roster.csv]")
        return 2
    # _run works in the repository root: make the instructor's paths absolute first.
    paths = [str(Path(a).resolve()) if i == 0 or args[i - 1] in _PATH_OPTIONS else a
             for i, a in enumerate(args)]
    env = ensure_env()
    return _run(PY, "-m", "lynxlab.exercises.grading", *paths, env=env, check=False)


def cmd_release(args) -> int:
    """``release <assignment.toml> <out> [--students a,b] [--roster roster.csv]``: write the
    assessment build (student notebooks without solutions, check() recording only)."""
    if len(args) < 2 or args[0].startswith("-") or args[1].startswith("-"):
        print("usage: python3 tasks.py release <assignment.toml> <out> [--students a,b] "
              "[--roster roster.csv]")
        return 2
    paths = [str(Path(a).resolve()) if i < 2 or args[i - 1] in _PATH_OPTIONS else a
             for i, a in enumerate(args)]
    env = ensure_env()
    return _run(PY, "-m", "lynxlab.exercises.release", *paths, env=env, check=False)


def cmd_clean(args) -> int:
    for path in (ROOT / "_build", VENV):
        shutil.rmtree(path, ignore_errors=True)
    return 0


COMMANDS = {"book": cmd_book, "test": cmd_test, "lab": cmd_lab, "bench": cmd_bench,
            "api": cmd_api, "clean": cmd_clean, "grade": cmd_grade, "release": cmd_release}


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in COMMANDS:
        print(__doc__)
        return 2
    return COMMANDS[argv[0]](argv[1:])


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
