"""`x4 sitl --tlog DIR` writes one telemetry log per vehicle that mavlogdump.py reads."""

import pathlib
import subprocess
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from x4sitl import sitl  # noqa: E402


def test_tlogs_are_readable_by_mavlogdump(tmp_path):
    with sitl(vehicles=2, args=["--tlog", tmp_path]):
        time.sleep(3)
    dump = pathlib.Path(sys.executable).with_name("mavlogdump.py")
    for sysid in (1, 2):
        log = tmp_path / f"vehicle-{sysid}.tlog"
        out = subprocess.run([sys.executable, str(dump), "--types", "HEARTBEAT", str(log)],
                             capture_output=True, text=True, check=True, timeout=60).stdout
        beats = [ln for ln in out.splitlines() if "HEARTBEAT" in ln and "autopilot : 12" in ln]
        assert len(beats) >= 3, out
