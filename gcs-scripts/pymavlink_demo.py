"""Fly every vehicle of `x4 sitl` with pymavlink: arm, take off, a short mission, land.

    cargo run --release -- sitl &
    gcs-scripts/.venv/bin/python gcs-scripts/pymavlink_demo.py --vehicles 3

Each vehicle is reached on its own GCS port (PX4's 18570+i) with `udpout:`: pymavlink's
`udpin:` socket on 14550 hears every vehicle but answers only the one it heard last, so a
script that commands several vehicles talks to each one directly.
"""

from __future__ import annotations

import argparse
import math
import os
import threading
import time

os.environ.setdefault("MAVLINK20", "1")
from pymavlink import mavutil  # noqa: E402

mav = mavutil.mavlink


def connect(port: int, host: str = "127.0.0.1"):
    """A connection to the vehicle whose GCS link is bound on `port`, once it answers."""
    c = mavutil.mavlink_connection(f"udpout:{host}:{port}", source_system=255, source_component=0)
    c.mav.heartbeat_send(mav.MAV_TYPE_GCS, mav.MAV_AUTOPILOT_INVALID, 0, 0, 0)
    hb = c.wait_heartbeat(timeout=10)
    if hb is None:
        raise TimeoutError(f"no heartbeat on {port}")
    c.target_system, c.target_component = hb.get_srcSystem(), 1
    return c


def command(c, cmd, *params, timeout=3.0):
    """COMMAND_LONG and its ACK result (raises on refusal, printing the vehicle's reason)."""
    p = list(params) + [0.0] * (7 - len(params))
    c.mav.command_long_send(c.target_system, 1, cmd, 0, *p)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        m = c.recv_match(type=["COMMAND_ACK", "STATUSTEXT"], blocking=True, timeout=0.5)
        if m is None:
            continue
        if m.get_type() == "STATUSTEXT":
            print(f"  [{c.target_system}] {m.text}")
        elif m.command == cmd:
            if m.result != mav.MAV_RESULT_ACCEPTED:
                raise RuntimeError(f"command {cmd} refused with result {m.result}")
            return m.result
    raise TimeoutError(f"no ACK for command {cmd}")


def relative_altitude(c) -> float:
    m = c.recv_match(type="GLOBAL_POSITION_INT", blocking=True, timeout=2)
    return m.relative_alt / 1000.0 if m else math.nan


def upload_square(c, side_m: float = 4.0, alt: float = 3.0):
    """Uploads a square of waypoints around the vehicle (MISSION_ITEM_INT, relative altitude)."""
    g = c.recv_match(type="GLOBAL_POSITION_INT", blocking=True, timeout=3)
    lat, lon = g.lat * 1e-7, g.lon * 1e-7
    dlat = side_m / 111_195.0
    dlon = side_m / (111_195.0 * math.cos(math.radians(lat)))
    corners = [(lat + dlat, lon), (lat + dlat, lon + dlon), (lat, lon + dlon), (lat, lon)]
    c.mav.mission_count_send(c.target_system, 1, len(corners), mav.MAV_MISSION_TYPE_MISSION)
    while True:
        m = c.recv_match(type=["MISSION_REQUEST_INT", "MISSION_ACK"], blocking=True, timeout=3)
        if m is None:
            raise TimeoutError("mission upload stalled")
        if m.get_type() == "MISSION_ACK":
            if m.type != mav.MAV_MISSION_ACCEPTED:
                raise RuntimeError(f"mission refused: {m.type}")
            return len(corners)
        la, lo = corners[m.seq]
        c.mav.mission_item_int_send(c.target_system, 1, m.seq, mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                                    mav.MAV_CMD_NAV_WAYPOINT, int(m.seq == 0), 1, 0, 0.5, 0, math.nan,
                                    int(la * 1e7), int(lo * 1e7), alt, mav.MAV_MISSION_TYPE_MISSION)


def fly(port: int):
    c = connect(port)
    sysid = c.target_system
    print(f"vehicle {sysid}: mode {c.flightmode}")
    n = upload_square(c)
    command(c, mav.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    command(c, mav.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, math.nan, math.nan, math.nan, math.nan)
    while c.recv_match(type="EXTENDED_SYS_STATE", blocking=True, timeout=2).landed_state != mav.MAV_LANDED_STATE_IN_AIR:
        pass
    print(f"vehicle {sysid}: airborne at {relative_altitude(c):.2f} m, flying {n} waypoints")
    c.set_mode("MISSION")
    while True:
        m = c.recv_match(type=["MISSION_CURRENT", "MISSION_ITEM_REACHED"], blocking=True, timeout=60)
        if m is None:
            raise TimeoutError("mission did not finish")
        if m.get_type() == "MISSION_ITEM_REACHED":
            print(f"vehicle {sysid}: reached item {m.seq}")
        elif m.mission_state == mav.MISSION_STATE_COMPLETE:
            break
    command(c, mav.MAV_CMD_NAV_LAND, 0, 0, 0, math.nan, math.nan, math.nan, math.nan)
    while c.motors_armed() or c.recv_match(type="HEARTBEAT", blocking=True, timeout=2) is None:
        c.recv_match(type="HEARTBEAT", blocking=True, timeout=2)
    print(f"vehicle {sysid}: landed and disarmed")
    c.close()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--vehicles", type=int, default=3)
    ap.add_argument("--port-offset", type=int, default=0, help="the --port-offset x4 sitl was started with")
    a = ap.parse_args()
    threads = [threading.Thread(target=fly, args=(18570 + a.port_offset + i,)) for i in range(a.vehicles)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


if __name__ == "__main__":
    main()
