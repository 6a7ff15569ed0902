"""Record readers: CSV, Parquet, MATLAB and LAS round trips, column maps, units, bad input."""

import math

import numpy as np
import pytest

from stickslip.errors import InputError, UnitError
from stickslip.io.measured import ColumnMap, iter_record, read_record

RPM = 2 * math.pi / 60


def _columns(n=500):
    t = np.arange(n) * 0.01
    return {
        "Time": t,
        "BitRPM": 60 + 40 * np.sin(2 * np.pi * t),
        "TopRPM": np.full(n, 60.0),
        "TorqueKNm": 5.0 + 0.1 * np.cos(t),
        "WOB_klbf": np.full(n, 20.0),
    }


MAP = ColumnMap(
    {"time": "Time", "bit_speed": "BitRPM", "rpm": "TopRPM", "surface_torque": "TorqueKNm", "wob": "WOB_klbf"},
    {"surface_torque": "kN*m", "wob": "klbf"},
)


def _check(dataset, columns):
    assert np.allclose(dataset.time.values, columns["Time"])
    assert np.allclose(dataset.bit_speed.values, columns["BitRPM"] * RPM, rtol=1e-12)  # rpm is the default
    assert np.allclose(dataset.top_speed.values, 60 * RPM)  # "rpm" is read as top_speed
    assert np.allclose(dataset.surface_torque.values, columns["TorqueKNm"] * 1e3)
    assert np.allclose(dataset.wob.values, 20 * 4448.221615260501)  # klbf, pint's value
    assert dataset.bit_speed.attrs["units"] == "rad/s" and dataset.bit_speed.attrs["source_column"] == "BitRPM"
    assert dataset.attrs["sampling"]["sample_rate_Hz"] == pytest.approx(100.0)
    assert dataset.attrs["sampling"]["gaps"] == []


def test_csv_round_trip(tmp_path):
    import pandas as pd

    columns = _columns()
    path = tmp_path / "log.csv"
    pd.DataFrame(columns).to_csv(path, index=False, sep=";")
    _check(read_record(path, MAP), columns)
    # chunks of any size give the same samples
    _, _, chunks = iter_record(path, MAP, chunk=77)
    assert np.allclose(np.concatenate([c["bit_speed"] for c in chunks]), columns["BitRPM"] * RPM)


def test_csv_with_date_times_and_default_column_names(tmp_path):
    import pandas as pd

    n = 50
    stamps = pd.date_range("2024-01-01 00:00:00", periods=n, freq="100ms")
    frame = pd.DataFrame({"time": stamps.astype(str), "bit_speed": np.full(n, 30.0)})
    path = tmp_path / "log.csv"
    frame.to_csv(path, index=False)
    dataset = read_record(path)  # columns found by their own names, speeds in rpm
    assert np.allclose(dataset.time.values, np.arange(n) * 0.1)
    assert np.allclose(dataset.bit_speed.values, 30 * RPM)


def test_parquet_round_trip(tmp_path):
    import pandas as pd

    columns = _columns()
    path = tmp_path / "log.parquet"
    pd.DataFrame(columns).to_parquet(path, engine="pyarrow")
    _check(read_record(path, MAP), columns)


def test_mat_round_trip(tmp_path):
    from scipy.io import savemat

    columns = _columns()
    path = tmp_path / "log.mat"
    savemat(path, {name: values.reshape(-1, 1) for name, values in columns.items()})
    _check(read_record(path, MAP), columns)


def test_las_round_trip_uses_the_curves_units(tmp_path):
    import lasio

    columns = _columns()
    las = lasio.LASFile()
    las.append_curve("TIME", columns["Time"], unit="s")
    las.append_curve("BITRPM", columns["BitRPM"], unit="RPM")
    las.append_curve("TQ", columns["TorqueKNm"], unit="kN.m")
    path = tmp_path / "log.las"
    with open(path, "w") as stream:
        las.write(stream)
    dataset = read_record(path, ColumnMap({"time": "TIME", "bit_speed": "BITRPM", "surface_torque": "TQ"}))
    assert np.allclose(dataset.bit_speed.values, columns["BitRPM"] * RPM)
    assert np.allclose(dataset.surface_torque.values, columns["TorqueKNm"] * 1e3)
    assert dataset.surface_torque.attrs["source_unit"] == "kN.m"


def test_column_map_file(tmp_path):
    path = tmp_path / "map.toml"
    path.write_text(
        '[columns]\ntime = "Time"\nbit_speed = { column = "BitRPM", unit = "rad/s" }\n[units]\nwob = "kN"\n'
    )
    mapping = ColumnMap.from_file(path)
    assert mapping.columns == {"time": "Time", "bit_speed": "BitRPM"}
    assert mapping.units == {"bit_speed": "rad/s", "wob": "kN"}
    path.write_text('[colums]\ntime = "Time"\n')
    with pytest.raises(InputError, match="only the tables"):
        ColumnMap.from_file(path)
    path.write_text('[columns]\nbit_speed = { col = "BitRPM" }\n')
    with pytest.raises(InputError, match=r"^--map columns\.bit_speed = .* is not allowed: a table \{column"):
        ColumnMap.from_file(path)
    # the same table parsed elsewhere (the web app's text box) names its own field
    assert ColumnMap.from_table({"columns": {"time": "Time"}}) == ColumnMap({"time": "Time"})
    with pytest.raises(InputError, match=r"^column_map = \['colums'\] is not allowed: only the tables"):
        ColumnMap.from_table({"colums": {}}, "column_map")


def test_bad_input_names_the_problem(tmp_path):
    import pandas as pd

    columns = _columns()
    path = tmp_path / "log.csv"
    pd.DataFrame(columns).to_csv(path, index=False)
    with pytest.raises(InputError, match="column bit_speed.*'Nope'.*a column of the file: Time, BitRPM"):
        read_record(path, ColumnMap({"time": "Time", "bit_speed": "Nope"}))
    with pytest.raises(InputError, match="column bit_speed.*column map"):
        read_record(path, ColumnMap({"time": "Time"}))
    with pytest.raises(UnitError, match="unit of bit_speed.*'Hz'.*not a frequency"):
        read_record(path, MAP.merged(units={"bit_speed": "Hz"}))
    with pytest.raises(UnitError, match="unit of surface_torque.*'kN'.*wrong dimension"):
        read_record(path, MAP.merged(units={"surface_torque": "kN"}))
    with pytest.raises(InputError, match="column map.*'speed'"):
        ColumnMap({"speed": "BitRPM"})
    with pytest.raises(InputError, match="existing record file"):
        read_record(tmp_path / "missing.csv", MAP)
    with pytest.raises(InputError, match="a file ending in"):
        read_record(tmp_path / "log.xyz", MAP)
    backwards = pd.DataFrame({k: v[::-1] for k, v in columns.items()})
    backwards.to_csv(path, index=False)
    with pytest.raises(InputError, match="strictly increasing"):
        read_record(path, MAP)
    pd.DataFrame({k: v[:0] for k, v in columns.items()}).to_csv(path, index=False)
    with pytest.raises(InputError, match="non-empty"):
        read_record(path, MAP)


def test_follow_csv_reads_only_complete_new_lines(tmp_path):
    from stickslip.io.measured import follow_csv

    path = tmp_path / "log.csv"
    path.write_text("t,w\n0,60\n0.1,61\n0.2,6")  # the last line is being written
    _, read_new = follow_csv(path, ColumnMap({"time": "t", "bit_speed": "w"}))
    first = read_new()
    assert np.allclose(first["time"], [0.0, 0.1]) and np.allclose(first["bit_speed"], [60 * RPM, 61 * RPM])
    with open(path, "a") as stream:
        stream.write("2\n0.3,63\n")
    second = read_new()
    assert np.allclose(second["time"], [0.2, 0.3]) and np.allclose(second["bit_speed"], [62 * RPM, 63 * RPM])
    assert read_new()["time"].size == 0
    with pytest.raises(InputError, match="column bit_speed"):
        follow_csv(path, ColumnMap({"time": "t", "bit_speed": "x"}))
