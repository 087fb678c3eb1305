"""Shared fixtures of the dexplan Python tests."""

import threading
import time
from typing import Any, Callable

import numpy as np
import pytest

import dexplan


@pytest.fixture(scope="session")
def mug() -> dexplan.Mesh:
    return dexplan.make_object("mug")


@pytest.fixture(scope="session")
def sphere_cloud() -> dexplan.PointCloud:
    return dexplan.make_object("sphere", radius=0.04).sample(2000, seed=1)


@pytest.fixture()
def rng() -> np.random.Generator:
    return np.random.default_rng(7)


def _gil_coverage(call: Callable[[], Any], min_s: float, bin_s: float = 0.005) -> tuple[float, float, list[Any]]:
    """Runs `call` again and again until `min_s` seconds have passed, while a
    ticker thread records timestamps; returns the fraction of `bin_s` time bins
    inside the calls that saw a tick, the total duration and every result. Calls
    that hold the GIL leave a tick only where the ticker grabs the GIL between two
    calls (one bin per call, so calls of 20 ms or more stay below a third); calls
    that release it leave ticks in almost every bin."""
    ticks: list[float] = []
    done = threading.Event()

    def tick() -> None:
        while not done.is_set():
            ticks.append(time.perf_counter())
            done.wait(0.001)

    t = threading.Thread(target=tick)
    t.start()
    results: list[Any] = []
    try:
        t0 = time.perf_counter()
        while not results or time.perf_counter() - t0 < min_s:
            results.append(call())
        t1 = time.perf_counter()
    finally:
        done.set()
        t.join()
    bins = max(1, int((t1 - t0) / bin_s))
    hit = {int((x - t0) / bin_s) for x in ticks if t0 < x < t1}
    return len(hit & set(range(bins))) / bins, t1 - t0, results


@pytest.fixture()
def assert_releases_gil() -> Callable[[Callable[[], Any]], Any]:
    """`assert_releases_gil(call)` runs `call` repeatedly for at least 150 ms
    (so that the bins above mean something on any machine), asserts that another
    Python thread ran during at least a third of that time and that every call
    returned the same result (the calls are deterministic); returns the result."""

    def check(call: Callable[[], Any]) -> Any:
        coverage, seconds, results = _gil_coverage(call, min_s=0.15)
        calls = len(results)
        assert coverage >= 1 / 3, f"other threads ran in {coverage:.0%} of {calls} calls taking {1e3 * seconds:.0f} ms"
        assert all(repr(r) == repr(results[0]) for r in results), f"{calls} calls gave different results"
        return results[0]

    return check
