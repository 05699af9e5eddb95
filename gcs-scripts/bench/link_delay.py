#!/usr/bin/env python3
"""Link delay of an offboard setpoint: from its send on a vehicle's GCS port (the formation
leader's path) to the vehicle step that applies it, measured against `x4 sitl`.

The probe stands where the formation leader stands: it sends SET_POSITION_TARGET_LOCAL_NED
to vehicle 1's GCS port (18570) while the vehicle hovers in OFFBOARD, each setpoint 1 cm
beside the last (position only, so the vehicle applies it as sent, with nothing carried
along), and asks for POSITION_TARGET_LOCAL_NED every 1 ms. The first report carrying a new
setpoint gives the vehicle time of the step that applied it (1 ms steps, time_boot_ms).
The vehicle time at the send is the wall time at the send mapped onto vehicle time through
the lower envelope of (arrival wall time − time_boot_ms) over every report: x4 sitl paces
vehicle time to wall time, and the fastest report of thousands arrived within a fraction
of a millisecond. So each figure is the true delay plus that fastest downlink, and up to
1 ms of report spacing.

    cargo build --release -p x4-cli
    gcs-scripts/.venv/bin/python gcs-scripts/bench/link_delay.py [--vehicles 3] [--count 300]
"""

import argparse
import math
import pathlib
import statistics
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from pymavlink import mavutil  # noqa: E402
from x4sitl import sitl  # noqa: E402

POSITION_ONLY = 0b110111111000  # x, y, z used; velocity, acceleration, yaw, yaw rate ignored


def _interval(m, msg_id, us):
    m.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, 0,
                            msg_id, us, 0, 0, 0, 0, 0)


def _setpoint(m, x, y, z):
    m.mav.set_position_target_local_ned_send(0, 1, 1, mavutil.mavlink.MAV_FRAME_LOCAL_NED,
                                             POSITION_ONLY, x, y, z, 0, 0, 0, 0, 0, 0, 0, 0)


def measure(vehicles: int = 3, count: int = 300, period: float = 0.05, log=print) -> dict:
    with sitl(vehicles=vehicles, speed=1.0) as swarm:
        m = mavutil.mavlink_connection(swarm.vehicles[0].pymavlink_url, source_system=250,
                                       source_component=191)
        m.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_ONBOARD_CONTROLLER,
                             mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        m.wait_heartbeat(timeout=10)
        m.arducopter_arm()
        m.motors_armed_wait()
        nan = float("nan")
        m.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_NAV_TAKEOFF, 0,
                                0, 0, 0, nan, nan, nan, nan)
        _interval(m, 32, 20_000)
        while True:
            p = m.recv_match(type="LOCAL_POSITION_NED", blocking=True, timeout=5)
            if p is not None and p.z < -2.3:
                break
        x, y, z = p.x, p.y, p.z
        for _ in range(10):
            _setpoint(m, x, y, z)
            time.sleep(0.02)
        m.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_DO_SET_MODE, 0, 1, 6, 0, 0, 0, 0, 0)
        _interval(m, 85, 1_000)  # POSITION_TARGET_LOCAL_NED every 1 ms
        for _ in range(50):  # keep the stream alive while OFFBOARD is entered
            _setpoint(m, x, y, z)
            time.sleep(0.02)
        sends, reports = [], []  # (wall, x) and (wall, boot_ms, x)
        next_send = time.monotonic()
        k = 0
        end = next_send + count * period + 0.5
        while time.monotonic() < end:
            now = time.monotonic()
            if k < count and now >= next_send:
                xk = x + 0.01 * (k % 2 + 1)
                _setpoint(m, xk, y, z)
                sends.append((time.monotonic(), xk))
                k += 1
                next_send += period
            r = m.recv_match(type="POSITION_TARGET_LOCAL_NED", blocking=True, timeout=0.002)
            if r is not None:
                reports.append((time.monotonic(), r.time_boot_ms, r.x))
        m.close()
    if not reports:
        raise RuntimeError("no POSITION_TARGET_LOCAL_NED: the vehicle is not in OFFBOARD")
    offset = min(w - b * 1e-3 for w, b, _ in reports)
    spacing = statistics.median(b2 - b1 for (_, b1, _), (_, b2, _) in zip(reports, reports[1:]))
    delays = []
    for i, (w, xk) in enumerate(sends):
        later = [r for r in reports if r[0] >= w]
        # the first report of a step after the send that shows the new setpoint
        hit = next((r for r in later if abs(r[2] - xk) < 1e-4), None)
        nxt = sends[i + 1][0] if i + 1 < len(sends) else math.inf
        if hit is not None and hit[0] < nxt + 0.02:
            delays.append(hit[1] * 1e-3 - (w - offset))
    delays.sort()
    ms = [d * 1e3 for d in delays]
    out = {
        "setpoints": len(sends), "applied": len(ms),
        "median_ms": statistics.median(ms), "p90_ms": ms[int(0.9 * (len(ms) - 1))],
        "max_ms": ms[-1], "min_ms": ms[0], "report_spacing_ms": spacing,
    }
    log(f"{vehicles} vehicles: {out['applied']}/{out['setpoints']} setpoints seen applied; "
        f"send -> applying step: median {out['median_ms']:.2f} ms, 90 % {out['p90_ms']:.2f} ms, "
        f"max {out['max_ms']:.2f} ms, min {out['min_ms']:.2f} ms "
        f"(reports every {spacing:.0f} ms of vehicle time)")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vehicles", type=int, default=3)
    ap.add_argument("--count", type=int, default=300)
    a = ap.parse_args()
    measure(a.vehicles, a.count)


if __name__ == "__main__":
    main()
