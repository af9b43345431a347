#!/usr/bin/env python3
"""Generate tests/fixtures/tost_reference.json: statsmodels' TOST (two one-sided Welch t tests)
on the log first passages of the solved groups of tests/fixtures/stats_reference.json, the
reference for polebench's equivalence test (crates/stats/src/equivalence.rs).

    python3 -m venv /tmp/venv-stats
    /tmp/venv-stats/bin/pip install numpy scipy statsmodels
    /tmp/venv-stats/bin/python tools/tost_reference.py > tests/fixtures/tost_reference.json

Each case takes the solved runs of two groups (a log needs a value, so censored runs are left
out), optionally scales the first by a factor (to place cases on both sides of the margin), and
records ttost_ind(log a, log b, -margin, margin, usevar="unequal").
"""
import json
import pathlib
import sys

import numpy as np
import scipy
import statsmodels
from statsmodels.stats.weightstats import ttost_ind

HERE = pathlib.Path(__file__).resolve().parent
DATA = HERE.parent / "tests" / "fixtures" / "stats_reference.json"

CASES = [
    # (a, b, scale of a, margin on the log scale)
    ("fast", "baseline", 1.0, float(np.log(1.1))),
    ("fast", "baseline", 1.08, float(np.log(1.1))),
    ("baseline", "baseline", 1.0, float(np.log(1.1))),
    ("slow", "fast", 1.0, float(np.log(1.1))),
    ("slow", "fast", 0.78, float(np.log(1.25))),
    ("half", "most", 1.0, float(np.log(1.2))),
]


def solved(groups, name):
    g = groups[name]
    return np.array([t for t, e in zip(g["time"], g["event"]) if e], dtype=float)


def main():
    groups = json.loads(DATA.read_text())["groups"]
    out = []
    for a_name, b_name, scale, margin in CASES:
        a = solved(groups, a_name) * scale
        b = solved(groups, b_name)
        p, (t1, p1, df1), (t2, p2, df2) = ttost_ind(np.log(a), np.log(b), -margin, margin, usevar="unequal")
        out.append({
            "a": a_name, "b": b_name, "scale": scale, "margin": margin,
            "p": float(p), "p_lower": float(p1), "p_upper": float(p2), "df": float(df1),
        })
    json.dump({
        "generator": "tools/tost_reference.py",
        "versions": {"numpy": np.__version__, "scipy": scipy.__version__, "statsmodels": statsmodels.__version__},
        "data": "tests/fixtures/stats_reference.json (solved runs of each group)",
        "cases": out,
    }, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
