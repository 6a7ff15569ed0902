"""A fast start: ``import stickslip`` and ``stickslip --help`` load none of the heavy parts;
the lazy package still offers every public name."""

import subprocess
import sys

HEAVY = ("numpy", "scipy.optimize", "scipy.integrate", "scipy.linalg", "matplotlib", "xarray", "dask", "pint")
# typer draws its help with rich (tables included): rich counts only where nothing is printed
IMPORT_HEAVY = (*HEAVY, "rich.table", "rich.console")


def _command(*args):
    run = "from stickslip.cli import main\ntry:\n    main()\nexcept SystemExit:\n    pass"
    return f"import sys\nsys.argv = ['stickslip', *{args!r}]\n{run}"


def _loaded(code, heavy=HEAVY):
    script = code + f"\nimport sys\nprint(' '.join(m for m in {heavy!r} if m in sys.modules), file=sys.stderr)"
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    return result.stderr.strip().splitlines()[-1] if result.stderr.strip() else ""


def test_import_loads_nothing_heavy():
    assert _loaded("import stickslip, stickslip.cli", IMPORT_HEAVY) == ""


def test_help_loads_nothing_heavy():
    assert _loaded(_command("--help")) == ""


def test_critical_needs_no_pint():
    """The default case's values are plain 'number unit' strings: the fast path parses them."""
    assert "pint" not in _loaded(_command("critical")).split()


def test_lazy_public_names():
    import stickslip as ss

    assert set(ss.__all__) <= set(dir(ss))
    for name in ss.__all__:
        assert getattr(ss, name) is not None
    assert ss.simulate.__module__ == "stickslip.solvers.closed_form"
    assert abs(ss.units.RPM - 0.10471975511965977) == 0.0
    namespace = {}
    exec("from stickslip import *", namespace)
    assert {"Case", "sweep", "risk", "__version__"} <= set(namespace)
    assert not hasattr(ss, "no_such_name")
