"""Sensor failures as a MAVSDK-Python (`mavsdk-grpc` 4.0.5, asyncio) user injects them on
`x4 sitl`: GPS switched off at 20 m in Hold is noticed from the data after COM_POS_FS_DELAY
(1 s) — `telemetry.health()` stops calling the positions ok, a STATUSTEXT says why — and the
vehicle descends without a position (reported as LAND, as PX4 reports Descend), touches down
softly and disarms; GPS back on the ground, the health is back.

The flight is `sensor_flights.py` run by `flight_runner.fly`: in a process group of its own,
killed with that group (and its mavsdk_server) if it overruns, its result read from a JSON
file. Times are the vehicle's; the swarm runs at `--speed 2`. The link streams on the
vehicle's clock, and MAVSDK's `health()` is refreshed by each HEARTBEAT (1 Hz, and at once on
a mode change) from the last SYS_STATUS (5 Hz on the API link).
"""

import os
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(HERE))

from flight_runner import fly  # noqa: E402
from x4sitl import sitl  # noqa: E402

SPEED = 2
# MAVSDK's health() lags by at most one HEARTBEAT period plus one SYS_STATUS period (1 s and
# 0.2 s of vehicle time) and the link's latency
LAG = 1.0 + 0.2 + 0.1 * SPEED
# the script reads the vehicle's time from HIGHRES_IMU at 50 Hz: each reading is up to a
# sample old, so an interval it measures is known to within one sample period
IMU = 1.0 / 50.0
# each System's own mavsdk_server gRPC port, away from MAVSDK's default and the other tests'
GRPC_BASE = 53000


def test_gps_off_at_20_m_is_noticed_reported_and_ends_in_a_soft_landing(tmp_path):
    grpc = GRPC_BASE + os.getpid() % 500
    with sitl(vehicles=1, speed=SPEED) as swarm:
        r = fly("sensor_flights.py", "gps-off", swarm.vehicles[0].mavsdk_url, tmp_path, 180, grpc)
    assert abs(r["altitude_before_m"] - 20.0) < 0.3, r
    assert r["health_before"] == {"global": True, "local": True}, r
    assert r.get("inject_accepted"), r
    # COM_POS_FS_DELAY 1 s without a fix, then at most one HEARTBEAT period until MAVSDK
    # shows it; the mode change comes with a HEARTBEAT of its own
    assert 1.0 - IMU <= r["global_false_after_s"] <= 1.0 + LAG, r
    assert 1.0 - IMU <= r["local_false_after_s"] <= 1.0 + LAG, r
    assert r["mode_after_loss"] == "LAND", r
    assert 1.0 - IMU <= r["land_after_s"] <= 1.0 + 0.1 * SPEED, r
    texts = r["texts"]
    assert "No valid local position estimate" in texts, texts
    assert "Failsafe activated: Autopilot disengaged, switching to Descend" in texts, texts
    # 20 m at MPC_Z_VEL_MAX_DN 1 m/s down to MPC_LAND_ALT1, MPC_LAND_SPEED 0.7 m/s near
    # the ground, then COM_DISARM_LAND 2 s
    assert 15.0 < r["disarmed_after_s"] < 40.0, r
    assert r["last_metre_samples"] > 10, r
    assert r["touchdown_sink_max_m_s"] <= 1.0, r
    assert abs(r["lowest_rel_alt_m"]) < 0.3, r
    assert any(t.startswith("Disarmed") for t in texts), texts
    assert r["local_position_ok_in_descent"] is False, r
    assert r["health_back_after_s"] <= LAG, r
