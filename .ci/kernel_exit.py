"""How the book build ends a notebook's kernel once every cell has run (.ci/jb_build.py).

myst-nb executes a notebook through jupyter-cache's ``single_nb_execution``, which calls
``nbclient.execute`` with nbclient's default ``shutdown_kernel="graceful"``: a
``shutdown_request`` on the control channel, then jupyter_client polls every 0.1 s for
the process to exit, sends SIGTERM after half of ``shutdown_wait_time`` (2.5 s) and SIGKILL
after the rest. In a forced build of the book on the 2-core machine the graceful exit took
0.3-0.8 s per notebook (48 kernels) and 2.6 s for the one kernel that had not exited when
the SIGTERM came; the reader waits for all of it, because each read process runs its
notebooks one after the other.

By then nothing is left to wait for: nbclient returns from a cell only after the kernel
reported it idle and every output of it arrived, and whatever a cell writes to disk is
written before it returns. So the build ends the kernel as ``shutdown_kernel="immediate"``
does: SIGKILL to the kernel's process group (jupyter_client starts each kernel in a new
session), which also ends any process a cell started. What a killed kernel never runs
are its exit handlers (``atexit``, IPython's history save): the book uses none
(tests/test_kernel_exit.py shows the difference).
"""

from __future__ import annotations

import nbclient

#: the NotebookClient option that this module changes, and its value here
SHUTDOWN = "immediate"


def execute(nb, cwd=None, km=None, **kwargs):
    """``nbclient.execute`` with the kernel killed once the last cell has run."""
    kwargs.setdefault("shutdown_kernel", SHUTDOWN)
    return nbclient.execute(nb, cwd=cwd, km=km, **kwargs)


def install() -> None:
    """Make jupyter-cache's executor (myst-nb's ``force`` and ``cache`` modes) use it."""
    import jupyter_cache.executors.utils as executor_utils

    executor_utils.executenb = execute
