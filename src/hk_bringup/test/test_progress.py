"""The progress line's current rate follows a change of pace within its span; the average lags behind."""
import pytest

from hk_bringup.supervisor import RecentRate


def test_the_current_rate_is_the_rate_of_the_last_seconds():
    rate = RecentRate(span=6.0)
    wall = simulated = 0.0
    for _ in range(10):                    # 20 s at 2x, a report every 2 s
        wall, simulated = wall + 2.0, simulated + 4.0
        now = rate.add(wall, simulated)
    assert now == pytest.approx(2.0)
    for _ in range(4):                     # then 10x: after 8 s the current rate shows it, the average does not
        wall, simulated = wall + 2.0, simulated + 20.0
        now = rate.add(wall, simulated)
    assert now == pytest.approx(10.0) and simulated / wall == pytest.approx(4.29, abs=0.01)


def test_the_first_report_is_the_rate_since_the_start():
    assert RecentRate(span=6.0).add(2.0, 9.0) == pytest.approx(4.5)
