"""The book build's parallel read order (.ci/read_schedule.py, used by .ci/jb_build.py)."""

from __future__ import annotations

import importlib.util
import multiprocessing
import os

import pytest
from conftest import ROOT

_spec = importlib.util.spec_from_file_location("read_schedule", ROOT / ".ci" / "read_schedule.py")
rs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(rs)


def _book(tmp_path, names):
    for n in names:
        p = tmp_path / f"{n}.ipynb"
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text("{}")
    return tmp_path


def test_notebooks_are_read_one_per_chunk_slowest_first(tmp_path):
    nbs = ["a/fast", "a/slow", "b/middle", "b/unknown"]
    src = _book(tmp_path, nbs)
    docs = sorted(nbs + ["a/page", "b/page", "intro", "z/p1", "z/p2", "z/p3"])
    recorded = {"a/fast": 1.0, "a/slow": 40.0, "b/middle": 12.0}
    notebooks, others = rs.read_order(docs, src, recorded)
    # an unrecorded notebook counts as DEFAULT_NOTEBOOK_S (3 s): between 12 s and 1 s
    assert notebooks == ["a/slow", "b/middle", "b/unknown", "a/fast"]
    assert others == [d for d in docs if d not in nbs]
    chunks = rs.chunks(docs, src, recorded, nproc=2)
    assert sorted(d for c in chunks for d in c) == docs  # every document once
    # handed over so that ParallelTasks (first two, then last-added first) starts them in
    # read_order's order
    started = chunks[:2] + chunks[2:][::-1]
    assert started[:4] == [[d] for d in notebooks]
    assert all(len(c) <= rs.OTHERS_PER_CHUNK for c in started[4:])


def test_api_pages_are_slow_documents_each_read_alone(tmp_path):
    # autodoc pages took up to 2.5 s each; four to a chunk behind the notebooks, two such
    # chunks were the read's last 7-11 s (issue 23)
    src = _book(tmp_path, ["a/nb"])
    (tmp_path / "api").mkdir()
    (tmp_path / "api" / "big.md").write_text("```{eval-rst}\n.. automodule:: x\n```\n" * 20)
    (tmp_path / "api" / "small.md").write_text("```{eval-rst}\n.. automodule:: y\n```\n")
    (tmp_path / "intro.md").write_text("# Intro\n")
    docs = ["a/nb", "api/big", "api/small", "intro", "p1", "p2"]
    slow, others = rs.read_order(docs, src, {"a/nb": 1.0})
    assert slow == ["api/big", "a/nb", "api/small"]  # 20 x AUTOMODULE_S = 3 s > 1 s > 0.15 s
    assert others == ["intro", "p1", "p2"]
    chunks = rs.chunks(docs, src, {"a/nb": 1.0}, nproc=2)
    started = chunks[:2] + chunks[2:][::-1]
    assert started == [["api/big"], ["a/nb"], ["api/small"], ["intro", "p1", "p2"]]


def test_recorded_times_are_read_from_the_last_build(tmp_path):
    out = tmp_path / "_build" / "html"
    assert rs.recorded_times(out) == {}
    out.mkdir(parents=True)
    (tmp_path / "_build" / "exec_times.txt").write_text(
        "build times: read 1 s\n  (read with 2 processes: ...)\n"
        "     47.1 s  force  book/07/learned  (finished at 120.0 s)\n"
        "      2.3 s  cache  book/c/rules\n")
    assert rs.recorded_times(out) == {"book/07/learned": 47.1, "book/c/rules": 2.3}


def _record(path, name, go=None):
    import time

    # the first task runs until every task is handed over, as a notebook does in the build
    for _ in range(400):
        if go is None or go.exists():
            break
        time.sleep(0.025)
    with open(path, "a") as f:
        f.write(name + "\n")


@pytest.mark.skipif(os.name == "nt", reason="Sphinx forks its workers")
def test_sphinx_starts_the_chunks_in_the_order_the_schedule_assumes(tmp_path):
    # the pinned Sphinx's ParallelTasks starts nproc tasks at once, then the waiting ones
    # last-added first; chunks() hands the rest over reversed for it. A Sphinx that
    # changes this fails here.
    if "fork" not in multiprocessing.get_all_start_methods():
        pytest.skip("no fork")
    from sphinx.util.parallel import ParallelTasks

    log = tmp_path / "started.txt"
    order = [f"c{k}" for k in range(6)]
    # with one process the start order is the finish order; chunks() relies on the same
    # rule for the tasks after the first nproc
    go = tmp_path / "go"
    tasks = ParallelTasks(1)
    handed = order[:1] + order[1:][::-1]
    for name in handed:
        tasks.add_task(lambda arg: _record(*arg), (log, name, go if name == handed[0] else None))
    go.write_text("")
    tasks.join()
    assert log.read_text().split() == order


def test_the_parallel_write_gets_small_chunks_in_document_order():
    # jb_build.py writes on every core in chunks of a few documents (issue 23: one worker
    # with three chunks of 27 was the write's bottleneck)
    docs = [f"d{i:02d}" for i in range(79)]
    out = rs.write_chunks(docs)
    assert [d for chunk in out for d in chunk] == docs
    assert max(map(len, out)) == rs.WRITE_PER_CHUNK and len(out) == -(-79 // rs.WRITE_PER_CHUNK)
    assert rs.write_chunks([]) == []
