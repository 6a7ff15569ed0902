"""Figures of operating maps, sweeps and Monte Carlo risk (from their xarray datasets).

Two-parameter maps: every cell in the colour of its regime (:data:`REGIME_COLOURS`: steady,
bistable, stick-slip, stuck, transient, ...; stickslip.analysis.outcome), with the
boundaries, and severity and period contours. The boundary is the exact onset where the
dataset has one (closed-form pendulum: ``boundary`` = (values of the other axis, critical
WOB) from :func:`stickslip.studies.sweeps.critical_boundary`, or the zero contour of the
continuous margin WOB / W_c - 1 when neither axis is WOB); on a simulated WOB map swept
with ``critical``, every regime transition its lines were bisected to (dataset attribute
``transitions``: the transitions `critical` reports, between the map's own cells,
:func:`transition_curves`); otherwise the 0.5 contour of the grid's stick-slip field,
labelled as such. One-parameter sweeps give line plots. Every figure is in display units
(kN, rpm, ...).
"""

from __future__ import annotations

import json

import numpy as np

from ..units import RPM
from .figures import new_figure

#: Tang et al. (2017) Sec. 4: the five WOB cases at 100 rpm [N].
PAPER_WOB_POINTS = (100e3, 120e3, 140e3, 160e3, 180e3)


def _axis(ds, name):
    coord = ds[name]
    scale = float(coord.attrs.get("display_scale", 1.0))
    unit = coord.attrs.get("display_unit", coord.attrs.get("units", ""))
    label = f"{coord.attrs.get('long_name', name)}" + (f" [{unit}]" if unit not in ("-", "1", "") else "")
    return coord.values / scale, scale, label


def _wob_curve(axes, ds, dims, curve, **style):
    """Plot a critical-WOB curve (values of the other axis, W_c) on a map with a WOB axis."""
    along, wc = curve
    xs = float(ds[dims[0]].attrs["display_scale"])
    ys = float(ds[dims[1]].attrs["display_scale"])
    x, y = (wc / xs, along / ys) if dims[0] == "wob" else (along / xs, wc / ys)
    axes.plot(x, y, **style)


def _boundary(axes, ds, dims, boundary, reference=None):
    """Draw the critical boundary on ``axes`` (x = dims[0], y = dims[1]); ``reference``,
    the equivalent pendulum's exact critical WOB, dotted, on a simulated model's map."""
    xv, _, _ = _axis(ds, dims[0])
    yv, _, _ = _axis(ds, dims[1])
    if reference is not None:
        _wob_curve(
            axes, ds, dims, reference, color="0.3", lw=1.2, ls=":", label="equivalent pendulum: exact critical WOB"
        )
    if boundary is not None:
        _wob_curve(axes, ds, dims, boundary, color="k", lw=1.6, label="critical WOB (exact onset)")
        return
    if _transitions(axes, ds, dims):
        return
    if "wob" not in dims and np.isfinite(ds.critical_wob.values).any():
        wob = json.loads(ds.attrs["case_json"])["wob"]
        with np.errstate(divide="ignore", invalid="ignore"):
            margin = wob / ds.critical_wob.values - 1.0
        if np.nanmin(margin) < 0 < np.nanmax(margin):
            axes.contour(xv, yv, margin.T, levels=[0.0], colors="k", linewidths=1.6)
            axes.plot([], [], color="k", lw=1.6, label="critical boundary (exact onset)")
        return
    field = ds.stick_slip.values.astype(float)
    field[ds.status.values != 0] = np.nan
    if np.nanmin(field) < 0.5 < np.nanmax(field):
        axes.contour(xv, yv, field.T, levels=[0.5], colors="k", linewidths=1.4, linestyles="--")
        axes.plot([], [], color="k", lw=1.4, ls="--", label="stick-slip boundary (grid)")


#: marker styles of the drawn transitions, one per kind in order of appearance
_TRANSITION_STYLES = (
    {"color": "#7a3b00", "marker": "o"},
    {"color": "#1f4e9c", "marker": "s"},
    {"color": "#5a5a5a", "marker": "^"},
    {"color": "#8b1a8b", "marker": "v"},
    {"color": "#0b6e4f", "marker": "D"},
    {"color": "#b8860b", "marker": "P"},
    {"color": "#333333", "marker": "X"},
)


def transition_curves(ds, dims) -> list[tuple[str, str, np.ndarray, np.ndarray, np.ndarray]]:
    """The regime transitions of a simulated WOB map (dataset attribute ``transitions``,
    :func:`stickslip.studies.sweeps.sweep` with ``critical``), grouped by kind:
    [(below, above, values of the other axis [SI], WOB [N], bracket width [N])], the
    onsets of a cycle first. Empty when the dataset has none."""
    from ..analysis.outcome import STICK_SLIP_REGIMES

    text = ds.attrs.get("transitions")
    if not text or "wob" not in dims or len(dims) != 2:
        return []
    other = dims[1] if dims[0] == "wob" else dims[0]
    groups: dict[tuple[str, str], list[tuple[float, float, float]]] = {}
    for row in sorted(json.loads(text), key=lambda r: (r[other], r["wob_N"])):
        groups.setdefault((row["below"], row["above"]), []).append(
            (float(row[other]), float(row["wob_N"]), float(row["error_N"]))
        )

    def onset_first(kind):
        below, above = kind
        return (not (above in STICK_SLIP_REGIMES and below not in STICK_SLIP_REGIMES), below, above)

    out = []
    for kind in sorted(groups, key=onset_first):
        pts = np.array(groups[kind])
        out.append((kind[0], kind[1], pts[:, 0], pts[:, 1], pts[:, 2]))
    return out


def _transitions(axes, ds, dims) -> bool:
    """Draw the critical WOB of each line (the onset of a cycle, ``critical_wob``) as a
    line and every regime transition the lines were bisected to as a marker with its
    bracket; False when the dataset has none."""
    curves = transition_curves(ds, dims)
    if not curves:
        return False
    rtol = float(ds.attrs.get("critical_rtol", 0.0))
    other = dims[1] if dims[0] == "wob" else dims[0]
    onset = ds.critical_wob.isel(wob=0).values
    along = ds[other].values
    finite = np.isfinite(onset)
    if finite.any():
        _wob_curve(
            axes, ds, dims, (along[finite], onset[finite]), color="k", lw=1.6, label="critical WOB (onset of a cycle)"
        )
    xs = float(ds[dims[0]].attrs["display_scale"])
    ys = float(ds[dims[1]].attrs["display_scale"])
    for k, (below, above, where, wob, error) in enumerate(curves):
        style = _TRANSITION_STYLES[min(k, len(_TRANSITION_STYLES) - 1)]
        if dims[0] == "wob":
            x, y, xerr, yerr = (wob - 0.5 * error) / xs, where / ys, 0.5 * error / xs, None
        else:
            x, y, xerr, yerr = where / xs, (wob - 0.5 * error) / ys, None, 0.5 * error / ys
        axes.errorbar(
            x,
            y,
            xerr=xerr,
            yerr=yerr,
            ls="none",
            ms=5,
            mec="k",
            mew=0.6,
            capsize=2,
            elinewidth=1.0,
            label=f"{below} → {above} (bisected, ±{rtol:.1%})",
            zorder=4,
            **style,
        )
    return True


#: cell colours of the regimes (stickslip.analysis.outcome.REGIMES)
REGIME_COLOURS = {
    "steady": "#cfe8cf",
    "oscillating": "#e8f2b5",
    "stick-slip": "#f4a6a6",
    "stuck": "#7d7d7d",
    "undetermined": "#ffffff",
    "bistable": "#f9c96b",
    "transient": "#c8bfe7",
}

#: what each regime's cells mean, for the legend
REGIME_LABELS = {
    "steady": "steady rotation",
    "oscillating": "oscillating, no sticking",
    "stick-slip": "stick-slip (the only attractor)",
    "stuck": "bit stuck",
    "undetermined": "undetermined (run too short)",
    "bistable": "bistable: stick-slip cycle and stable steady rotation",
    "transient": "stick-slip transient (no cycle)",
}


def _regimes(axes, ds, xv, yv) -> None:
    """Paint each cell in its regime's colour (failed points blank), one legend entry per
    regime present."""
    from matplotlib.colors import ListedColormap

    from ..analysis.outcome import REGIMES

    codes = np.where(ds.status.values != 0, -1, ds.regime.values).astype(float)
    codes[codes < 0] = np.nan
    cmap = ListedColormap([REGIME_COLOURS[r] for r in REGIMES])
    axes.pcolormesh(xv, yv, codes.T, cmap=cmap, vmin=-0.5, vmax=len(REGIMES) - 0.5, shading="nearest")
    present = {int(c) for c in codes[np.isfinite(codes)].ravel()}
    for code, name in enumerate(REGIMES):
        if code in present:
            axes.plot([], [], "s", color=REGIME_COLOURS[name], mec="0.4", label=REGIME_LABELS[name])


def _paper_points(axes, ds, dims):
    """The paper's five cases at 100 rpm (tang2017 WOB x rpm maps only), one legend entry
    naming their WOB: labels beside points 20 kN apart overlap on a wide map."""
    if ds.attrs.get("case") != "tang2017" or set(dims) != {"wob", "rpm"}:
        return
    xs = float(ds[dims[0]].attrs["display_scale"])
    ys = float(ds[dims[1]].attrs["display_scale"])
    rpm = 100.0 * RPM
    pts = [(w, rpm) if dims[0] == "wob" else (rpm, w) for w in PAPER_WOB_POINTS]
    wobs = ", ".join(f"{w / 1e3:.0f}" for w in PAPER_WOB_POINTS)
    axes.plot(
        [p[0] / xs for p in pts],
        [p[1] / ys for p in pts],
        "o",
        mfc="white",
        mec="k",
        ms=5,
        label=f"Tang et al. (2017) cases: {wobs} kN at 100 rpm",
    )


#: map axis name -> the case's flat key holding its value (``rpm`` holds rad/s)
_CASE_KEYS = {"wob": "wob", "rpm": "rotary_speed"}


def operating_point(ds, dims) -> tuple[float, float] | None:
    """The case's own operating point on a two-axis map, in the axes' display units, or
    None when the case does not hold a value for both axes (read from ``case_json``)."""
    try:
        case = json.loads(ds.attrs["case_json"])
    except (KeyError, ValueError):
        return None
    point = []
    for dim in dims:
        value = case.get(_CASE_KEYS.get(dim, dim))
        if not isinstance(value, int | float) or isinstance(value, bool) or not np.isfinite(value):
            return None
        point.append(float(value) / float(ds[dim].attrs.get("display_scale", 1.0)))
    return point[0], point[1]


def _operating_point(axes, ds, dims):
    point = operating_point(ds, dims)
    if point is not None:
        axes.plot(
            *point, "*", color="gold", mec="k", ms=13, zorder=5, label=f"operating point ({ds.attrs.get('case')})"
        )


def nice_levels(values, count: int = 12) -> np.ndarray:
    """Contour levels at round numbers spanning ``values`` (finite ones), about ``count``
    of them, so that the colour bar's ticks read 0, 0.2, 0.4 ... rather than 0.006, 0.856."""
    from matplotlib.ticker import MaxNLocator

    low, high = float(np.nanmin(values)), float(np.nanmax(values))
    if low == high:
        return np.array([low - 0.5, low + 0.5])
    levels = MaxNLocator(count, steps=[1, 2, 2.5, 5, 10]).tick_values(low, high)
    return levels[(levels >= low - (levels[1] - levels[0])) & (levels <= high + (levels[1] - levels[0]))]


def _legend_below(fig, ax):
    """The map's legend below the axes (outside: it covers no part of the map; the colour
    bar, where there is one, holds the right-hand side)."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, fontsize=7, loc="outside lower center", ncols=2)


def _limits(values):
    step = 0.5 * (values[1] - values[0]) if values.size > 1 else 0.5
    return values[0] - step, values[-1] + step


def map_figures(ds, boundary=None, reference=None) -> dict:
    """Figures of a sweep dataset: ``map_*.png`` for two axes, ``sweep_*.png`` for one.

    ``boundary``: the exact critical boundary (closed-form pendulum maps); ``reference``:
    the same curve of the case's equivalent pendulum, drawn dotted on a simulated model's
    map for comparison.
    """
    dims = tuple(ds.stick_slip.dims)
    title = f"{ds.attrs.get('case', '')} ({ds.attrs.get('model', '')})"
    if len(dims) == 1:
        return _sweep_figures(ds, dims[0], title, boundary)
    xv, _, xlabel = _axis(ds, dims[0])
    yv, _, ylabel = _axis(ds, dims[1])
    figures = {}
    fig, ax = new_figure(7.2, 5.0)
    _regimes(ax, ds, xv, yv)
    _boundary(ax, ds, dims, boundary, reference)
    _paper_points(ax, ds, dims)
    _operating_point(ax, ds, dims)
    ax.set(xlabel=xlabel, ylabel=ylabel, title=f"Stick-slip map: {title}", xlim=_limits(xv), ylim=_limits(yv))
    _legend_below(fig, ax)
    figures["map_stick_slip"] = fig
    for name, label in (("severity", "severity (ω_max − ω_min) / 2|φ|"), ("period", "stick-slip period [s]")):
        fig, ax = new_figure(7.2, 5.0)
        values = ds[name].values.astype(float)
        if np.isfinite(values).any() and min(values.shape) >= 2:  # contours need a 2 x 2 grid
            filled = ax.contourf(xv, yv, values.T, levels=nice_levels(values), cmap="viridis")
            fig.colorbar(filled, ax=ax, label=label)
        _boundary(ax, ds, dims, boundary, reference)
        _paper_points(ax, ds, dims)
        _operating_point(ax, ds, dims)
        ax.set(
            xlabel=xlabel,
            ylabel=ylabel,
            title=f"{label.split(' [')[0].split(' (')[0].capitalize()}: {title}",
            xlim=_limits(xv),
            ylim=_limits(yv),
        )
        _legend_below(fig, ax)
        figures[f"map_{name}"] = fig
    return figures


def _sweep_figures(ds, dim, title, boundary) -> dict:
    xv, _, xlabel = _axis(ds, dim)
    panels = [
        ("stick_slip", "stick-slip (1 yes)", 1.0),
        ("severity", "severity", 1.0),
        ("period", "period [s]", 1.0),
        ("peak_bit_speed", "peak bit speed [rad/s]", 1.0),
        ("stick_fraction", "stick fraction", 1.0),
    ]
    if np.isfinite(ds.critical_wob.values).any():
        panels.append(("critical_wob", "critical WOB [kN]", 1e3))
    fig, axes = new_figure(7.5, 1.9 * len(panels), rows=len(panels))
    ok = ds.status.values == 0
    for ax, (name, label, scale) in zip(axes, panels):
        values = np.where(ok, ds[name].values.astype(float), np.nan) / scale
        if name == "stick_slip":
            ax.step(xv, values, where="mid", color="C3")
        else:
            ax.plot(xv, values, ".-", ms=3, lw=1.2)
        if name == "critical_wob" and dim != "wob":
            ax.set_title("critical WOB vs " + ds[dim].attrs.get("long_name", dim), fontsize=9)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
    if dim == "wob" and boundary is not None:
        for ax in axes:
            ax.axvline(boundary / float(ds[dim].attrs["display_scale"]), color="k", lw=1, ls=":")
    axes[0].set_title(f"Sweep: {title}", fontsize=10)
    axes[-1].set_xlabel(xlabel)
    return {f"sweep_{dim.replace('.', '_')}": fig}


def risk_figures(ds) -> dict:
    """Risk curve with confidence band, critical-WOB histogram, sensitivity ranking."""
    dim = ds.attrs["axis"]
    xv, _, xlabel = _axis(ds, dim)
    figures = {}
    fig, ax = new_figure()
    ax.fill_between(
        xv,
        ds.probability_low.values,
        ds.probability_high.values,
        color="C0",
        alpha=0.25,
        label=f"Wilson {float(ds.attrs['confidence']):.0%} band",
    )
    ax.plot(xv, ds.probability.values, color="C0", lw=1.6, label="P(stick-slip)")
    ax.set(
        xlabel=xlabel,
        ylabel="probability of stick-slip",
        ylim=(-0.02, 1.02),
        title=f"Stick-slip risk: {ds.attrs['case']} ({ds.attrs['samples']} samples)",
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    figures["risk_curve"] = fig
    wc = ds.critical_wob.values
    finite = wc[np.isfinite(wc)]
    if finite.size:
        fig, ax = new_figure()
        ax.hist(finite / 1e3, bins=min(60, max(10, finite.size // 50)), color="C1", alpha=0.8)
        ax.set(
            xlabel="critical WOB [kN]",
            ylabel="samples",
            title=f"Critical WOB distribution ({ds.critical_wob.attrs.get('method', '')})",
        )
        ax.grid(alpha=0.3)
        figures["risk_critical_wob"] = fig
    fig, ax = new_figure(6.0, 0.6 + 0.5 * ds.sizes["input"])
    names = [str(n) for n in ds.input.values]
    ax.barh(names[::-1], ds.sensitivity.values[::-1], color="C2")
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set(xlim=(-1, 1), xlabel=ds.sensitivity.attrs["long_name"], title="Sensitivity ranking")
    figures["risk_sensitivity"] = fig
    return figures
