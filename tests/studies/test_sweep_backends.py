"""Backends and the resumable store: same dataset everywhere, nothing lost, nothing mixed."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

import stickslip as ss
from stickslip.studies.sweeps import sweep

# a simulated model, a few ms a point: 10 m-cell waves would be slower, the pendulum is closed form
FAST_DISTRIBUTED = ["model.kind=distributed", "model.element_length=50 m", "simulation.duration=30 s"]


def cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "stickslip", *args], capture_output=True, text=True, timeout=600, **kw)


def test_dask_local_cluster_gives_the_same_dataset(tang):
    """An in-process LocalCluster (loopback only) and the serial backend agree bit for bit."""
    distributed = pytest.importorskip("distributed")
    case = ss.load_case("tang2017", FAST_DISTRIBUTED)
    serial = sweep(case, "wob=100kN:500kN:5", "rpm=60,120")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        on_dask = sweep(case, "wob=100kN:500kN:5", "rpm=60,120", scheduler=cluster)
    xr.testing.assert_identical(serial, on_dask)
    # the closed-form pendulum through Dask too
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        fast = sweep(tang, "wob=50kN:250kN:21", "rpm=20:200:19", scheduler=cluster, chunk_size=50)
    xr.testing.assert_identical(sweep(tang, "wob=50kN:250kN:21", "rpm=20:200:19"), fast)


def test_worker_processes_give_the_same_dataset():
    """Two spawned workers vs serial, on a lumped chain (eigen-decompositions: BLAS/LAPACK)."""
    case = ss.load_case("tang2017", ["model.kind=lumped", "model.elements=10"])
    serial = sweep(case, "wob=100kN:500kN:4", "rpm=60,120")
    pooled = sweep(case, "wob=100kN:500kN:4", "rpm=60,120", workers=2)
    xr.testing.assert_identical(serial, pooled)


def test_killed_sweep_resumes_without_recomputing(tmp_path):
    """Kill `stickslip map` mid-run (SIGKILL), rerun it: only missing chunks are computed and
    the dataset equals an uninterrupted run's."""
    # two workers whatever the machine's core count, so chunks finish a few at a time and
    # the kill lands half-way (all cores of a big machine could finish the grid in two bursts)
    args = [
        "map",
        "tang2017",
        "--x",
        "wob=100kN:500kN:24",
        "--y",
        "rpm=60,140",
        "--no-plots",
        "--quiet",
        "--json",
        "--workers",
        "2",
    ] + [a for s in FAST_DISTRIBUTED for a in ("--set", s)]
    out = tmp_path / "killed"
    process = subprocess.Popen(
        [sys.executable, "-m", "stickslip", *args, "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    store = out / "store"
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and len(list(store.glob("chunk-*.npz"))) < 5:
        time.sleep(0.05)
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=60)
    before = {p.name: p.stat().st_mtime_ns for p in store.glob("chunk-*.npz")}
    assert 5 <= len(before) < 24, "the sweep must be killed half-way"
    assert not (out / "map.nc").exists()
    # a kill in mid-write may leave a dotted temporary, never a half-written chunk-*.npz
    assert all(p.name.startswith(".chunk-") for p in store.glob("*.tmp"))

    rerun = cli(*args, "--out", str(out))
    assert rerun.returncode == 0, rerun.stderr
    record = json.loads(rerun.stdout)
    assert record["resumed_chunks"] == len(before)
    assert record["computed_chunks"] == record["chunks"] - len(before)
    for name, stamp in before.items():
        assert (store / name).stat().st_mtime_ns == stamp  # finished chunks untouched
    assert not list(store.glob("*.tmp"))  # the rerun cleared any leftover temporary

    whole = cli(*args, "--out", str(tmp_path / "whole"))
    assert whole.returncode == 0, whole.stderr
    with (
        xr.open_dataset(out / "map.nc", engine="h5netcdf") as a,
        xr.open_dataset(tmp_path / "whole" / "map.nc", engine="h5netcdf") as b,
    ):
        xr.testing.assert_identical(a.load(), b.load())


def test_store_is_locked_and_clears_a_killed_writers_temporaries(tmp_path):
    """One sweep at a time writes a store; the temporary of a writer killed mid-write
    (SIGKILL leaves it: no handler runs) is deleted by the next one and never read."""
    from stickslip.studies.store import ChunkStore

    path = tmp_path / "store"
    first = ChunkStore(path, {"sweep": 1})
    with pytest.raises(ss.InputError, match="no other running sweep"):
        ChunkStore(path, {"sweep": 1})
    first.write(0, {"x": np.arange(3.0)}, [])
    first.close()
    stale = path / ".chunk-000001.npz.k1ll3d.tmp"
    stale.write_bytes(b"PK\x03\x04 half a zip")
    with ChunkStore(path, {"sweep": 1}) as again:
        assert not stale.exists()
        loaded = again.load(2)
        assert set(loaded) == {0}
        np.testing.assert_array_equal(loaded[0][0]["x"], np.arange(3.0))
    with ChunkStore(path, {"sweep": 2}, fresh=True) as other:  # --fresh keeps nothing of the old sweep
        assert other.load(2) == {}
        assert sorted(p.name for p in path.iterdir() if p.name != ".lock") == ["manifest.json"]


def test_changed_case_or_grid_is_refused_for_resume(tmp_path, tang):
    store = tmp_path / "store"
    sweep(tang, "wob=50kN:250kN:5", store=store)
    stats: dict = {}
    again = sweep(tang, "wob=50kN:250kN:5", store=store, stats=stats)
    assert stats == {"chunks": 1, "computed": 0, "resumed": 1}
    assert int(again.stick_slip.sum()) > 0
    with pytest.raises(ss.InputError, match="--fresh"):
        sweep(tang, "wob=50kN:250kN:6", store=store)
    with pytest.raises(ss.InputError, match="--fresh"):
        sweep(tang.replace(damping_ratio=0.2), "wob=50kN:250kN:5", store=store)
    fresh = sweep(tang, "wob=50kN:250kN:6", store=store, fresh=True, stats=stats)
    assert fresh.sizes["wob"] == 6 and stats["computed"] == 1
    result = cli("map", "--x", "wob=50kN:250kN:7", "--out", str(tmp_path), "--quiet", "--no-plots")
    assert result.returncode == 2
    assert result.stderr.startswith("error: store = ") and len(result.stderr.strip().splitlines()) == 1


def test_refusal_says_what_differs_from_the_stored_sweep(tmp_path, tang):
    """The refusal names each changed field of the description with its stored and new
    value (a grid as its size and ends), the store, and the way out."""
    store = tmp_path / "store"
    sweep(tang, "wob=50kN:250kN:5", store=store)
    with pytest.raises(ss.InputError) as grid:
        sweep(tang, "wob=50kN:250kN:6", store=store)
    assert f"store = {str(store)!r}" in str(grid.value)
    assert "axes.wob was 5 values 50000.0..250000.0, now 6 values 50000.0..250000.0)" in str(grid.value)
    assert str(grid.value).endswith("-- use --fresh to discard it (or delete that folder), or another output folder")
    with pytest.raises(ss.InputError, match=r"case\.damping_ratio was 0\.1, now 0\.2\)"):
        sweep(tang.replace(damping_ratio=0.2), "wob=50kN:250kN:5", store=store)
    from stickslip.studies.store import describe_change

    assert describe_change({"fingerprint": "0"}, {"a": 1}) == (
        "its manifest.json does not describe its sweep (an older store)"
    )
    other = tmp_path / "photos"
    other.mkdir()
    (other / "holiday.jpg").write_bytes(b"not a chunk")
    with pytest.raises(ss.InputError, match="not discarded, not even with --fresh.*another output folder"):
        sweep(tang, "wob=50kN:250kN:5", store=other, fresh=True)
    assert (other / "holiday.jpg").exists()
    changes = describe_change({"sweep": {"a": 1, "b": 2, "c": 3, "d": 4}}, {"a": 0, "b": 0, "c": 0, "d": 0, "e": 0})
    assert changes == "a was 1, now 0; b was 2, now 0; c was 3, now 0 and 2 more"


def test_map_cli_writes_dataset_csv_and_figures(tmp_path):
    result = cli(
        "map",
        "tang2017",
        "--x",
        "wob=50kN:250kN:21",
        "--y",
        "rpm=20:200:19",
        "--out",
        str(tmp_path),
        "--csv",
        "--quiet",
        "--json",
    )
    assert result.returncode == 0, result.stderr
    record = json.loads(result.stdout)
    assert record["points"] == 21 * 19 and record["failed_points"] == 0
    names = {os.path.basename(f) for f in record["files"]}
    assert {"map.nc", "map.csv", "map_stick_slip.png", "map_severity.png", "map_period.png"} <= names
    with xr.open_dataset(tmp_path / "map.nc", engine="h5netcdf") as ds:
        assert ds.attrs["case"] == "tang2017" and ds.attrs["model"] == "pendulum"
        assert ds.attrs["stickslip_version"] == ss.__version__
        assert json.loads(ds.attrs["case_json"])["wob"] == 160e3
        assert ds.wob.attrs["units"] == "N"
    header = (tmp_path / "map.csv").read_text().splitlines()[0].split(",")
    # the rpm axis holds rad/s: its column is named for the quantity, not for another unit
    assert header[:3] == ["wob_N", "rotary_speed_rad_s", "stick_slip"]
    rows = (tmp_path / "map.csv").read_text().splitlines()[1:]
    regimes = {row.split(",")[header.index("regime")] for row in rows}
    assert regimes and regimes <= {
        "steady",
        "oscillating",
        "stick-slip",
        "stuck",
        "undetermined",
        "bistable",
        "transient",
    }
    sweep_1d = cli("map", "--x", "length=1000:6000:6", "--out", str(tmp_path / "one"), "--quiet")
    assert sweep_1d.returncode == 0, sweep_1d.stderr
    assert (tmp_path / "one" / "sweep_length.png").is_file()


@pytest.mark.parametrize(
    "args, field",
    [
        (["--x", "colour=1:2:3"], "--x"),
        (["--x", "wob=1:2"], "--x"),
        (["--workers", "0"], "--workers"),
        (["--x", "wob=50kN:250kN:3", "--y", "wob=1:2:3"], "--y"),
        (["--x", "wob=-5kN:5kN:3"], "wob"),
        (["--scheduler", "tcp://127.0.0.1:1", "--dask-local", "2"], "--scheduler"),
    ],
)
def test_map_cli_errors_are_one_line(tmp_path, args, field):
    result = cli("map", "--out", str(tmp_path), "--quiet", *args)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {field}"), result.stderr


@pytest.mark.parametrize(
    "backend, field",
    [
        ({"workers": 0}, "--workers"),
        ({"workers": 1.5}, "--workers"),
        ({"workers": True}, "--workers"),
        ({"dask_local": 0}, "--dask-local"),
        ({"scheduler": "tcp://127.0.0.1:1", "dask_local": 1}, "--scheduler"),
    ],
)
def test_api_refuses_impossible_backends_before_any_work(tang, tmp_path, backend, field):
    for run in (
        lambda: sweep(tang, "wob=50kN:250kN:3", store=tmp_path / "s", **backend),
        lambda: ss.risk(tang, ["mu_static=uniform(0.6,1.0)"], samples=10, x="wob=50kN:250kN:3", **backend),
    ):
        with pytest.raises(ss.InputError, match=f"^{field} = "):
            run()
    assert not (tmp_path / "s").exists()


def test_map_cli_on_a_local_dask_cluster(tmp_path):
    """--dask-local starts worker processes on the loopback and gets the serial answer."""
    args = ["map", "tang2017", "--x", "wob=100kN:500kN:3", "--y", "rpm=60,120", "--no-plots", "--quiet"]
    args += [a for s in FAST_DISTRIBUTED for a in ("--set", s)]
    on_dask = cli(*args, "--dask-local", "1", "--out", str(tmp_path / "dask"))
    assert on_dask.returncode == 0, on_dask.stderr
    serial = cli(*args, "--out", str(tmp_path / "serial"))
    with (
        xr.open_dataset(tmp_path / "dask" / "map.nc", engine="h5netcdf") as a,
        xr.open_dataset(tmp_path / "serial" / "map.nc", engine="h5netcdf") as b,
    ):
        xr.testing.assert_identical(a.load(), b.load())
    assert serial.returncode == 0


def _interactive_sigint():
    """In the child: Ctrl-C as a terminal delivers it. A suite started in the background by a
    non-interactive shell inherits SIGINT ignored, and Python then installs no
    KeyboardInterrupt handler: the map would rightly ignore the signal and run to the end."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_stops_workers_and_keeps_finished_chunks(tmp_path):
    """SIGINT (Ctrl-C) to a 2-worker map: exit 130 with a one-line hint, promptly; the store
    keeps the finished chunks for a resume."""
    out = tmp_path / "map"
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "stickslip",
            "map",
            "tang2017",
            "--x",
            "wob=100kN:500kN:40",
            "--y",
            "rpm=60,100,140,180",
            "--workers",
            "2",
            "--no-plots",
            "--quiet",
            "--out",
            str(out),
        ]
        + [a for s in FAST_DISTRIBUTED for a in ("--set", s)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_interactive_sigint,
    )
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and len(list((out / "store").glob("chunk-*.npz"))) < 3:
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    sent = time.monotonic()
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130
    assert time.monotonic() - sent < 20  # the queued chunks are dropped, the workers stopped
    assert err.strip().splitlines()[-1].startswith("interrupted: finished chunks are kept in")
    assert len(list((out / "store").glob("chunk-*.npz"))) >= 3
