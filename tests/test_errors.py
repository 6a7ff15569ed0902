"""Bad input: one clear error naming the field, the value and what is allowed."""

import math
import subprocess
import sys
import textwrap
import warnings

import pytest

import stickslip as ss
from stickslip.units import parse_quantity


def test_errors_are_value_errors():
    for cls in (ss.InputError, ss.UnitError, ss.CaseFileError):
        assert issubclass(cls, ValueError)


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(length=-1.0), r"length = -1 .*greater than zero"),
        (dict(length=0.0), r"length = 0 "),
        (dict(outer_diameter=math.nan), r"outer_diameter = nan .*finite"),
        (dict(outer_diameter=math.inf), r"outer_diameter = inf"),
        (dict(inner_diameter=0.2), r"inner_diameter = 0.2 .*less than the outer diameter"),
        (dict(inner_diameter=0.127), r"inner_diameter"),
        (dict(inner_diameter=-0.01), r"inner_diameter = -0.01"),
        (dict(density=0.0), r"density"),
        (dict(shear_modulus=-8e10), r"shear_modulus"),
    ],
)
def test_section_validation(kwargs, match):
    args = dict(name="dp", length=2800.0, outer_diameter=0.127, inner_diameter=0.1086)
    args.update(kwargs)
    with pytest.raises(ss.InputError, match=match):
        ss.Section(**args)


@pytest.mark.parametrize(
    "change,match",
    [
        (dict(wob=-1.0), r"^wob = -1 "),
        (dict(wob=math.nan), r"^wob = nan"),
        (dict(mu_static=-0.1), r"^mu_static = -0.1 "),
        (dict(mu_kinetic=math.inf), r"^mu_kinetic = inf"),
        (dict(damping_ratio=-0.1), r"^damping_ratio = -0.1"),
        (dict(damping_coefficient=-3.0), r"^damping_coefficient = -3 "),
        (dict(bit_radius=0.0), r"^bit_radius = 0 "),
        (dict(rotary_speed=math.inf), r"^rotary_speed = inf"),
        (dict(duration=-5.0), r"^duration = -5 "),
        (dict(inertia=-1.0), r"^inertia = -1 "),
        (dict(damping_model="viscous"), r"^damping_model = 'viscous' .*paper, absolute, relative"),
    ],
)
def test_case_validation(tang, change, match):
    with pytest.raises(ss.InputError, match=match):
        tang.replace(**change)


def test_pendulum_validation():
    with pytest.raises(ss.InputError, match="stiffness"):
        ss.Pendulum(1.0, 0.0, 0.0, 1.0, 1.0, 1.0)
    with pytest.raises(ss.InputError, match="damping = -1"):
        ss.Pendulum(1.0, 1.0, -1.0, 1.0, 1.0, 1.0)
    with pytest.raises(ss.InputError, match="duration"):
        ss.simulate(ss.Pendulum(1.0, 1.0, 0.1, 1.0, 1.0, 0.5), 0.0)


@pytest.mark.parametrize(
    "value,kind,match",
    [
        ("3 blargs/min", "angular_speed", "not recognised"),
        ("160 blorbs", "force", "not recognised"),
        ("160 m", "force", "wrong dimension"),
        ("100 Hz", "angular_speed", "not a frequency"),
        ("nan kN", "force", "finite"),
        ("", "force", "not recognised"),
        (True, "force", "force"),
        ([1, 2], "length", "length"),
    ],
)
def test_unit_errors(value, kind, match):
    with pytest.raises(ss.UnitError, match=match):
        parse_quantity("field", value, kind)


def test_warnings_for_unusual_but_legal_physics(tang):
    with pytest.warns(ss.PhysicsWarning, match="mu_kinetic"):
        tang.replace(mu_kinetic=0.9)
    with pytest.warns(ss.PhysicsWarning, match="over-damped"):
        tang.replace(damping_ratio=1.0)
    with pytest.warns(ss.PhysicsWarning, match="wob = 0"):
        tang.replace(wob=0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tang.replace(wob=150e3)  # an ordinary case warns nothing


def _case_file(tmp_path, body):
    path = tmp_path / "case.toml"
    path.write_text(textwrap.dedent(body))
    return path


GOOD = """
[pendulum]
inertia = 124.7
stiffness = 335.6
[bit]
radius = "108 mm"
[friction]
mu_static = 0.8
mu_kinetic = 0.5
[operation]
wob = "160 kN"
rotary_speed = 100
[damping]
ratio = 0.1
"""


@pytest.mark.parametrize(
    "edit,match",
    [
        (lambda s: s + "\n[nonsense]\nx = 1\n", r"^nonsense .*known table"),
        (lambda s: s.replace("[bit]", "[bit]\ncolour = 'red'"), r"^bit.colour"),
        (lambda s: s.replace('wob = "160 kN"', 'wob = "160 kPa"'), r"^operation.wob .*wrong dimension"),
        (lambda s: s.replace('wob = "160 kN"', 'wob = "-160 kN"'), r"^wob = -160000 "),
        (lambda s: s.replace("ratio = 0.1", ""), r"damping.ratio"),
        (lambda s: s.replace("mu_static = 0.8", 'mu_static = "high"'), r"^friction.mu_static = 'high'"),
        (lambda s: s.replace("[pendulum]\ninertia = 124.7\nstiffness = 335.6", ""), r"^sections"),
        (lambda s: s.replace("rotary_speed = 100", "rotary_speed = [1"), r"valid TOML"),
        (
            lambda s: s + "\n[[sections]]\nname='dp'\nlength='-3 m'\nouter_diameter='5 in'\ninner_diameter='4 in'\n",
            r"length = -3 ",
        ),
        (
            lambda s: s + "\n[[sections]]\nname='dp'\nlength='3 m'\nouter_diameter='5 in'\ninner_diameter='6 in'\n",
            r"inner_diameter = 0.1524 .*less than the outer",
        ),
    ],
)
def test_case_file_errors(tmp_path, edit, match):
    with pytest.raises(ss.InputError, match=match):
        ss.load_case(_case_file(tmp_path, edit(GOOD)))


def test_missing_case_file():
    with pytest.raises(ss.CaseFileError, match="no-such.toml.*built-in case"):
        ss.load_case("no-such.toml")


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "stickslip", *args], capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize(
    "args,field",
    [
        (["run", "--wob", "-5 kN"], "--wob"),
        (["run", "--wob", "5 furlongs"], "--wob"),
        (["run", "--wob", "5 m"], "--wob"),
        (["run", "--rpm", "nan"], "--rpm"),
        (["run", "--rpm", "60 Hz"], "--rpm"),
        (["run", "--mu-static", "-0.2"], "--mu-static"),
        (["run", "--damping-ratio", "-0.1"], "--damping-ratio"),
        (["run", "--damping-model", "magic"], "--damping-model"),
        (["run", "--bit-radius", "0 in"], "--bit-radius"),
        (["run", "--inertia", "-1"], "--inertia"),
        (["run", "--stiffness", "inf"], "--stiffness"),
        (["run", "--duration", "0 s"], "--duration"),
        # both ways of refining the chain at once: refused, not one silently dropped
        (["run", "--model", "lumped", "--elements", "10", "--element-length", "100 m"], "--elements"),
        (["run", "missing.toml"], "CASE"),
        (["critical", "--wob", "-1"], "--wob"),
        (["show", "--bit-radius", "1 kg"], "--bit-radius"),
        (["reproduce", "smith1999"], "PAPER"),
        (["run", "--wob", "160,5 kN"], "--wob"),  # ran at 1 605 kN, exit 0 (issue #15 item 3)
        (["run", "--wob", "(1/0) kN"], "--wob"),  # ZeroDivisionError in pint (item 7)
        (["run", "--wob", "__import__('os').system('id')"], "--wob"),  # AssertionError in pint
    ],
)
def test_cli_bad_input_one_line_exit_2(args, field):
    result = _cli(*args)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"error: {field} = ")
    assert "Traceback" not in result.stderr


def test_cli_malformed_case_file(tmp_path):
    result = _cli("run", str(_case_file(tmp_path, GOOD.replace("[bit]", "[bit\n"))))
    assert result.returncode == 2
    assert result.stderr.startswith("error: CASE = ") and "valid TOML" in result.stderr
    assert "Traceback" not in result.stderr


def test_cli_warns_without_failing():
    result = _cli("run", "--mu-kinetic", "0.9", "--json")
    assert result.returncode == 0
    assert result.stderr.startswith("warning: mu_kinetic = 0.9 exceeds")


@pytest.mark.parametrize(
    "args,text",
    [
        (["run", "--mu-static", "abc"], "--mu-static"),
        (["run", "--bogus", "1"], "No such option: --bogus"),
        (["runn"], "No such command 'runn'"),
    ],
)
def test_cli_usage_errors_are_one_line_too(args, text):
    result = _cli(*args)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and text in lines[0], result.stderr


_TANG = ss.load_case("tang2017")
_RUN = ss.simulate(_TANG.pendulum(), 5.0)


@pytest.mark.parametrize(
    "call",
    [
        lambda: _TANG.replace(initial="x"),  # TypeError from Case.replace(initial=...) (issue #15 item 7)
        lambda: _TANG.replace(initial=(1, 2, 3)),
        lambda: _TANG.replace(initial_state="x"),
        lambda: _TANG.replace(wob=10**400),  # OverflowError
        lambda: ss.load_case("x" * 5000),  # OSError: file name too long
        lambda: ss.load_case("a/" * 3000),
        lambda: _RUN.sample("x"),  # ValueError
        lambda: _RUN.sample([[1.0, 2.0], [3.0, 4.0]]),
        lambda: ss.simulate(_TANG.pendulum(), "x"),
        lambda: ss.simulate(_TANG.pendulum(), 1e308),  # ran on
    ],
)
def test_adversarial_api_calls_raise_documented_errors(call):
    # every refusal is an InputError (a ValueError naming field, value, allowed) or a
    # SolverError, never an undocumented exception type
    with pytest.raises((ss.InputError, ss.errors.SolverError)):
        call()
