"""Shared fixtures: the Table 1 case of Tang et al. (2017)."""

import warnings

import pytest

import stickslip as ss


@pytest.fixture(scope="session")
def tang():
    """The built-in tang2017 case (Table 1, 160 kN, 100 rpm, zeta 0.1, paper damping)."""
    return ss.load_case("tang2017")


def make_pendulum(**kw):
    """A Pendulum with warnings about unusual physics silenced (tests ask for corners)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ss.PhysicsWarning)
        return ss.Pendulum(**kw)


# CI runs a fixed, reproducible set of examples; local runs explore new ones each time.
import os  # noqa: E402

from hypothesis import settings  # noqa: E402

settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
settings.register_profile("dev", deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")
