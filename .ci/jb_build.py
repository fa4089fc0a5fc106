"""``jupyter-book build`` with Sphinx's parallel read (``-j``), for the 2-core machine.

Jupyter Book 1.x executes each notebook while Sphinx reads it, and myst-nb is
parallel-read safe, but the ``jupyter-book`` command line has no ``-j``. This shim
passes ``jobs`` to the same ``build_sphinx`` call the command line makes, then runs
the unchanged command line:

    python .ci/jb_build.py [--jobs N] [--execute force|cache|off] build . -W --keep-going --all

``--execute`` overrides ``execute.execute_notebooks`` of ``_config.yml`` for this build
(``cache`` for an instructor's rebuild, ``force`` for CI and the tests).
"""

import functools
import os
import sys

# jsonschema (nbformat's validator) imports rfc3987_syntax if it is installed, which builds
# a parser at import: 1.7 s of CPU (7 s at load 9) before the first notebook starts. It
# serves only the "iri" string format, which no notebook schema uses: go without it.
sys.modules.setdefault("rfc3987_syntax", None)

import doctree_owner  # noqa: E402  (beside this script)
import jupyter_book.cli.main as jb_cli  # noqa: E402
import jupyter_book.sphinx as jb_sphinx  # noqa: E402
import kernel_exit  # noqa: E402  (beside this script)
import read_schedule  # noqa: E402  (beside this script)
import sidebar_toc  # noqa: E402  (beside this script)
import sphinx.application  # noqa: E402
import sphinx.builders  # noqa: E402
import sphinx.util.parallel  # noqa: E402

# a notebook's kernel is killed once its last cell has run, not asked to shut down and
# waited for (kernel_exit.py: 0.3-0.8 s per notebook, 2.6 s when it had not exited by the
# SIGTERM)
kernel_exit.install()
# every page's sidebar from titles-only copies of the tables of contents, made once as the
# write begins (sidebar_toc.py: the full copies were half of the write's CPU)
sidebar_toc.install()
# the explicit signal of a book build (lynxlab.viz.context.static_output): the kernels the
# build starts inherit it and leave pictures, not widgets
os.environ["LYNXLAB_OUTPUT"] = "static"
args = sys.argv[1:]
# The read runs one process more than there are cores, so that no core waits while a
# kernel starts or a page waits for its kernel: forced builds back to back on this 2-core
# machine, 2 processes against 3: 139.7 -> 135.0 s and 138.6 -> 123.5 s. That needs the
# kernels on Unix sockets of their own (kernel_exit.py): over TCP, jupyter_client picks a
# free port, closes it, and the kernel binds it a second later, so another process can
# take it in between, and in CI, beside the test suite's kernels, one heartbeat found its
# port taken (ZMQError: Address already in use; the traceback in a cell's stderr failed
# -W). Where there are no Unix sockets the read stays at two processes, where that race
# was rare. The write, pure CPU, runs a worker per core (_write_parallel).
CORES = os.cpu_count() or 1
jobs = CORES + 1 if kernel_exit.IPC else min(CORES, 2)
execute = None
while args[:1] in (["--jobs"], ["--execute"]):
    if args[0] == "--jobs":
        jobs = int(args[1])
    else:
        execute = args[1]
        if execute not in ("force", "cache", "off", "auto"):
            sys.exit(f"--execute must be force, cache, off or auto, got {execute!r}")
    args = args[2:]
_build = jb_sphinx.build_sphinx
if execute is not None:
    def _build(*a, _inner=_build, **kw):
        kw["confoverrides"] = {**(kw.get("confoverrides") or {}), "nb_execution_mode": execute}
        return _inner(*a, **kw)
if jobs > 1:
    # sphinx-external-toc always loads sphinx_multitoc_numbering, which declares no
    # parallel safety, so Sphinx would warn (fatal under -W) and read serially. Its only
    # action is to replace TocTreeCollector.assign_section_numbers, which Sphinx calls in
    # the main process after all documents are read: it keeps no per-document state, so
    # it is parallel-read safe. Declare that.
    import sphinx_multitoc_numbering as _mtn

    _setup = _mtn.setup

    def _parallel_safe_setup(app):
        meta = _setup(app) or {}
        return {**meta, "parallel_read_safe": True, "parallel_write_safe": True}

    _mtn.setup = _parallel_safe_setup
    _build = functools.partial(_build, jobs=jobs)
# the command line imports build_sphinx from jupyter_book.sphinx when it runs
jb_sphinx.build_sphinx = _build


# Scheduling the parallel read: one notebook per chunk, the slowest first (read_schedule.py)
_state = {}


def _balanced_chunks(docnames, nproc, maxbatch=10, _inner=sphinx.util.parallel.make_chunks):
    if _state.get("writing"):
        return read_schedule.write_chunks(docnames)
    srcdir = _state.get("srcdir")
    if srcdir is None or nproc < 2:
        return _inner(docnames, nproc, maxbatch)
    return read_schedule.chunks(docnames, srcdir, _state.get("recorded"), nproc)


sphinx.builders.make_chunks = _balanced_chunks


# The parallel write on every core, in small chunks. Sphinx's write keeps the main process
# for resolving each doctree (post-transforms, references) and hands the documents to
# jobs - 1 workers, which translate them to HTML: on 2 cores one worker, which was the
# write's bottleneck (a cached rebuild at load 3: the main process resolved the 79
# documents in 26 s, the worker wrote them in 40 s), and it waited for the first of three
# chunks of 27 documents to be resolved before it began. Two workers beside the main
# process, in chunks of a few documents, keep both cores busy from the start (as many
# workers as cores, however many processes the read had).
def _write_parallel(self, docnames, nproc, _inner=sphinx.builders.Builder._write_parallel):
    _state["writing"] = True
    try:
        return _inner(self, docnames, nproc=max(nproc, min(self.app.parallel, CORES)))
    finally:
        _state["writing"] = False


sphinx.builders.Builder._write_parallel = _write_parallel


# The saved doctrees without the live environment (doctree_owner.py: each API page's
# doctree pickled the whole environment with it), and the environment without the pages
# (sphinx-exercise's registry kept every notebook's doctree in it). A read document is
# saved here, in the read's worker process, before its environment goes back to the main.
def _write_doctree(self, docname, doctree, *a, _inner=sphinx.builders.Builder.write_doctree,
                   **kw):
    doctree_owner.rehome(doctree)
    doctree_owner.detach_exercise_nodes(self.env, docname)
    return _inner(self, docname, doctree, *a, **kw)


sphinx.builders.Builder.write_doctree = _write_doctree


# Where the build's time goes: after Sphinx's build, print the read phase (which executes
# the notebooks, several at a time), the write phase, and each notebook's execution time as
# myst-nb recorded it (slowest first); the same table goes to <outdir>/../exec_times.txt.
def _report_times(app, t_start, t_read, wall_start=None):
    import time
    from pathlib import Path

    try:
        from myst_nb.sphinx_ import NbMetadataCollector
    except ImportError:  # pragma: no cover - myst-nb is pinned
        return
    rows = []
    for doc in sorted(app.env.found_docs):
        try:
            data = NbMetadataCollector.get_exec_data(app.env, doc)
        except (KeyError, AttributeError):
            data = None
        if data and data.get("runtime") is not None:
            done = data.get("mtime")
            done = None if done is None or wall_start is None else float(done) - wall_start
            rows.append((float(data["runtime"]), data.get("method", "?"), doc, done))
    rows.sort(reverse=True)
    end = time.perf_counter()
    read = (t_read or end) - t_start
    lines = [f"build times: read (executing notebooks) {read:.1f} s, write "
             f"{end - (t_read or end):.1f} s, total {end - t_start:.1f} s; notebooks executed "
             f"{sum(r[0] for r in rows):.1f} s in all ({len(rows)} with a recorded time)"]
    if rows and t_read and all(r[3] is not None for r in rows):
        # the parallel read's balance: how much of its two cores the notebooks kept busy
        busy = sum(r[0] for r in rows) / (app.parallel * read) if app.parallel > 1 else 1.0
        lines.append(f"  (read with {app.parallel} processes: notebooks busy {100 * busy:.0f} % of "
                     f"them; the last notebook finished {max(r[3] for r in rows):.1f} s in)")
    lines += [f"  {rt:7.1f} s  {method:6s} {doc}" + ("" if done is None else
                                                     f"  (finished at {done:.1f} s)")
              for rt, method, doc, done in rows]
    text = "\n".join(lines)
    print(text, flush=True)
    try:
        (Path(app.outdir).parent / "exec_times.txt").write_text(text + "\n")
    except OSError:
        pass


def _timed_build(self, *a, _inner=sphinx.application.Sphinx.build, **kw):
    import time

    t0, wall0, marks = time.perf_counter(), time.time(), {}
    _state.update(srcdir=self.srcdir, recorded=read_schedule.recorded_times(self.outdir))

    def read_done(app, env):
        marks.setdefault("read", time.perf_counter())
        return []  # (env-updated's handlers return documents to read again: none)

    self.connect("env-updated", read_done)
    self.connect("write-started", lambda app, builder: sidebar_toc.prepare(builder.env))
    try:
        return _inner(self, *a, **kw)
    finally:
        _report_times(self, t0, marks.get("read"), wall0)


sphinx.application.Sphinx.build = _timed_build
sys.exit(jb_cli.main(args, standalone_mode=True))
