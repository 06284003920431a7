"""Shared fixtures: the paper's designs and random designs within the paper's bounds."""

import numpy as np
import pytest

from study.designs import bounds_deg, named_design_deg, to_core


@pytest.fixture(scope="session")
def paper_x():
    """The optimiser's vector X of section 3.4, core units (1, 14)."""
    return to_core(named_design_deg("paper-x"))[None, :]


@pytest.fixture(scope="session")
def paper():
    """The rounded design of sections 4 and 6, core units (1, 14)."""
    return to_core(named_design_deg("paper"))[None, :]


def random_designs(n: int, seed: int) -> np.ndarray:
    """n designs uniform within the paper's bounds lb, ub, core units (n, 14)."""
    lb, ub = bounds_deg()
    rng = np.random.default_rng(seed)
    return to_core(lb + rng.random((n, lb.size)) * (ub - lb))
