import numpy as np
import pytest


def fit_order(dx, err) -> float:
    """Observed order: least-squares slope of log(err) against log(dx)."""
    return float(np.polyfit(np.log(dx), np.log(err), 1)[0])


@pytest.fixture
def order():
    return fit_order
