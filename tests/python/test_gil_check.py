"""The GIL-release check used by the plan, register and lift tests can fail."""

from conftest import _gil_coverage


def test_a_call_holding_the_gil_is_detected() -> None:
    # sum over a range runs in C without ever offering the GIL to other threads.
    coverage, seconds, _ = _gil_coverage(lambda: sum(range(30_000_000)))
    assert seconds >= 0.08
    assert coverage < 1 / 3, f"{coverage:.0%}"
