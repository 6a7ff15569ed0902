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


# The test command runs a fixed, reproducible set of hypothesis examples on every machine
# (derandomised: the same draws in CI, on a clean clone and here). New random examples are
# explored with `make explore` (pytest --hypothesis-profile=dev), which overrides this.
from hypothesis import settings  # noqa: E402

# Hypothesis >= 6.131 also draws literals it collects from every imported local module (our
# src and tests), so a derandomised test's examples moved with any constant edited anywhere
# and with which test files ran before it (a subset drew other chains than the suite). The
# ci profile turns that off so a test's draws depend on the test alone; ``make explore``
# keeps it. (Internal hook, guarded: on a Hypothesis without it nothing changes.)
try:
    from hypothesis.internal.conjecture import providers as _providers

    if hasattr(_providers, "_get_local_constants") and hasattr(_providers, "Constants"):
        _collect_local_constants = _providers._get_local_constants

        def _no_local_constants():
            if settings().derandomize:
                return _providers.Constants()
            return _collect_local_constants()

        _providers._get_local_constants = _no_local_constants
except ImportError:  # pragma: no cover - another Hypothesis layout
    pass

settings.register_profile("ci", derandomize=True, database=None, deadline=None, print_blob=True)
settings.register_profile("dev", deadline=None, print_blob=True)
settings.load_profile("ci")
