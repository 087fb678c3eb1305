"""The GIL-release check used by the plan, register and lift tests can fail."""

from conftest import _gil_coverage


def test_a_call_holding_the_gil_is_detected() -> None:
    # sum over a range runs in C without ever offering the GIL to other threads.
    # Each call is about as long as the shortest real call checked (a lift test,
    # 30-50 ms on a quiet machine): repeating it must not let the ticker's
    # between-call ticks pass.
    coverage, seconds, _ = _gil_coverage(lambda: sum(range(4_000_000)), min_s=0.15)
    assert seconds >= 0.15
    assert coverage < 1 / 3, f"{coverage:.0%}"
