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

import os
import tempfile

import nbclient
from traitlets.config import Config

#: the NotebookClient option that this module changes, and its value here
SHUTDOWN = "immediate"
#: whether the kernels talk over Unix sockets of their own (:func:`ipc_config`)
IPC = os.name == "posix"


def execute(nb, cwd=None, km=None, **kwargs):
    """``nbclient.execute`` with the kernel killed once the last cell has run, talking
    over sockets of its own (:func:`ipc_config`) where the system has them."""
    kwargs.setdefault("shutdown_kernel", SHUTDOWN)
    if km is not None or "config" in kwargs or not IPC:
        return nbclient.execute(nb, cwd=cwd, km=km, **kwargs)
    with tempfile.TemporaryDirectory(prefix="lynxlab-kernel-") as sockets:
        return nbclient.execute(nb, cwd=cwd, config=ipc_config(sockets), **kwargs)


def ipc_config(folder) -> Config:
    """The kernel's five channels as Unix sockets in ``folder``, not TCP ports.

    Over TCP, jupyter_client picks a free port, closes it and writes it into the kernel's
    connection file, and the kernel binds it about a second later: another process may
    take it in between (in CI, beside the test suite's kernels, a heartbeat found its
    port taken: ZMQError "Address already in use", and -W failed the build on the
    traceback). A socket path in a folder of this kernel's own cannot be taken by anyone
    else. (jupyter_client's own IPC default is a path relative to the notebook's folder,
    shared by two notebooks of one chapter run at once, so the folder is given here.)
    """
    cfg = Config()
    cfg.KernelManager.transport = "ipc"
    cfg.KernelManager.ip = os.path.join(str(folder), "kernel")
    return cfg


def install() -> None:
    """Make jupyter-cache's executor (myst-nb's ``force`` and ``cache`` modes) use it."""
    import jupyter_cache.executors.utils as executor_utils

    executor_utils.executenb = execute
