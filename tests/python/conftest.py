"""Shared fixtures of the dexplan Python tests."""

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
