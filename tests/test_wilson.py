"""The Wilson score interval against published values and against its definition, not against itself."""

from __future__ import annotations

import math

import pytest

from scoop_gym.stats import wilson_interval

# Newcombe, "Two-sided confidence intervals for the single proportion: comparison of seven methods", Statistics in
# Medicine 17 (1998) 857-872, Table I, method 3 (Wilson's score interval without continuity correction), 95 %,
# four decimals. (0/20 and 1/29 are the table's boundary cases: a lower limit of exactly 0, and one just above it.)
NEWCOMBE_TABLE_I = [
    (81, 263, 0.2553, 0.3662),
    (15, 148, 0.0624, 0.1605),
    (0, 20, 0.0000, 0.1611),
    (1, 29, 0.0061, 0.1718),
]


@pytest.mark.parametrize("k, n, low, high", NEWCOMBE_TABLE_I)
def test_matches_newcombes_published_intervals(k, n, low, high):
    lo, hi = wilson_interval(k, n)
    assert (round(lo, 4), round(hi, 4)) == (low, high)


@pytest.mark.parametrize("k, n", [(0, 10), (3, 10), (10, 10), (81, 263), (1, 29)])
def test_bounds_are_where_the_score_test_just_rejects(k, n):
    # Wilson (1927): the interval is every p with |k/n - p| <= z sqrt(p (1 - p) / n); its ends solve the equality.
    z = 1.96
    lo, hi = wilson_interval(k, n)
    for p in (lo, hi):
        assert abs(k / n - p) == pytest.approx(z * math.sqrt(p * (1 - p) / n), abs=1e-9)
    assert lo <= k / n <= hi and 0.0 <= lo and hi <= 1.0 + 1e-12


def test_wider_for_a_higher_confidence_and_fewer_trials():
    assert wilson_interval(5, 10, z=2.576)[0] < wilson_interval(5, 10)[0] < wilson_interval(50, 100)[0]


def test_no_trials_and_whole_numbers_held_in_floats():
    assert wilson_interval(0, 0) == (0.0, 1.0)
    # A measured rate times its trials (selector evaluation): 3 * (2 / 3) is 2 up to round-off.
    assert wilson_interval(3 * (2 / 3), 3) == wilson_interval(2, 3)


@pytest.mark.parametrize("k, n", [(2.5, 10), (11, 10), (-1, 10), (1, -3), (1, 2.5)])
def test_impossible_counts_raise(k, n):
    with pytest.raises(ValueError):
        wilson_interval(k, n)


def test_rates_differ_is_fishers_exact_test():
    from scoop_gym.stats import rates_differ

    assert rates_differ(20, 11, 20) and not rates_differ(20, 16, 20)  # p = 0.001 and 0.106
    assert not rates_differ(0, 0, 20) and not rates_differ(20, 20, 20)  # equal counts never differ
    assert rates_differ(0, 8, 20)  # p = 0.003
    with pytest.raises(ValueError, match="successes must lie in"):
        rates_differ(21, 3, 20)
