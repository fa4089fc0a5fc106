"""A fresh ``python3 tasks.py book``: what a user on a new machine waits for (issue 23).

    python3 benchmarks/bench_book.py

Clones the repository's committed state into a temporary folder (no ``.venv``, no
``_build``: nothing of this checkout is reused) and runs ``python3 tasks.py book --force``
there, which makes the virtual environment from ``environment.txt``, executes every
notebook and writes the HTML book. Prints the environment's and the build's time as that
command reports them, the build's own split (read/execute and write, from
``_build/exec_times.txt``) and one goal line for the whole: a fresh book in at most 180 s on
this 2-core machine. It takes as long as it measures (minutes) and needs the package
registries, like the README's command.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _report import goal_line, load

ROOT = Path(__file__).resolve().parents[1]
GOAL_S = 180.0

if __name__ == "__main__":
    with tempfile.TemporaryDirectory(prefix="lynxlab-fresh-book-") as tmp:
        clone = Path(tmp) / "lynxlab"
        subprocess.run(["git", "clone", "--quiet", str(ROOT), str(clone)], check=True)
        env = {k: v for k, v in os.environ.items()
               if k not in ("VIRTUAL_ENV", "PYTHONPATH", "JUPYTER_PATH")}
        print(f"fresh clone in {clone}; {load()}", flush=True)
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "tasks.py", "book", "--force"], cwd=clone,
                              env=env, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        out = proc.stdout + proc.stderr
        if proc.returncode != 0:
            print(out[-5000:])
            sys.exit(f"the fresh build failed (exit {proc.returncode})")
        m = re.search(r"environment ([\d.]+) s, book build ([\d.]+) s", out)
        times = (clone / "_build" / "exec_times.txt")
        split = times.read_text().splitlines()[0] if times.exists() else "(no exec_times.txt)"
        if m:
            print(f"environment {float(m[1]):.1f} s, book build {float(m[2]):.1f} s")
        print(split)
        goal_line("fresh `python3 tasks.py book` (environment + every notebook + HTML)",
                  wall, "s", GOAL_S, note=f"{load()} at the end")
