"""`x4 sim --log-format ulog`: PX4's log format, read back with PX4's own reader (pyulog)."""

import json
import pathlib
import signal
import subprocess
import sys

import numpy as np
import pytest
from pyulog import ULog

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

from test_signals import stop_a_long_sim  # noqa: E402


def sim(x4_bin, *args, check=True):
    return subprocess.run([str(x4_bin), "sim", *args], capture_output=True, text=True, check=check, timeout=600)


def summary(out_dir):
    return json.loads((out_dir / "summary.json").read_text())


def test_ulog_holds_the_csv_rows_as_px4_floats(x4_bin, tmp_path):
    # `paper`: three vehicles, the fault and the gusts; the same seed written both ways.
    csv_dir, ulog_dir = tmp_path / "csv", tmp_path / "ulog"
    sim(x4_bin, "paper", "--no-figures", "--out", str(csv_dir))
    sim(x4_bin, "paper", "--no-figures", "--log-format", "ulog", "--out", str(ulog_dir))
    assert not list(ulog_dir.glob("*.csv"))
    for i in range(3):
        log = ULog(str(ulog_dir / f"vehicle-{i}.ulg"))
        assert log.msg_info_dict["sys_name"] == "x4-formation"
        data = log.get_dataset("vehicle_step").data
        rows = np.genfromtxt(csv_dir / f"vehicle-{i}.csv", delimiter=",", names=True)
        # every step, from t = 0 to the end, in microseconds as PX4 stamps its topics
        assert len(data["timestamp"]) == len(rows) > 10_000
        assert np.array_equal(data["timestamp"], np.round(rows["t"] * 1e6).astype(np.uint64))
        for name in rows.dtype.names[1:]:
            # every other column is the CSV's number rounded to float32, exactly
            assert np.array_equal(data[name], rows[name].astype(np.float32), equal_nan=True), name
    # the format of the log does not change the flight
    a, b = summary(csv_dir), summary(ulog_dir)
    for key in ["per_vehicle", "separations"]:
        assert a[key] == b[key], key


def test_ulog_decimates_with_log_every(x4_bin, tmp_path):
    out_dir = tmp_path / "hover"
    sim(x4_bin, "hover", "--no-figures", "--log-format", "ulog", "--log-every", "10", "--out", str(out_dir))
    t = ULog(str(out_dir / "vehicle-0.ulg")).get_dataset("vehicle_step").data["timestamp"]
    # 15 s at 1 kHz, every 10th step: 1501 records, 10 ms apart
    assert len(t) == 1501
    assert set(np.diff(t)) == {10_000}
    assert summary(out_dir)["log"] == {"format": "ulog", "every": 10}
    # the vehicle ended near 2 m altitude (z = -2 in NED)
    z = ULog(str(out_dir / "vehicle-0.ulg")).get_dataset("vehicle_step").data["z"]
    assert abs(z[-1] + 2.0) < 0.05


@pytest.mark.parametrize("bad", ["ulg", "binary", ""])
def test_an_unknown_log_format_is_a_clear_usage_error(x4_bin, tmp_path, bad):
    r = sim(x4_bin, "hover", "--log-format", bad, "--out", str(tmp_path / "x"), check=False)
    assert r.returncode == 2
    assert "--log-format" in r.stderr and "csv" in r.stderr and "ulog" in r.stderr, r.stderr


def test_the_readme_ulog_example_works_as_written(x4_bin, tmp_path):
    import re

    readme = (pathlib.Path(__file__).resolve().parents[2] / "README.md").read_text()
    m = re.search(r"<!-- example: ulog -->\s*```python\n(.*?)```", readme, re.S)
    assert m, "README has no `ulog` example"
    # the README's command, run where the example looks for its output (out/...)
    subprocess.run([str(x4_bin), "sim", "formation", "--log-format", "ulog", "--no-figures"],
                   cwd=tmp_path, capture_output=True, text=True, check=True, timeout=600)
    script = tmp_path / "readme_ulog.py"
    script.write_text(m.group(1))
    out = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr
    assert "steps, last at t = " in out.stdout and "altitude" in out.stdout, out.stdout


def test_sigint_leaves_every_ulog_whole_and_on_the_same_step(x4_bin, tmp_path):
    # an hour-long two-vehicle hover, stopped by Ctrl-C once its logs are growing
    returncode, err, out = stop_a_long_sim(x4_bin, tmp_path, signal.SIGINT, "vehicle-0.ulg", 2_000_000,
                                           "--log-format", "ulog")
    assert returncode == 130, err
    assert "complete and flushed" in err, err
    stamps = [ULog(str(out / f"vehicle-{i}.ulg")).get_dataset("vehicle_step").data["timestamp"] for i in (0, 1)]
    # every record whole and in order, 1 ms apart, both vehicles ending on the same step
    for t in stamps:
        assert len(t) > 10_000 and t[0] == 0
        assert set(np.diff(t)) == {1000}
    assert len(stamps[0]) == len(stamps[1])
    # no partial record at the end: what is not records is the same definitions in both files
    heads = [(out / f"vehicle-{i}.ulg").stat().st_size - 197 * len(stamps[i]) for i in (0, 1)]
    assert heads[0] == heads[1] and 0 < heads[0] < 4096, heads
