"""CommandAges: percentiles of the command age within a bin, the maximum exact."""
from __future__ import annotations

import numpy as np

from hydrotest_plant.command_age import BIN_EDGES_S, CommandAges


def test_quantiles_bound_the_true_ones_within_one_bin():
    rng = np.random.default_rng(3)
    ages = rng.lognormal(np.log(1e-3), 0.5, 100_000)   # about 1 ms, a tail to tens of ms
    histogram = CommandAges()
    for age in ages:
        histogram.add(float(age))
    ratio = BIN_EDGES_S[1] / BIN_EDGES_S[0]
    for q in (0.5, 0.99, 0.999):
        true = np.quantile(ages, q)
        assert true <= histogram.quantile(q) <= true * ratio * 1.001, q
    assert histogram.max_s == ages.max() and histogram.quantile(1.0) == ages.max()
    summary = histogram.summary_ms()
    assert list(summary) == ['command_age_p50_ms', 'command_age_p99_ms', 'command_age_p99.9_ms',
                             'command_age_max_ms']
    assert float(summary['command_age_max_ms']) == round(1e3 * ages.max(), 3)


def test_ages_beyond_the_last_bin_and_an_empty_histogram():
    histogram = CommandAges()
    assert histogram.quantile(0.99) == 0.0 and histogram.summary_ms() == {}
    histogram.add(60.0)   # [s]: a controller gone for a minute
    assert histogram.quantile(0.5) == 60.0 == histogram.max_s
