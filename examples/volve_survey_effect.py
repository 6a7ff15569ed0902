"""What the survey changes: the Volve 15/9-F-5 string with and without its hole.

Contains data from the Volve field, courtesy of Equinor and the Volve licence partners.

Runs the built-in cases ``volve-f5`` (vertical) and ``volve-f5-survey`` (the real survey,
1.46 s.g. mud, wall friction 0.25) and writes, into the folder given (default
``volve-survey-output``):

* ``table.json``: static torque and drag (surface torque and hookload on/off bottom), the
  pendulum and lumped critical WOB, and the lumped limit cycle at 300 kN (period, stick
  fraction, peak bit speed), with and without the survey;
* ``volve_survey_runs.png``: bit speed and surface torque of the two lumped runs at 300 kN,
  and which string nodes are stuck against the wall;
* ``volve_depth.png`` and ``depth.json``: the same string drilled from 2000 m to TD along
  the survey (the drill pipe lengthened) -- static surface torque on/off bottom against bit
  depth, and the regime map over bit depth x WOB (7 depths, 100-300 kN in 10 kN steps) of the
  distributed model, 10 m cells, rigid BHA, with and without the survey, each point as
  ``stickslip map`` evaluates it (the regime rule of ``critical``), with the onset per depth.

The lumped model: 10 elements over the drill pipe, the BHA rigid on the bit (``bha =
"rigid"``), 100 rpm, damping ratio 0.1 at the bit. Takes a few minutes on one core; the
depth maps alone (``--depth-only``: writes only ``volve_depth.png`` and ``depth.json``)
about 90 s CPU.

    python examples/volve_survey_effect.py [OUT] [--depth-only]
"""

from __future__ import annotations

import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np

import stickslip as ss
from stickslip.config.well import torque_and_drag
from stickslip.errors import PhysicsWarning
from stickslip.models import build_model
from stickslip.plotting.figures import new_figure, save_figure

LUMPED = {"model": "lumped", "elements": 10, "bha": "rigid"}
WOB_CYCLE = 300e3
DEPTHS = np.linspace(2000.0, 3790.0, 7)
#: The depth map: the distributed model (10 m cells, the BHA rigid on the bit as in LUMPED),
#: WOB in 10 kN steps.
DISTRIBUTED_SETTINGS = {"element_length": 10.0, "elements": None, "bha": "rigid"}
MAP_WOBS = np.linspace(100e3, 300e3, 21)


def static(case) -> dict:
    s = torque_and_drag(case).summary()
    keys = (
        "surface_torque_rotating_off_bottom_Nm",
        "surface_torque_rotating_on_bottom_Nm",
        "hookload_rotating_off_bottom_N",
        "hookload_pulling_out_N",
        "hookload_running_in_N",
    )
    return {k: s[k] for k in keys}


def cycle(case) -> dict:
    model = build_model(case.replace(wob=WOB_CYCLE, **LUMPED))
    duration = max(60.0, 30.0 * model.first_period)
    start = time.process_time()
    run = model.simulate(duration)
    cpu = time.process_time() - start
    summary = model.summary(run)
    t = np.linspace(duration / 2, duration, 4001)
    top = run.sample(t)["top_torque"]
    return {
        "regime": summary.regime,
        "period_s": summary.period,
        "stick_fraction": summary.stick_fraction,
        "peak_bit_speed_rad_s": summary.max_bit_speed,
        "mean_surface_torque_Nm": float(np.mean(top)),
        "phases": len(run.phases),
        "contact_events": sum(ph.outcome == "contact" for ph in run.phases),
        "simulated_s": duration,
        "cpu_s": cpu,
        "_run": run,
        "_model": model,
    }


def main(out: Path) -> None:
    warnings.simplefilter("ignore", PhysicsWarning)
    out.mkdir(parents=True, exist_ok=True)
    cases = {
        "vertical (volve-f5)": ss.load_case("volve-f5"),
        "with survey (volve-f5-survey)": ss.load_case("volve-f5-survey"),
    }
    table = {}
    runs = {}
    for label, case in cases.items():
        row = {"static": static(case), "pendulum_critical_wob_N": case.critical_wob()}
        lumped = case.replace(**LUMPED)
        start = time.process_time()
        row["lumped_critical_wob_N"] = build_model(lumped).critical_wob()
        row["lumped_critical_cpu_s"] = time.process_time() - start
        c = cycle(case)
        runs[label] = (c.pop("_run"), c.pop("_model"))
        row["lumped_cycle_300kN"] = c
        table[label] = row
        print(label, json.dumps(row, indent=1), flush=True)
    (out / "table.json").write_text(json.dumps(table, indent=1) + "\n")

    figure, axes = new_figure(8.0, 7.0, rows=3)
    colours = {"vertical (volve-f5)": "#1f77b4", "with survey (volve-f5-survey)": "#d62728"}
    for label, (run, _model) in runs.items():
        t = np.linspace(run.duration - 40.0, run.duration, 8001)
        samples = run.sample(t)
        axes[0].plot(t, samples["bit_speed"], color=colours[label], label=label, lw=0.9)
        axes[1].plot(t, samples["top_torque"] / 1e3, color=colours[label], label=label, lw=0.9)
        if hasattr(run, "stuck_nodes"):
            stuck = run.stuck_nodes(t)
            depths = np.concatenate([_model.node_depths(), [run.chain.size]])[: stuck.shape[1]]
            for j in range(stuck.shape[1] - 1):
                axes[2].fill_between(t, j, j + 0.8, where=stuck[:, j], color="#d62728", lw=0, step="mid")
            axes[2].fill_between(
                t, stuck.shape[1] - 1, stuck.shape[1] - 0.2, where=stuck[:, -1], color="k", lw=0, step="mid"
            )
            axes[2].set_yticks(np.arange(stuck.shape[1]) + 0.4)
            axes[2].set_yticklabels([f"{d:.0f} m" for d in depths[:-1]] + ["bit"], fontsize=6)
    axes[0].set_ylabel("bit speed [rad/s]")
    axes[1].set_ylabel("surface torque [kN m]")
    axes[2].set_ylabel("stuck (with survey)")
    axes[2].set_xlabel("time [s]")
    axes[0].set_title(f"Volve 15/9-F-5, lumped (10 elements, rigid BHA), {WOB_CYCLE / 1e3:.0f} kN, 100 rpm", fontsize=9)
    axes[0].legend(fontsize=7, loc="upper right")
    save_figure(figure, out / "volve_survey_runs.png")

    depth_map(out, cases)


def depth_map(out: Path, cases: dict | None = None) -> dict:
    """``volve_depth.png`` and ``depth.json``: the string drilled from 2000 m to TD.

    The distributed model, 10 m cells, rigid BHA, WOB in 10 kN steps; each point is a
    ``probe`` (the regime rule of ``critical``) as ``ss.sweep`` evaluates it. The bisected
    onset at 10 m cells is within 1.2 kN (vertical) and 4.3 kN (survey) of 2.5 m cells at
    2000 m and within 0.5 kN of 5 m cells at TD (README, "What the survey changes"): below
    the step.
    """
    warnings.simplefilter("ignore", PhysicsWarning)
    out.mkdir(parents=True, exist_ok=True)
    if cases is None:
        cases = {
            "vertical (volve-f5)": ss.load_case("volve-f5"),
            "with survey (volve-f5-survey)": ss.load_case("volve-f5-survey"),
        }
    survey_case = cases["with survey (volve-f5-survey)"]
    torque_off, torque_on = [], []
    for depth in DEPTHS:
        case = survey_case.replace(string=_at_depth(survey_case, depth))
        s = static(case)
        torque_off.append(s["surface_torque_rotating_off_bottom_Nm"])
        torque_on.append(s["surface_torque_rotating_on_bottom_Nm"])
    maps, cpu = {}, {}
    for label, case in cases.items():
        start = time.process_time()
        maps[label] = ss.sweep(
            case.replace(**DISTRIBUTED_SETTINGS),
            x=f"length={DEPTHS[0]:.0f}m:{DEPTHS[-1]:.0f}m:{len(DEPTHS)}",
            y=f"wob={MAP_WOBS[0] / 1e3:.0f}kN:{MAP_WOBS[-1] / 1e3:.0f}kN:{len(MAP_WOBS)}",
            model="distributed",
            workers=1,
        )
        cpu[label] = time.process_time() - start
        print(f"{label}: depth map {cpu[label]:.1f} s CPU", flush=True)
    regimes = {k: m.regime.transpose("wob", "length").values for k, m in maps.items()}
    onsets = {k: _onset(m.stick_slip.transpose("wob", "length").values) for k, m in maps.items()}

    figure = new_figure(10.0, 4.0)[0]
    figure.clear()
    left, middle, right = figure.subplots(1, 3)
    left.plot(DEPTHS, np.array(torque_off) / 1e3, "o-", label="off bottom")
    left.plot(DEPTHS, np.array(torque_on) / 1e3, "s-", label="on bottom (100 kN)")
    left.set_xlabel("bit depth MD [m]")
    left.set_ylabel("static surface torque, survey [kN m]")
    left.legend(fontsize=7)
    # regime codes (stickslip.analysis.outcome.REGIMES) -> colour classes
    classes = {
        "steady": 0,
        "oscillating": 0,
        "stuck": 3,
        "undetermined": 3,
        "stick-slip": 2,
        "bistable": 2,
        "transient": 1,
    }
    from matplotlib.colors import ListedColormap

    from stickslip.analysis.outcome import REGIMES

    colours = ListedColormap(["#9ad29a", "#f5b041", "#d62728", "#bbbbbb"])
    half = (DEPTHS[1] - DEPTHS[0]) / 2  # the onset line: the lower edge of each depth's first red cell
    edges = np.concatenate([[DEPTHS[0] - half], (DEPTHS[1:] + DEPTHS[:-1]) / 2, [DEPTHS[-1] + half]])
    styles = {"vertical (volve-f5)": ("#1f77b4", "--"), "with survey (volve-f5-survey)": ("k", "-")}
    for ax, label in ((middle, "vertical (volve-f5)"), (right, "with survey (volve-f5-survey)")):
        codes = regimes[label]
        shown = np.vectorize(lambda c: classes[REGIMES[c]] if c >= 0 else 3)(codes)
        ax.pcolormesh(DEPTHS, MAP_WOBS / 1e3, shown, vmin=-0.5, vmax=3.5, cmap=colours, shading="nearest")
        for other, (colour, dash) in styles.items():
            ax.stairs(
                onsets[other] / 1e3 - 5.0,
                edges,
                color=colour,
                ls=dash,
                lw=1.2,
                label=f"onset, {other.split(' (')[0]}",
            )
        ax.set_xlabel("bit depth MD [m]")
        ax.set_title(f"distributed, {label.split(' (')[0]}", fontsize=8)
        ax.set_ylim(MAP_WOBS[0] / 1e3 - 5.0, MAP_WOBS[-1] / 1e3 + 5.0)
    middle.set_ylabel("WOB [kN]")
    right.legend(fontsize=6, loc="upper right")
    figure.suptitle(
        "Volve 15/9-F-5 drilled from 2000 m to TD: distributed model, 10 m cells, rigid BHA, 100 rpm;"
        " red stick-slip, orange transient, green none",
        fontsize=8,
    )
    save_figure(figure, out / "volve_depth.png")
    depth_table = {
        "depth_m": DEPTHS.tolist(),
        "static_surface_torque_off_bottom_Nm": torque_off,
        "static_surface_torque_on_bottom_Nm": torque_on,
        "wob_N": MAP_WOBS.tolist(),
        "onset_wob_N": {k: v.tolist() for k, v in onsets.items()},
        "regime": {
            k: [[REGIMES[c] if c >= 0 else "failed" for c in row] for row in v.tolist()] for k, v in regimes.items()
        },
        "period_s": {k: m.period.transpose("wob", "length").values.tolist() for k, m in maps.items()},
        "map_cpu_s": cpu,
    }
    (out / "depth.json").write_text(json.dumps(depth_table, indent=1) + "\n")
    print(json.dumps({k: depth_table[k] for k in ("depth_m", "onset_wob_N", "map_cpu_s")}, indent=1))
    return depth_table


def _onset(stick_slip: np.ndarray) -> np.ndarray:
    """Per depth (column), the lowest WOB of the map with a stick-slip cycle [N] (NaN: none)."""
    found = stick_slip == 1
    first = np.argmax(found, axis=0)
    return np.where(found.any(axis=0), MAP_WOBS[first], np.nan)


def _at_depth(case, depth):
    """The string with its top section (the drill pipe) lengthened or shortened to ``depth``."""
    sections = list(case.string.sections)
    rest = sum(s.length for s in sections[1:])
    import dataclasses

    sections[0] = dataclasses.replace(sections[0], length=depth - rest)
    return dataclasses.replace(case.string, sections=tuple(sections))


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--depth-only"]
    folder = Path(args[0]) if args else Path("volve-survey-output")
    if "--depth-only" in sys.argv[1:]:
        depth_map(folder)
    else:
        main(folder)
