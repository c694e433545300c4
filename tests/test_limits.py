"""Limits by bisection: a known limit on synthetic success functions, and the CLI on a real climb."""
import pytest

from hexcpg.app.studies.limits import bisect_limit
from hexcpg.core.errors import HexcpgError


@pytest.mark.parametrize("limit,tol", [(15.3, 0.5), (0.0123, 0.001), (29.99, 0.01)])
def test_bisection_finds_a_known_limit(limit, tol):
    calls = []

    def succeeds(x):
        calls.append(x)
        return x <= limit
    lo, hi = (0.0, 30.0) if limit > 1 else (0.0, 0.06)
    r = bisect_limit(succeeds, lo, hi, tol, check_below=3)
    assert r.passed <= limit < r.failed and r.failed - r.passed <= tol
    assert r.below_failures == []
    # bisection: about log2((hi - lo) / tol) walks, not a grid
    import math
    assert len(calls) <= math.ceil(math.log2((hi - lo) / tol)) + 2 + 3


def test_bisection_reports_a_non_monotone_success_and_refuses_a_bad_bracket():
    r = bisect_limit(lambda x: x <= 20 and not 6 < x < 8, 0.0, 30.0, 0.5, check_below=5)
    assert 19.5 <= r.passed <= 20 < r.failed
    assert any(6 < x < 8 for x in r.below_failures)
    with pytest.raises(HexcpgError, match="fails already at 0"):
        bisect_limit(lambda x: False, 0.0, 1.0, 0.1)
    with pytest.raises(HexcpgError, match="still succeeds at 1"):
        bisect_limit(lambda x: True, 0.0, 1.0, 0.1)


def test_limit_cli_brackets_the_tripods_step(hexcpg_run, tmp_path):
    """On real steps, with a coarse tolerance to stay quick: the tripod climbs
    1 cm steps and not 6 cm ones; the limit lies between, within the tolerance."""
    import json
    out = tmp_path / "limit.json"
    rc, so, se = hexcpg_run("limit", "step_height", "--gait", "tripod", "--lo", "0.01", "--tol", "0.01",
                            "--json", str(out), "-q")
    assert rc == 0, se
    res = json.loads(out.read_text())
    assert 0.01 <= res["passed"] < res["failed"] <= 0.06 and res["failed"] - res["passed"] <= 0.01
    assert "limit: step_height climbed up to" in so
    assert set(res["loads_failed"]) >= {"LF", "RR", "window_s"}
