"""Monte Carlo risk: convergence on a closed-form answer, reproducibility, bands, sensitivities."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings

import numpy as np
import pytest
import xarray as xr

import stickslip as ss
from stickslip.physics.critical import critical_friction_drop_number
from stickslip.studies.montecarlo import parse_vary, wilson_interval

# corners on purpose (zero WOB, mu_k > mu_s, overdamped): their PhysicsWarnings are expected
pytestmark = pytest.mark.filterwarnings("ignore::stickslip.errors.PhysicsWarning")

LOW, HIGH = 0.6, 1.0  # mu_static ~ uniform(LOW, HIGH), mu_k = 0.5


def exact_probability(case, wob):
    """P(stick-slip) for mu_s ~ U(LOW, HIGH), paper damping (derived from stickslip.physics.critical):
    the limit cycle exists iff W > W_c = Pi_c(zeta) phi sqrt(K J) / ((mu_s - mu_k) R_bar), i.e.
    iff mu_s > mu_k + g(W), g(W) = Pi_c phi sqrt(K J) / (W R_bar)."""
    g = (
        critical_friction_drop_number(case.zeta)
        * abs(case.rotary_speed)
        * np.sqrt(case.equivalent_stiffness * case.equivalent_inertia)
        / (wob * case.equivalent_radius)
    )
    return float(np.clip((HIGH - (case.mu_kinetic + g)) / (HIGH - LOW), 0.0, 1.0))


def test_probability_converges_at_the_monte_carlo_rate(tang):
    """RMS error over 30 seeds falls as n^-1/2 and equals sqrt(p(1-p)/n): the estimator is the
    unbiased binomial mean of exact per-sample outcomes."""
    wob = 160e3
    p = exact_probability(tang, wob)
    assert 0.3 < p < 0.8
    sizes = [100, 400, 1600, 6400, 25600]
    rms = []
    for n in sizes:
        errors = [
            float(ss.risk(tang, [f"mu_static=uniform({LOW},{HIGH})"], "wob=160kN", samples=n, seed=s).probability[0])
            - p
            for s in range(30)
        ]
        rms.append(float(np.sqrt(np.mean(np.square(errors)))))
    slope = np.polyfit(np.log(sizes), np.log(rms), 1)[0]
    assert slope == pytest.approx(-0.5, abs=0.12)
    # 30 seeds: the RMS itself scatters by ~1/sqrt(60) = 13 %; allow 3 sigma
    ratio = np.array(rms) / np.sqrt(p * (1 - p) / np.array(sizes))
    assert np.all((ratio > 0.6) & (ratio < 1.4)), ratio


def test_risk_curve_against_the_closed_form_and_its_band(tang):
    ds = ss.risk(tang, [f"mu_static=uniform({LOW},{HIGH})"], "wob=60kN:300kN:13", samples=40000, seed=3)
    exact = np.array([exact_probability(tang, w) for w in ds.wob.values])
    sd = np.sqrt(exact * (1 - exact) / 40000)
    assert np.all(np.abs(ds.probability.values - exact) <= 4.5 * sd + 1e-12)
    assert np.all(ds.probability_low.values <= ds.probability.values)
    assert np.all(ds.probability.values <= ds.probability_high.values)
    assert np.all(np.diff(ds.probability.values) >= 0)  # more WOB, more risk
    # per-sample critical WOB is the exact onset of that sample's case
    for k in range(5):
        mu = float(ds.mu_static[k])
        assert float(ds.critical_wob[k]) == pytest.approx(tang.replace(mu_static=mu).critical_wob(), rel=1e-12)


def test_same_seed_same_answer_and_seeds_differ(tang):
    vary = ["mu_static=normal(0.8,0.05)", "damping_ratio=uniform(0.05,0.15)"]
    a = ss.risk(tang, vary, "wob=80kN:240kN:9", samples=3000, seed=11)
    b = ss.risk(tang, vary, "wob=80kN:240kN:9", samples=3000, seed=11)
    c = ss.risk(tang, vary, "wob=80kN:240kN:9", samples=3000, seed=12)
    xr.testing.assert_identical(a, b)
    assert not np.array_equal(a.mu_static.values, c.mu_static.values)


def test_wilson_interval_reference_values():
    """Wilson (1927) 95 % intervals: 0/10 -> (0, 0.2775), 5/10 -> (0.2366, 0.7634)."""
    low, high = wilson_interval(np.array([0, 5]), np.array([10, 10]))
    np.testing.assert_allclose(low, [0.0, 0.2366], atol=1e-4)
    np.testing.assert_allclose(high, [0.2775, 0.7634], atol=1e-4)


def test_sensitivity_ranks_the_input_that_matters_first(tang):
    """W_c falls strictly with mu_s (rho = -1 exactly); the bit inertia does not enter the
    tang2017 pendulum (rho ~ 0)."""
    ds = ss.risk(
        tang, ["bit_inertia=uniform(0,100)", f"mu_static=uniform({LOW},{HIGH})"], "wob=160kN", samples=2000, seed=5
    )
    assert list(ds.input.values) == ["mu_static", "bit_inertia"]
    assert float(ds.sensitivity[0]) == pytest.approx(-1.0, abs=1e-12)
    assert abs(float(ds.sensitivity[1])) < 0.1
    q = dict(zip(ds["quantile"].values, ds.critical_wob_quantile.values))
    assert q[0.05] < q[0.5] < q[0.95]


def test_simulated_model_risk_with_failed_samples(tang):
    """A simulated model: critical WOB from the WOB axis, impossible draws (mu < 0) left out."""
    case = ss.load_case("tang2017", ["model.kind=distributed", "model.element_length=50 m", "simulation.duration=30 s"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ss.PhysicsWarning)
        ds = ss.risk(case, ["mu_static=normal(0.55,0.3)"], "wob=200kN,500kN", samples=12, seed=2)
    negative = ds.mu_static.values < 0
    assert negative.any() and (~negative).any()
    assert np.all(ds.valid_samples.values == (~negative).sum())
    assert np.all(ds.status.values[negative] == 1)
    assert "lowest WOB" in ds.attrs["critical_wob_method"]
    finite = ds.critical_wob.values[~negative]
    assert np.all(np.isin(finite[np.isfinite(finite)], [200e3, 500e3]))


@pytest.mark.parametrize(
    "spec",
    [
        "mu_static=normal(0.8)",
        "mu_static=gauss(0.8,0.1)",
        "mu_static",
        "mu_static=uniform(0.9,0.8)",
        "colour=normal(1,2)",
        "wob=lognormal(-1kN,0.1)",
    ],
)
def test_bad_distributions_are_refused(spec):
    with pytest.raises(ss.InputError):
        parse_vary(spec)


def test_lognormal_spread_is_a_pure_number_named_in_its_error():
    assert parse_vary("wob=lognormal(150kN, 0.2)").arguments == pytest.approx((150e3, 0.2))
    with pytest.raises(ss.InputError, match=r"^--vary wob log_sd = 'wide'"):
        parse_vary("wob=lognormal(150kN, wide)")


def test_distribution_arguments_take_units():
    u = parse_vary("wob=normal(36 klbf, 1 klbf)")
    assert u.arguments == pytest.approx((160.1e3, 4.448e3), rel=1e-3)
    assert parse_vary("rpm=uniform(80, 120)").arguments == pytest.approx((8.3776, 12.566), rel=1e-4)


def test_risk_cli(tmp_path):
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "stickslip",
            "risk",
            "tang2017",
            "--vary",
            "mu_static=normal(0.8,0.05)",
            "--vary",
            "damping_ratio=uniform(0.05,0.15)",
            "--samples",
            "2000",
            "--seed",
            "4",
            "--x",
            "wob=50kN:250kN:11",
            "--out",
            str(tmp_path),
            "--csv",
            "--quiet",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    record = json.loads(result.stdout)
    assert len(record["risk_curve"]) == 11
    assert record["risk_curve"][0]["probability"] < record["risk_curve"][-1]["probability"]
    for name in ("risk.nc", "risk_curve.csv", "risk_samples.csv", "risk_curve.png", "risk_sensitivity.png"):
        assert (tmp_path / name).is_file(), name
    bad = subprocess.run(
        [sys.executable, "-m", "stickslip", "risk", "--vary", "mu_static=normal(0.8)", "--out", str(tmp_path / "b")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
    assert bad.stderr.startswith("error: --vary")
