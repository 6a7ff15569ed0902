"""Figures of sampled solutions (matplotlib, no global pyplot state).

Each function takes already-sampled series (``Solution.sample``) and returns a
``matplotlib.figure.Figure``; :func:`save_figure` writes a PNG atomically.
"""

from __future__ import annotations

import io as _io
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..io.files import atomic_write_bytes


def new_figure(width: float = 7.0, height: float = 4.2, rows: int = 1) -> tuple[Figure, object]:
    """A figure attached to the Agg canvas, with one axes (``rows`` > 1: an array of
    ``rows`` stacked axes sharing x)."""
    figure = Figure(figsize=(width, height), dpi=120, layout="constrained")
    FigureCanvasAgg(figure)
    if rows == 1:
        return figure, figure.add_subplot(1, 1, 1)
    return figure, figure.subplots(rows, 1, sharex=True)


def save_figure(figure: Figure, path: str | Path) -> Path:
    """Write ``figure`` as PNG to ``path`` atomically."""
    buffer = _io.BytesIO()
    figure.savefig(buffer, format="png")
    return atomic_write_bytes(path, buffer.getvalue())


def _lines(axes, curves: dict, key: str, x_key: str = "time"):
    for label, samples in curves.items():
        axes.plot(samples[x_key], samples[key], label=label, lw=1.2)
    if len(curves) > 1:
        axes.legend(fontsize=8)
    axes.grid(alpha=0.3)


def bit_speed_figure(curves: dict, table_speed: float | None = None, title: str = "Bit speed") -> Figure:
    """Bit speed [rad/s] versus time [s] for each labelled series; table speed dashed."""
    figure, axes = new_figure()
    _lines(axes, curves, "bit_speed")
    if table_speed is not None:
        axes.axhline(table_speed, color="k", ls="--", lw=0.8, label="rotary table")
    axes.axhline(0.0, color="grey", lw=0.5)
    axes.set(xlabel="time t [s]", ylabel="bit speed dθ_B/dt [rad/s]", title=title)
    return figure


def relative_angle_figure(curves: dict, title: str = "Angle of the bit relative to the table") -> Figure:
    """Relative angle th_Br = th_B - phi t [rad] versus time [s]."""
    figure, axes = new_figure()
    _lines(axes, curves, "relative_angle")
    axes.set(xlabel="time t [s]", ylabel="relative angle θ_Br [rad]", title=title)
    return figure


def torque_figure(curves: dict, key: str = "driving_torque", title: str | None = None) -> Figure:
    """Driving (string) or friction torque on the bit [kN m] versus time [s]."""
    figure, axes = new_figure()
    for label, samples in curves.items():
        axes.plot(samples["time"], np.asarray(samples[key]) / 1e3, label=label, lw=1.2)
    if len(curves) > 1:
        axes.legend(fontsize=8)
    axes.grid(alpha=0.3)
    names = {"driving_torque": "driving torque −K_D θ_Br", "friction_torque": "friction torque on the bit"}
    axes.set(xlabel="time t [s]", ylabel=f"{names.get(key, key)} [kN·m]", title=title or names.get(key, key))
    return figure


def phase_plane_figure(curves: dict, title: str = "Phase plane relative to the table") -> Figure:
    """Relative speed [rad/s] versus relative angle [rad]."""
    figure, axes = new_figure(6.0, 5.0)
    _lines(axes, curves, "relative_speed", x_key="relative_angle")
    axes.set(xlabel="relative angle θ_Br [rad]", ylabel="relative speed dθ_Br/dt [rad/s]", title=title)
    return figure


def run_figures(label: str, samples: dict, table_speed: float) -> dict[str, Figure]:
    """The standard figures of one run, keyed by file stem."""
    curves = {label: samples}
    return {
        "bit_speed": bit_speed_figure(curves, table_speed),
        "relative_angle": relative_angle_figure(curves),
        "driving_torque": torque_figure(curves, "driving_torque"),
        "friction_torque": torque_figure(curves, "friction_torque"),
        "phase_plane": phase_plane_figure(curves),
    }


def save_figures(figures: dict[str, Figure], folder: str | Path) -> list[Path]:
    """Save each figure as ``folder/<stem>.png``; returns the paths."""
    folder = Path(folder)
    return [save_figure(figure, folder / f"{stem}.png") for stem, figure in figures.items()]


def model_run_figures(label: str, samples: dict, table_speed: float) -> dict[str, Figure]:
    """Figures of a run of any model: bit speed, torques on the bit, torque at the top."""
    curves = {label: samples}
    figures = {
        "bit_speed": bit_speed_figure(curves, table_speed),
        "driving_torque": torque_figure(curves, "driving_torque", "string torque on the bit"),
        "friction_torque": torque_figure(curves, "friction_torque"),
    }
    if "top_torque" in samples:
        figures["top_torque"] = torque_figure(curves, "top_torque", "torque at the top of the string")
    return figures


def mode_shape_figure(shapes: dict, title: str = "Torsional mode shapes (table fixed, bit free)") -> Figure:
    """Twist amplitude (1 at the bit) versus depth [m] for each labelled mode."""
    figure, axes = new_figure(6.0, 5.0)
    for label, (depth, shape) in shapes.items():
        axes.plot(shape, depth, label=label, lw=1.2)
    axes.invert_yaxis()
    axes.axvline(0.0, color="grey", lw=0.5)
    axes.legend(fontsize=8)
    axes.grid(alpha=0.3)
    axes.set(xlabel="twist amplitude (bit = 1)", ylabel="depth [m]", title=title)
    return figure
