"""Cost of the learned-rule-base search and of the inference/defuzzification study.

    .venv/bin/python benchmarks/bench_learning.py

Prints wall and CPU seconds of ``optimise_rules()`` (seeded DE, the book's settings),
of one generation's cost evaluation (``rule_cost`` on a 36-table population) and of
``inference_study()`` (20 combinations, Chapter 6 move). CPU time is the figure to
compare with the 20 s budget on a shared machine, where wall time is inflated by load.
"""

from __future__ import annotations

import time

import numpy as np

from lynxlab import thesis
from lynxlab.fuzzy.rule_search import optimise_rules, rule_cost
from lynxlab.fuzzy.wang_mendel import table_array
from lynxlab.results.inference_choices import inference_study


def timed(label, fn):
    """Run ``fn`` once; print wall and CPU seconds; return its result."""
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    print(f"{label:<40s} wall {time.perf_counter() - w:6.2f} s   "
          f"cpu {time.process_time() - c:6.2f} s")
    return out


if __name__ == "__main__":
    pop = np.repeat(table_array(thesis.TABLE_C_2)[None], 36, axis=0)
    timed("rule_cost, 36 tables, 0.8 s horizon", lambda: rule_cost(pop))
    r = timed("optimise_rules() (seed 0)", optimise_rules)
    print(f"  {r.n_evaluations} tables, J {r.cost_start:.4f} -> {r.cost:.4f} s^2")
    timed("inference_study() (20 combinations)", inference_study)
