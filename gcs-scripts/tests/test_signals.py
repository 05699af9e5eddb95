"""Nothing lost: SIGINT and SIGTERM end `x4 sim` between two steps with every CSV
complete and flushed (exit code 128 + the signal: 130 and 143), and end `x4 sitl` with every
tlog record whole (exit code 0)."""

import pathlib
import signal
import struct
import subprocess
import sys
import time

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from x4sitl import sitl  # noqa: E402

LONG = ('name = "long-hover"\nduration = 3600.0\nvehicles = 2\n'
        '[commands]\nkind = "formation"\n'
        'path = { kind = "hover", origin = [0.0, 0.0, 0.0], altitude = 2.0, climb_time = 2.0 }\n')


def stop_a_long_sim(x4_bin, tmp_path, sig, log, size, *args):
    """Starts LONG (an hour of flight) writing into tmp_path/out, sends `sig` once the log
    `log` has grown past `size` bytes, and returns the exit code, stderr and output folder."""
    scenario = tmp_path / "long.toml"
    scenario.write_text(LONG)
    out = tmp_path / "out"
    proc = subprocess.Popen([str(x4_bin), "sim", str(scenario), "--out", str(out), "--no-figures", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        first = out / log
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not (first.exists() and first.stat().st_size > size):
            time.sleep(0.05)
        assert proc.poll() is None, "the hour-long run ended by itself"
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return proc.returncode, err, out


@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_ends_x4_sim_with_complete_csvs(x4_bin, tmp_path, sig, code):
    returncode, err, out = stop_a_long_sim(x4_bin, tmp_path, sig, "vehicle-0.csv", 1_000_000)
    assert returncode == code, err
    assert "complete and flushed" in err, err
    lengths = []
    for i in (0, 1):
        text = (out / f"vehicle-{i}.csv").read_text()
        assert text.endswith("\n")
        lines = text.splitlines()
        header = lines[0].split(",")
        last = lines[-1].split(",")
        assert len(last) == len(header), lines[-1]
        values = [float(x) for x in last]
        assert values[0] == pytest.approx((len(lines) - 2) * 0.001, abs=1e-9)
        lengths.append(len(lines))
    # both vehicles stopped on the same step, well before the hour
    assert lengths[0] == lengths[1] and 1000 < lengths[0] < 3_600_000
    assert not (out / "summary.json").exists()


def test_sigterm_ends_x4_sitl_with_whole_tlog_records(tmp_path):
    with sitl(vehicles=1, args=["--tlog", tmp_path]) as s:
        time.sleep(2.5)
        s.process.send_signal(signal.SIGTERM)
        assert s.process.wait(timeout=10) == 0
    data = (tmp_path / "vehicle-1.tlog").read_bytes()
    pos, records = 0, 0
    while pos < len(data):
        frame = data[pos + 8:]
        assert frame[:1] == b"\xfd", f"record {records} at byte {pos} is cut or misaligned"
        size = 12 + frame[1] + (13 if frame[2] & 1 else 0)
        assert len(frame) >= size, f"record {records} is truncated"
        pos += 8 + size
        records += 1
    assert pos == len(data) and records > 100
    (stamp,) = struct.unpack(">Q", data[-8 - size:-size])
    assert abs(stamp / 1e6 - time.time()) < 60
