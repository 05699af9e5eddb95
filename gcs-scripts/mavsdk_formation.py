"""Fly the formation's leader vehicle through a 4-waypoint mission with MAVSDK while the
followers keep their slots.

    cargo run --release -- sitl --vehicles 3 &
    gcs-scripts/.venv/bin/python gcs-scripts/mavsdk_formation.py --vehicles 3

The formation leader (system 250, on its own port 14530) is engaged with pymavlink: it arms
and takes off every vehicle and streams the followers their slots relative to where the
leader vehicle (system 1) is measured. MAVSDK then flies system 1 through a square of four
waypoints on its API port (14540) as any user would; the followers are never touched. The
separations are measured from every vehicle's MAVSDK telemetry and printed once a second;
`fly()` returns them so the test can assert on them.
"""

from __future__ import annotations

import argparse
import math
import os
import time

os.environ.setdefault("MAVLINK20", "1")

from mavsdk import ComponentType, Configuration, Mavsdk  # noqa: E402
from mavsdk.plugins.mission import Mission, MissionItem, MissionPlan  # noqa: E402
from mavsdk.plugins.telemetry import FlightMode, LandedState, Telemetry  # noqa: E402
from pymavlink import mavutil  # noqa: E402

from formation_telemetry import (  # noqa: E402
    DISENGAGE, ENGAGE, LEADER_SYSTEM, leader_command, ned, pairs, rms)
from mavsdk_demo import wait_for  # noqa: E402

EARTH = 6378137.0


def _offset(lat: float, lon: float, north: float, east: float):
    """(lat, lon) moved by north/east metres (small offsets)."""
    return (lat + math.degrees(north / EARTH),
            lon + math.degrees(east / (EARTH * math.cos(math.radians(lat)))))


def _positions(telemetry, lat0, lon0):
    out = {}
    for sysid, t in telemetry.items():
        p = t.position()
        out[sysid] = ned(lat0, lon0, p.latitude_deg, p.longitude_deg, p.absolute_altitude_m)
    return out


def fly(vehicles: int = 3, port_offset: int = 0, side: float = 6.0, speed: float = 1.5,
        spacing: float = 3.0, log=print) -> dict:
    """Engages the formation, flies the leader vehicle's mission, returns what it measured:
    every sample's separation errors (m) while the mission flew, and its duration."""
    if vehicles > 10:
        # from system id 10 on every API link pushes to 14549: one port, one Mavsdk for them all
        raise ValueError(f"{vehicles} vehicles: systems 10 and up share 14549, one Mavsdk per vehicle cannot listen")
    leader = mavutil.mavlink_connection(f"udpout:127.0.0.1:{14530 + port_offset}",
                                        source_system=255, source_component=190)
    sdks, telemetry = [], {}
    try:
        for i in range(vehicles):
            sdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
            sdk.add_any_connection(f"udpin://0.0.0.0:{14540 + port_offset + i}")
            system = sdk.first_autopilot(10.0)
            if system is None:
                raise TimeoutError(f"no autopilot on 14540+{port_offset + i}")
            sdks.append(sdk)
            telemetry[i + 1] = Telemetry(system)
        mission = Mission(system_of(sdks[0]))
        for t in telemetry.values():
            wait_for(lambda t=t: t.health_all_ok(), 10.0, "health all OK")
        leader.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        if leader.recv_match(type="HEARTBEAT", blocking=True, timeout=5.0) is None:
            raise TimeoutError("no heartbeat from the formation leader")
        leader_command(leader, ENGAGE)
        ack = leader.recv_match(type="COMMAND_ACK", blocking=True, timeout=3.0)
        if ack is None or ack.result != mavutil.mavlink.MAV_RESULT_ACCEPTED:
            raise RuntimeError(f"the formation leader did not engage: {ack}")
        log("formation engaged: every vehicle takes off, the followers take their slots")
        lead = telemetry[1]
        wait_for(lambda: lead.landed_state() == LandedState.IN_AIR
                 and lead.flight_mode() == FlightMode.HOLD, 30.0, "the leader vehicle's take-off")
        followers = [t for k, t in telemetry.items() if k != 1]
        wait_for(lambda: all(t.flight_mode() == FlightMode.OFFBOARD for t in followers), 30.0,
                 "the followers in OFFBOARD")
        home = lead.position()
        lat0, lon0 = home.latitude_deg, home.longitude_deg
        ids = sorted(telemetry)

        def worst():
            p = _positions(telemetry, lat0, lon0)
            return max(abs(math.dist(p[a], p[b]) - spacing) for a, b in pairs(ids))

        wait_for(lambda: worst() < 0.15, 20.0, "the followers in their slots")
        alt = lead.position().relative_altitude_m
        corners = [(side, 0.0), (side, side), (0.0, side), (0.0, 0.0)]
        items = []
        for north, east in corners:
            lat, lon = _offset(lat0, lon0, north, east)
            items.append(MissionItem(latitude_deg=lat, longitude_deg=lon, relative_altitude_m=alt,
                                     speed_m_s=speed, is_fly_through=False,
                                     acceptance_radius_m=0.5,
                                     camera_action=MissionItem.CameraAction.NONE,
                                     vehicle_action=MissionItem.VehicleAction.NONE))
        mission.upload_mission(MissionPlan(items))
        mission.start_mission()
        log(f"leader vehicle: a {side} m square at {speed} m/s, {len(items)} waypoints")
        errors, samples, t0, last = [], 0, time.monotonic(), 0.0
        while time.monotonic() - t0 < 120.0:
            p = _positions(telemetry, lat0, lon0)
            seps = {k: math.dist(p[k[0]], p[k[1]]) for k in pairs(ids)}
            errors.extend(d - spacing for d in seps.values())
            samples += 1
            if time.monotonic() - last >= 1.0:
                last = time.monotonic()
                log(f"t = {last - t0:5.1f} s  leader at N {p[1][0]:6.2f} E {p[1][1]:6.2f}  "
                    + "  ".join(f"{a}-{b} {d:.2f} m" for (a, b), d in seps.items()))
            if mission.is_mission_finished():
                break
            time.sleep(0.05)
        duration = time.monotonic() - t0
        leader_command(leader, DISENGAGE)
        log(f"mission flown in {duration:.1f} s: separation RMS error {rms(errors):.3f} m, "
            f"max {max(abs(e) for e in errors):.3f} m over {samples} samples")
        return {"errors": errors, "duration_s": duration, "finished": mission.is_mission_finished()}
    finally:
        leader.close()
        for sdk in sdks:
            sdk.destroy()


def system_of(sdk):
    """The autopilot system MAVSDK instance `sdk` found."""
    return sdk.first_autopilot(1.0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vehicles", type=int, default=3)
    ap.add_argument("--port-offset", type=int, default=0)
    ap.add_argument("--side", type=float, default=6.0, help="side of the square, m")
    ap.add_argument("--speed", type=float, default=1.5, help="mission speed, m/s")
    a = ap.parse_args()
    fly(a.vehicles, a.port_offset, a.side, a.speed)


if __name__ == "__main__":
    main()
