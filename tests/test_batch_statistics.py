"""The statistical judgement of a batch (ae2ctl.batch.statistics) on made-up touchdowns whose statistics are known."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ae2ctl.batch.statistics import StatisticalCriteria, judge, markdown


def _frame(sink, along, cross, bank, reasons=None) -> pd.DataFrame:
    n = len(sink)
    return pd.DataFrame({"touchdown_sink_mps": sink, "touchdown_x_m": 100.0 + np.asarray(along, float),
                         "touchdown_y_m": cross, "touchdown_phi_deg": bank,
                         "failure_reasons": reasons if reasons is not None else [""] * n})


def _by_name(statistics):
    return {s.name: s for s in statistics}


def test_a_batch_inside_every_window_meets_them():
    rng = np.random.default_rng(1)
    n = 400
    frame = _frame(np.abs(rng.normal(0.3, 0.05, n)), rng.normal(0.0, 2.0, n), rng.normal(0.0, 0.2, n),
                   rng.normal(0.0, 1.0, n))
    s = _by_name(judge(frame, 100.0))
    assert all(x.holds for x in s.values())
    lo, hi = (float(v) for v in s["along-runway error, mean +- 2 sd"].value.removesuffix(" m").split(".."))
    assert lo == np.round(np.mean(frame.touchdown_x_m - 100) - 2 * np.std(frame.touchdown_x_m, ddof=1), 2)
    assert "met" in markdown(list(s.values()))[-1] and "not met" not in markdown(list(s.values()))[-1]


def test_each_limit_fails_on_its_own():
    rng = np.random.default_rng(2)
    n = 200
    base = dict(sink=np.full(n, 0.3), along=rng.normal(0, 2, n), cross=rng.normal(0, 0.2, n), bank=np.zeros(n))
    cases = {"sink mean": dict(sink=np.full(n, 0.45)),
             "sink 95th percentile": dict(sink=np.r_[np.full(n - 20, 0.1), np.full(20, 0.9)]),
             "sink maximum": dict(sink=np.r_[np.full(n - 1, 0.3), [1.6]]),
             "along-runway error, mean +- 2 sd": dict(along=rng.normal(3.0, 4.0, n)),
             "cross-track, mean +- 2 sd": dict(cross=rng.normal(0.0, 0.6, n)),
             "bank (absolute) 95th percentile": dict(bank=np.r_[np.zeros(n - 20), np.full(20, 6.0)])}
    for name, change in cases.items():
        s = _by_name(judge(_frame(**{**base, **change}), 100.0))
        assert [k for k, v in s.items() if not v.holds] == [name], name


def test_a_structure_strike_or_a_missing_touchdown_fails_the_batch_whatever_the_rest():
    n = 50
    reasons = [""] * (n - 1) + ["structure contact (left wing tip) at t = 80.00 s"]
    frame = _frame(np.full(n, 0.3), np.zeros(n), np.zeros(n), np.zeros(n), reasons)
    frame.loc[3, "touchdown_x_m"] = np.nan
    s = _by_name(judge(frame, 100.0, StatisticalCriteria()))
    assert not s["structure strikes"].holds and s["structure strikes"].value == "1 of 50"
    assert not s["runs without a touchdown"].holds and s["runs without a touchdown"].value == "1 of 50"
