"""``jupyter-book build`` with Sphinx's parallel read (``-j``), for the 2-core machine.

Jupyter Book 1.x executes each notebook while Sphinx reads it, and myst-nb is
parallel-read safe, but the ``jupyter-book`` command line has no ``-j``. This shim
passes ``jobs`` to the same ``build_sphinx`` call the command line makes, then runs
the unchanged command line:

    python .ci/jb_build.py [--jobs N] build . -W --keep-going --all
"""

import functools
import os
import sys

import jupyter_book.cli.main as jb_cli
import jupyter_book.sphinx as jb_sphinx

args = sys.argv[1:]
jobs = min(os.cpu_count() or 1, 2)
if args[:1] == ["--jobs"]:
    jobs, args = int(args[1]), args[2:]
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
    # the command line imports build_sphinx from jupyter_book.sphinx when it runs
    jb_sphinx.build_sphinx = functools.partial(jb_sphinx.build_sphinx, jobs=jobs)
sys.exit(jb_cli.main(args, standalone_mode=True))
