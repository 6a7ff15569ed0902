"""A map whose length axis runs past the survey TD says so once, in the sweep's process.

The points' own case notes are silenced (and worker processes' warnings never come back),
so before this check a map of volve-f5-survey to 3800 m (TD 3790 m, the case file's survey)
gave no sign that its deepest points were drilled in a hole extrapolated below TD.
"""

import warnings

import stickslip as ss
from stickslip.errors import PhysicsWarning

BELOW_TD = "runs below the survey TD"


def _caught(**kwargs):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ss.sweep("volve-f5-survey", model="pendulum", **kwargs)
    return [w for w in caught if issubclass(w.category, PhysicsWarning) and BELOW_TD in str(w.message)]


def test_length_axis_below_td_warns_once_naming_depth_and_td():
    found = _caught(x="length=3000m:3800m:3", y="wob=100kN:200kN:2")
    assert len(found) == 1
    assert "3800.00 m" in str(found[0].message) and "3790.00 m" in str(found[0].message)


def test_length_axis_within_td_is_quiet():
    assert _caught(x="length=2000m:3790m:3") == []
