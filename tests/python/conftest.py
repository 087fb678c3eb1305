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


def _gil_coverage(call: Callable[[], Any], bin_s: float = 0.01) -> tuple[float, float, Any]:
    """Runs `call` while a ticker thread records timestamps; returns the fraction
    of `bin_s` time bins inside the call that saw a tick, the call's duration and
    its result. A call that holds the GIL throughout leaves ticks only in the
    first and last bins (where a forced GIL switch may land); one that releases
    it leaves ticks in almost every bin."""
    ticks: list[float] = []
    done = threading.Event()

    def tick() -> None:
        while not done.is_set():
            ticks.append(time.perf_counter())
            done.wait(0.001)

    t = threading.Thread(target=tick)
    t.start()
    try:
        t0 = time.perf_counter()
        result = call()
        t1 = time.perf_counter()
    finally:
        done.set()
        t.join()
    bins = max(1, int((t1 - t0) / bin_s))
    hit = {int((x - t0) / bin_s) for x in ticks if t0 < x < t1}
    return len(hit & set(range(bins))) / bins, t1 - t0, result


@pytest.fixture()
def assert_releases_gil() -> Callable[[Callable[[], Any]], Any]:
    """`assert_releases_gil(call)` runs `call` (it must take at least 80 ms so
    that the bins above mean something) and asserts that another Python thread
    ran during at least a third of it; returns the call's result."""

    def check(call: Callable[[], Any]) -> Any:
        coverage, seconds, result = _gil_coverage(call)
        assert seconds >= 0.08, f"call took {1e3 * seconds:.1f} ms: too short to judge GIL release"
        assert coverage >= 1 / 3, f"other threads ran in {coverage:.0%} of a {1e3 * seconds:.0f} ms call"
        return result

    return check
