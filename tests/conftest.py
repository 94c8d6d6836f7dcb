import numpy as np
import pytest

import afbdsc_nlink as A


@pytest.fixture(scope="session")
def two_link() -> A.Robot:
    return A.load_robot("two_link")


@pytest.fixture(scope="session")
def ur5() -> A.Robot:
    return A.load_robot("ur5")


@pytest.fixture(scope="session")
def panda() -> A.Robot:
    return A.load_robot("panda")


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20220225)
