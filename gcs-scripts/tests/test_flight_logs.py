"""Flight logs as a MAVSDK-Python (`mavsdk-grpc` 4.0.5, asyncio) user sees them on `x4
sitl`: one ULog per flight, arming to disarming, listed by `log_files.get_entries`,
downloaded byte for byte as the file on disk, read by pyulog with PX4's topics and the
flight in them, and gone after `erase_all_log_files`.

`flight_logs.py` runs in a process group of its own (`flight_runner.py`), killed with its
mavsdk_server if it overruns; its result is read from a JSON file.
"""

import os
import pathlib
import sys

import numpy as np
from pyulog import ULog

HERE = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(HERE))

from flight_runner import fly  # noqa: E402
from x4sitl import sitl  # noqa: E402

# the System's own mavsdk_server gRPC port, away from MAVSDK's default and other tests'
GRPC_BASE = 56000


def test_a_flight_is_logged_listed_downloaded_and_erased(tmp_path):
    logs = tmp_path / "logs"
    with sitl(vehicles=1, args=["--log-dir", str(logs)]) as swarm:
        grpc = GRPC_BASE + os.getpid() % 900
        sysid = swarm.vehicles[0].sysid
        folder = logs / f"vehicle-{sysid}"
        # the log is on disk before the erase: keep a copy as the flight left it
        r = fly("flight_logs.py", "flight", swarm.vehicles[0].mavsdk_url, tmp_path, 150, grpc)
        left = sorted(folder.rglob("*.ulg")) if folder.exists() else []
    assert r.get("done"), r
    # one flight, one log, the size the file had on disk
    assert len(r["entries"]) == 1, r
    downloaded = pathlib.Path(r["downloaded"])
    data = downloaded.read_bytes()
    assert r["entries"][0][2] == len(data), r
    assert r["entries_after_erase"] == "NO_LOGFILES", r
    assert left == [], "erased on disk"

    log = ULog(str(downloaded))
    names = {d.name for d in log.data_list}
    for topic in ("vehicle_local_position", "vehicle_attitude", "vehicle_status",
                  "battery_status", "actuator_outputs", "vehicle_global_position",
                  "vehicle_local_position_setpoint", "vehicle_angular_velocity"):
        assert topic in names, (topic, names)
    assert log.msg_info_dict["sys_name"] == "x4-formation"

    def topic(name):
        return next(d for d in log.data_list if d.name == name).data

    pos = topic("vehicle_local_position")
    top = -float(np.min(pos["z"]))
    assert abs(top - r["max_relative_altitude_m"]) < 0.1, (top, r["max_relative_altitude_m"])
    # 100 Hz of local position over the flight
    span = (pos["timestamp"][-1] - pos["timestamp"][0]) * 1e-6
    assert abs(span - r["flight_s"]) < 1.0, (span, r["flight_s"])
    assert abs(len(pos["timestamp"]) / span - 100.0) < 2.0
    status = topic("vehicle_status")
    # armed (PX4's 2) through the flight, disarmed (1) in the last record
    assert status["arming_state"][0] == 2 and status["arming_state"][-1] == 1, status["arming_state"]
    assert set(status["nav_state"]) >= {17, 18}, set(status["nav_state"])  # take-off, land
    att = topic("vehicle_attitude")
    q = np.stack([att[f"q[{i}]"] for i in range(4)])
    assert np.allclose(np.linalg.norm(q, axis=0), 1.0, atol=1e-4)
    rotors = topic("actuator_outputs")
    assert set(rotors["noutputs"]) == {4}
    assert float(np.max(rotors["output[0]"])) > 100.0  # rad/s while flying
    # the console's messages are in the log, as PX4 logs them
    texts = [m.message for m in log.logged_messages]
    assert "Landing detected" in texts, texts
    bat = topic("battery_status")
    assert 10.0 < float(np.min(bat["voltage_v"])) <= float(np.max(bat["voltage_v"])) < 30.0
    assert float(bat["remaining"][-1]) <= float(bat["remaining"][0])
    print("flight", r["flight_s"], "s; log", len(data), "bytes; download", r["download_s"], "s;",
          "max altitude log", round(top, 3), "telemetry", round(r["max_relative_altitude_m"], 3))
