#!/usr/bin/env python3
"""Generate tests/fixtures/stats_reference.json: reference figures for polebench's estimators
(src/stats), computed by numpy, scipy, lifelines and statsmodels on fixed data sets.

The Rust test tests/stats_reference.rs reads the JSON and recomputes every figure with
polebench; it does not need Python. Rerun this only to change the data or the references:

    python3 -m venv /tmp/venv-stats
    /tmp/venv-stats/bin/pip install numpy scipy lifelines statsmodels
    /tmp/venv-stats/bin/python tools/stats_reference.py > tests/fixtures/stats_reference.json

Censored runs are censored at the steps actually run (149 504 = 146 x 1024 for the study-like
groups). The data are drawn once from numpy's default_rng(14); the drawn values are written
into the fixture, so the test never depends on numpy's generator.
"""
import itertools
import json
import sys

import lifelines
import numpy as np
import scipy
import scipy.stats
import statsmodels
from lifelines import KaplanMeierFitter
from lifelines.statistics import logrank_test
from lifelines.utils import median_survival_times, restricted_mean_survival_time
from statsmodels.stats.multitest import multipletests

RUN = 149_504  # 146 updates x 1024 steps


def finite(x):
    """JSON has no infinity: an infinite figure is written as null."""
    x = float(x)
    return x if np.isfinite(x) else None


def study_group(rng, n, centre, spread, censored):
    """n first passages on a 512-step grid (so ties occur), `censored` of them unsolved."""
    t = np.round(rng.lognormal(np.log(centre), spread, n) / 512.0) * 512.0
    t = np.minimum(t, RUN - 512.0)
    e = np.ones(n, dtype=bool)
    e[rng.permutation(n)[:censored]] = False
    t[~e] = RUN
    return t, e


def datasets():
    rng = np.random.default_rng(14)
    groups = {
        "baseline": study_group(rng, 32, 62_000, 0.12, 1),
        "fast": study_group(rng, 16, 58_000, 0.10, 0),
        "slow": study_group(rng, 16, 80_000, 0.25, 5),
        "half": study_group(rng, 16, 90_000, 0.20, 8),
        "most": study_group(rng, 16, 100_000, 0.20, 11),
    }
    # Freireich et al. (1963), weeks in remission, the textbook example
    mp_ev = [6, 6, 6, 7, 10, 13, 16, 22, 23]
    mp_ce = [6, 9, 10, 11, 17, 19, 20, 25, 32, 32, 34, 35]
    groups["six_mp"] = (np.array(mp_ev + mp_ce, float), np.array([True] * 9 + [False] * 12))
    placebo = [1, 1, 2, 2, 3, 4, 4, 5, 5, 8, 8, 8, 8, 11, 11, 12, 12, 15, 17, 22, 23]
    groups["placebo"] = (np.array(placebo, float), np.ones(21, dtype=bool))
    # staggered censoring: runs stopped at different steps, some before others solved
    t = np.round(rng.exponential(40_000, 24) + 5_000)
    c = np.round(rng.uniform(20_000, 120_000, 24))
    groups["staggered"] = (np.minimum(t, c), t <= c)
    return groups


def km_reference(t, e, tau):
    kmf = KaplanMeierFitter().fit(t, e)
    sf = kmf.survival_function_.iloc[:, 0]
    ci = kmf.confidence_interval_
    med_ci = median_survival_times(ci)
    return {
        "timeline": [float(x) for x in sf.index],
        "survival": [float(x) for x in sf.values],
        "lower": [float(x) for x in ci.iloc[:, 0].values],
        "upper": [float(x) for x in ci.iloc[:, 1].values],
        "median": finite(kmf.median_survival_time_),
        "median_low": finite(med_ci.iloc[0, 0]),
        "median_high": finite(med_ci.iloc[0, 1]),
        "tau": float(tau),
        "rmst": float(restricted_mean_survival_time(kmf, t=tau)),
    }


def order_reference(t, e):
    """Quantiles and IQM on the values with censored runs at their bound (the lower bound),
    and whether a censored value sits at a position the statistic weighs. Valid for a common
    censoring bound with every solved run at or below it, as in the study-like groups."""
    order = np.lexsort((~e, t))  # by value, solved before censored at a tie
    ts, cs = t[order], ~e[order]
    n = len(t)
    out = {}
    for q in (0.25, 0.5, 0.75):
        h = (n - 1) * q
        lo = int(np.floor(h))
        pos = [lo] + ([lo + 1] if h > lo else [])
        out[f"q{int(q * 100)}"] = {
            "value": float(np.quantile(t, q)),
            "censored_reaches": bool(cs[pos].any()),
        }
    cut = n // 4
    out["iqm"] = {
        "value": float(scipy.stats.trim_mean(t, 0.25)),
        "censored_reaches": bool(cs[cut:n - cut].any()),
    }
    return out


def improvement_reference(x, ex, y, ey):
    """P(X > Y) + P(X = Y)/2, censored runs placed above every solved run (common bound):
    directly over all pairs, and as scipy's Mann-Whitney U / (n m)."""
    xv = np.where(ex, x, RUN + 1.0)
    yv = np.where(ey, y, RUN + 1.0)
    gt = (xv[:, None] > yv[None, :]).mean()
    eq = (xv[:, None] == yv[None, :]).mean()
    u = scipy.stats.mannwhitneyu(xv, yv, alternative="two-sided").statistic
    return {"direct": float(gt + 0.5 * eq), "mann_whitney": float(u / (len(xv) * len(yv)))}


def exact_permutation_logrank(ta, ea, tb, eb):
    """Every relabelling of the pooled runs, lifelines' log-rank statistic for each."""
    t = np.concatenate([ta, tb])
    e = np.concatenate([ea, eb])
    n, n1 = len(t), len(ta)

    def stat(idx):
        mask = np.zeros(n, dtype=bool)
        mask[list(idx)] = True
        return logrank_test(t[mask], t[~mask], e[mask], e[~mask]).test_statistic

    obs = stat(range(n1))
    stats = np.array([stat(c) for c in itertools.combinations(range(n), n1)])
    return {
        "chi2": float(obs),
        "splits": int(len(stats)),
        "p": float(np.mean(stats >= obs * (1 - 1e-9))),
        "floor": float(np.mean(stats >= stats.max() * (1 - 1e-9))),
    }


def main():
    g = datasets()
    out = {
        "generator": "tools/stats_reference.py",
        "versions": {
            "numpy": np.__version__,
            "scipy": scipy.__version__,
            "lifelines": lifelines.__version__,
            "statsmodels": statsmodels.__version__,
        },
        "steps_run": RUN,
        "groups": {k: {"time": [float(x) for x in t], "event": [bool(x) for x in e]} for k, (t, e) in g.items()},
    }
    taus = {"six_mp": 35.0, "placebo": 20.0, "staggered": 90_000.0}
    out["km"] = {k: km_reference(t, e, taus.get(k, RUN)) for k, (t, e) in g.items()}
    out["order"] = {k: order_reference(*g[k]) for k in ("baseline", "fast", "slow", "half", "most")}
    pairs = [("fast", "baseline"), ("slow", "baseline"), ("half", "baseline"), ("most", "baseline"),
             ("six_mp", "placebo")]
    out["pairs"] = []
    for a, b in pairs:
        (ta, ea), (tb, eb) = g[a], g[b]
        lr = logrank_test(ta, tb, ea, eb)
        row = {"a": a, "b": b, "logrank_chi2": float(lr.test_statistic), "logrank_p": float(lr.p_value)}
        if b == "baseline":
            row["improvement"] = improvement_reference(ta, ea, tb, eb)
            tau = RUN
            rm = lambda t, e: restricted_mean_survival_time(KaplanMeierFitter().fit(t, e), t=tau)
            row["rmst_ratio"] = float(rm(ta, ea) / rm(tb, eb))
        out["pairs"].append(row)
    raw = [r["logrank_p"] for r in out["pairs"]]
    holm_cases = [raw, [0.01, 0.04, 0.03, 0.005, 0.5, 0.04], [0.2, 0.3, 0.6], [0.001]]
    out["holm"] = [{"p": p, "adjusted": [float(x) for x in multipletests(p, method="holm")[1]]} for p in holm_cases]
    out["normal_quantile"] = [{"p": p, "z": float(scipy.stats.norm.ppf(p))} for p in (0.5, 0.8, 0.9, 0.95, 0.975, 0.995, 1e-4)]
    tiny_a = (np.array([3.0, 5.0, 5.0, 9.0, 12.0]), np.array([True, True, True, False, False]))
    tiny_b = (np.array([1.0, 2.0, 5.0, 6.0, 12.0, 4.0]), np.array([True, True, True, False, False, True]))
    out["permutation_logrank"] = {
        "a": {"time": tiny_a[0].tolist(), "event": tiny_a[1].tolist()},
        "b": {"time": tiny_b[0].tolist(), "event": tiny_b[1].tolist()},
        **exact_permutation_logrank(tiny_a[0], tiny_a[1], tiny_b[0], tiny_b[1]),
    }
    json.dump(out, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
