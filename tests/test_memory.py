"""Long runs do not leak: resident memory stays flat over resets that swap scoops and objects."""

from __future__ import annotations

from scoop_gym.validation import reset_memory


def test_rss_flat_over_resets_with_changing_scoops():
    """The full study (`scoop-gym validate --what memory`) runs 2,000 resets; 500 keep CI short."""
    r = reset_memory(resets=500, warmup=100)
    assert r["growth_percent"] < 5.0, r
