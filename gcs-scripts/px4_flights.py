"""Everyday PX4 flights with MAVSDK-Python's asyncio API (`mavsdk-grpc`, imported as
`mavsdk_grpc`: the same API as the older `mavsdk` Python package), written as a PX4 SITL
user would write them, measuring what that user would see.

    x4 sitl --vehicles 1 &
    gcs-scripts/.venv/bin/python gcs-scripts/px4_flights.py takeoff-goto udpin://127.0.0.1:14540 out.json
    gcs-scripts/.venv/bin/python gcs-scripts/px4_flights.py mission udpin://127.0.0.1:14540 out.json
    gcs-scripts/.venv/bin/python gcs-scripts/px4_flights.py orbit udpin://127.0.0.1:14540 out.json
    gcs-scripts/.venv/bin/python gcs-scripts/px4_flights.py follow udpin://127.0.0.1:14540 out.json

`takeoff-goto`: `set_takeoff_altitude(10)`, `takeoff()`: when 10 m is reached and the climb
rate; then `land()`, and after the disarm a new `takeoff()` with a `goto_location` 200 m north
and 20 m above home 1 s later: whether it was accepted, the ground speed in cruise and where
the vehicle ends. `mission`: a mission of 3 waypoints at
25 m flown at 10 m/s with `set_return_to_launch_after_mission(True)`; first uploaded with
MPC_XY_VEL_MAX at 8 m/s to see the clamp's warning, then flown at the default limit; measures
the speeds flown, the modes seen, the landing and the disarm. `orbit`: take-off to 10 m, then
`do_orbit` of 10 m at 2 m/s round a centre 10 m east, front to the centre: the mode, the
radius error, the speed and the heading over 40 s of circling, then `land()`. `follow`:
take-off to 10 m, `follow_me.set_config` (8 m, 10 m up, 90 deg: on the target's right),
`start()`, then a target walking north at 1 m/s for 45 s sent with `set_target_location`
at 5 Hz: the mode, the parameters the vehicle holds, and after 20 s of settling the distance
and the angle round the target, the height and the speed; then `stop()` and `land()`.

Times are the vehicle's own (HIGHRES_IMU's timestamp), so `--speed K` changes nothing. The
result goes to the JSON file as soon as each step is measured, so a run that fails halfway
still says how far it got.
"""

from __future__ import annotations

import asyncio
import json
import math
import sys
import time

from mavsdk_grpc import System
from mavsdk_grpc.action import OrbitYawBehavior
from mavsdk_grpc.follow_me import Config as FollowConfig
from mavsdk_grpc.follow_me import FollowMeError, TargetLocation
from mavsdk_grpc.mission import MissionItem, MissionPlan

A = 6378137.0
E2 = 6.69437999014e-3


def offset(lat: float, lon: float, north: float, east: float):
    """(lat, lon) moved `north`, `east` metres on the WGS-84 ellipsoid's tangent plane."""
    phi = math.radians(lat)
    s = 1.0 - E2 * math.sin(phi) ** 2
    rn = A / math.sqrt(s)
    rm = A * (1.0 - E2) / s ** 1.5
    return (lat + math.degrees(north / rm), lon + math.degrees(east / (rn * math.cos(phi))))


def north_east(lat1, lon1, lat2, lon2):
    """The second nearby point from the first, (north, east) m on the tangent plane."""
    phi = math.radians(lat1)
    s = 1.0 - E2 * math.sin(phi) ** 2
    rn = A / math.sqrt(s)
    rm = A * (1.0 - E2) / s ** 1.5
    return (math.radians(lat2 - lat1) * rm, math.radians(lon2 - lon1) * rn * math.cos(phi))


def distance(lat1, lon1, lat2, lon2) -> float:
    """Horizontal distance between two nearby points, m."""
    return math.hypot(*north_east(lat1, lon1, lat2, lon2))


class Watch:
    """The latest telemetry, kept by background tasks: vehicle time, position, velocity,
    mode, armed, and every STATUSTEXT."""

    def __init__(self, drone: System):
        self.drone = drone
        self.t = None  # vehicle time, s
        self.pos = None
        self.vel = None
        self.mode = None
        self.armed = None
        self.heading = None  # deg
        self.texts: list = []
        self.tasks = []
        self.log: list = []  # (t, rel alt, ground speed, lat, lon, abs alt)

    async def start(self):
        d = self.drone

        async def imu():
            async for m in d.telemetry.imu():
                self.t = m.timestamp_us * 1e-6

        async def pos():
            async for p in d.telemetry.position():
                self.pos = p
                if self.t is not None and self.vel is not None:
                    self.log.append((self.t, p.relative_altitude_m,
                                     math.hypot(self.vel.north_m_s, self.vel.east_m_s),
                                     p.latitude_deg, p.longitude_deg, p.absolute_altitude_m))

        async def vel():
            async for v in d.telemetry.velocity_ned():
                self.vel = v

        async def mode():
            async for m in d.telemetry.flight_mode():
                self.mode = m.name

        async def armed():
            async for a in d.telemetry.armed():
                self.armed = a

        async def heading():
            async for h in d.telemetry.heading():
                self.heading = h.heading_deg

        async def texts():
            async for s in d.telemetry.status_text():
                self.texts.append(s.text)

        await d.telemetry.set_rate_imu(50.0)
        await d.telemetry.set_rate_position(20.0)
        await d.telemetry.set_rate_velocity_ned(20.0)
        for f in (imu, pos, vel, mode, armed, heading, texts):
            self.tasks.append(asyncio.ensure_future(f()))

    async def until(self, what: str, timeout_s: float, cond):
        """Waits (vehicle time) until `cond()`; raises naming `what`."""
        t0 = self.t
        while not cond():
            if self.t is not None and t0 is not None and self.t - t0 > timeout_s:
                raise TimeoutError(f"{what}: not within {timeout_s} s")
            await asyncio.sleep(0.02)

    async def sleep(self, secs: float):
        """Sleeps `secs` of vehicle time."""
        t0 = self.t
        while self.t - t0 < secs:
            await asyncio.sleep(0.01)


async def connect(url: str, grpc_port: int) -> tuple:
    drone = System(port=grpc_port)
    await drone.connect(system_address=url)
    async for s in drone.core.connection_state():
        if s.is_connected:
            break
    async for h in drone.telemetry.health():
        if h.is_global_position_ok and h.is_home_position_ok:
            break
    w = Watch(drone)
    await w.start()
    while w.t is None or w.pos is None or w.mode is None:
        await asyncio.sleep(0.05)
    return drone, w


def save(out: str, r: dict):
    with open(out, "w") as f:
        json.dump(r, f, indent=1)


async def takeoff_goto(url: str, grpc_port: int, out: str) -> dict:
    r: dict = {}
    drone, w = await connect(url, grpc_port)
    async for home in drone.telemetry.home():
        break
    # a take-off on its own: how long to 10 m
    await drone.action.set_takeoff_altitude(10.0)
    await drone.action.arm()
    await drone.action.takeoff()
    t0 = w.t
    await w.until("9.5 m", 30.0, lambda: w.pos.relative_altitude_m >= 9.5)
    r["takeoff_9_5m_s"] = w.t - t0
    await w.until("9.9 m", 30.0, lambda: w.pos.relative_altitude_m >= 9.9)
    r["takeoff_9_9m_s"] = w.t - t0
    climb = [(t, a) for (t, a, *_r) in w.log if t >= t0]
    # climb rate over the middle of the climb, 3 to 7 m
    mid = [(t, a) for (t, a) in climb if 3.0 <= a <= 7.0]
    r["climb_rate_m_s"] = (mid[-1][1] - mid[0][1]) / (mid[-1][0] - mid[0][0]) if len(mid) > 2 else None
    await w.until("Hold after the take-off", 10.0, lambda: w.mode == "HOLD")
    r["mode_after_takeoff"] = w.mode
    await w.sleep(1.0)
    r["takeoff_altitude_m"] = w.pos.relative_altitude_m
    save(out, r)
    await drone.action.land()
    await w.until("disarmed after landing", 60.0, lambda: w.armed is False)
    await w.sleep(1.0)
    # the go-to sent 1 s after a take-off
    await drone.action.arm()
    await drone.action.takeoff()
    await w.sleep(1.0)
    lat, lon = offset(home.latitude_deg, home.longitude_deg, 200.0, 0.0)
    target_amsl = home.absolute_altitude_m + 20.0
    t0 = w.t
    try:
        await drone.action.goto_location(lat, lon, target_amsl, float("nan"))
        r["goto_accepted"] = True
    except Exception as e:  # the ActionError names the result
        r["goto_accepted"] = False
        r["goto_error"] = str(e)
        save(out, r)
        return r
    # the heartbeat after the ACK shows the mode (at 1 Hz)
    try:
        await w.until("Hold after the go-to", 2.0, lambda: w.mode == "HOLD")
    except TimeoutError:
        pass
    r["mode_after_goto"] = w.mode
    save(out, r)

    def error():
        p = w.pos
        return math.hypot(distance(p.latitude_deg, p.longitude_deg, lat, lon),
                          p.absolute_altitude_m - target_amsl)

    await w.until("the go-to target", 120.0, lambda: error() < 2.0)
    r["goto_took_s"] = w.t - t0
    # settled: stopped, then the worst error over the next 3 s
    await w.until("at rest at the target", 30.0,
                  lambda: math.hypot(w.vel.north_m_s, w.vel.east_m_s) < 0.1)
    worst = 0.0
    t1 = w.t
    while w.t - t1 < 3.0:
        worst = max(worst, error())
        await asyncio.sleep(0.05)
    r["final_error_m"] = worst
    # cruise: from 50 to 150 m along the way
    start = (home.latitude_deg, home.longitude_deg)
    cruise = [g for (t, _, g, la, lo, _) in w.log
              if t >= t0 and 50.0 < distance(start[0], start[1], la, lo) < 150.0]
    cruise.sort()
    r["cruise_samples"] = len(cruise)
    r["cruise_median_m_s"] = cruise[len(cruise) // 2] if cruise else None
    r["cruise_min_m_s"] = cruise[0] if cruise else None
    r["cruise_max_m_s"] = cruise[-1] if cruise else None
    r["mode_at_end"] = w.mode
    r["texts"] = w.texts
    save(out, r)
    return r


def waypoint(lat, lon, alt, speed):
    return MissionItem(lat, lon, alt, speed, False, float("nan"), float("nan"),
                       MissionItem.CameraAction.NONE, float("nan"), float("nan"), 1.0,
                       float("nan"), float("nan"), MissionItem.VehicleAction.NONE)


async def mission(url: str, grpc_port: int, out: str) -> dict:
    r: dict = {}
    drone, w = await connect(url, grpc_port)
    async for home in drone.telemetry.home():
        break
    h = (home.latitude_deg, home.longitude_deg)
    corners = [(60.0, 0.0), (60.0, 60.0), (0.0, 60.0)]
    plan = MissionPlan([waypoint(*offset(*h, n, e), 25.0, 10.0) for n, e in corners])
    await drone.mission.set_return_to_launch_after_mission(True)
    # above the limit: stored, flown at the limit, said so
    await drone.param.set_param_float("MPC_XY_VEL_MAX", 8.0)
    n = len(w.texts)
    await drone.mission.upload_mission(plan)
    await w.sleep(0.5)
    r["clamp_texts"] = [t for t in w.texts[n:] if "MPC_XY_VEL_MAX" in t]
    await drone.param.set_param_float("MPC_XY_VEL_MAX", 12.0)
    await drone.mission.upload_mission(plan)
    save(out, r)
    await drone.action.arm()
    t0 = w.t
    await drone.mission.start_mission()
    modes = []

    async def modes_seen():
        while True:
            if not modes or modes[-1] != w.mode:
                modes.append(w.mode)
            await asyncio.sleep(0.02)

    seen = asyncio.ensure_future(modes_seen())
    progress = []

    async def progress_seen():
        async for m in drone.mission.mission_progress():
            progress.append((m.current, m.total))

    progressing = asyncio.ensure_future(progress_seen())
    # as MAVSDK's examples wait: poll is_mission_finished()
    t_end = w.t + 300.0
    while not await drone.mission.is_mission_finished():
        if w.t > t_end:
            raise TimeoutError("mission not finished within 300 s")
        await asyncio.sleep(0.1)
    r["finished_at_s"] = w.t - t0
    r["mode_when_finished"] = w.mode
    save(out, r)
    await w.until("disarmed", 300.0, lambda: w.armed is False)
    r["disarmed_at_s"] = w.t - t0
    # Hold after the disarm, as PX4 (the heartbeat shows it within a second)
    try:
        await w.until("Hold after landing", 3.0, lambda: w.mode == "HOLD")
    except TimeoutError:
        pass
    await asyncio.sleep(0.1)
    seen.cancel()
    progressing.cancel()
    r["progress"] = progress
    r["modes"] = modes
    p = w.pos
    r["landed_from_home_m"] = distance(h[0], h[1], p.latitude_deg, p.longitude_deg)
    r["landed_rel_alt_m"] = p.relative_altitude_m
    r["top_rel_alt_m"] = max(a for (_, a, *_rest) in w.log)
    # the legs between the waypoints: farther than 15 m from every corner and from home, at
    # the mission's altitude
    pts = [(0.0, 0.0)] + corners
    legs = []
    for (t, a, g, la, lo, _) in w.log:
        if abs(a - 25.0) > 1.0 or t - t0 > r["finished_at_s"]:
            continue
        far = all(distance(*offset(*h, n, e), la, lo) > 15.0 for n, e in pts)
        if far:
            legs.append(g)
    legs.sort()
    r["leg_samples"] = len(legs)
    r["leg_median_m_s"] = legs[len(legs) // 2] if legs else None
    r["leg_max_m_s"] = legs[-1] if legs else None
    r["texts"] = w.texts
    save(out, r)
    return r


def bearing(lat1, lon1, lat2, lon2) -> float:
    """Bearing from the first point to the second (nearby), deg from north."""
    north, east = north_east(lat1, lon1, lat2, lon2)
    return math.degrees(math.atan2(east, north))


async def hovering_at_10_m(url: str, grpc_port: int) -> tuple:
    """Connects, takes off to 10 m and waits for Hold after the take-off."""
    drone, w = await connect(url, grpc_port)
    await drone.action.set_takeoff_altitude(10.0)
    await drone.action.arm()
    await drone.action.takeoff()
    await w.until("10 m", 30.0, lambda: w.pos.relative_altitude_m >= 9.9)
    await w.until("Hold after the take-off", 10.0, lambda: w.mode == "HOLD")
    return drone, w


async def land_and_report(drone: System, w: Watch, r: dict, out: str):
    """Lands, waits for the disarm, and saves the result with every STATUSTEXT seen."""
    await drone.action.land()
    await w.until("disarmed after landing", 90.0, lambda: w.armed is False)
    r["landed"] = True
    r["texts"] = w.texts
    save(out, r)


async def orbit(url: str, grpc_port: int, out: str) -> dict:
    r: dict = {}
    drone, w = await hovering_at_10_m(url, grpc_port)
    p = w.pos
    # the centre 10 m east: the vehicle starts on the circle's west point
    clat, clon = offset(p.latitude_deg, p.longitude_deg, 0.0, 10.0)
    await drone.action.do_orbit(10.0, 2.0, OrbitYawBehavior.HOLD_FRONT_TO_CIRCLE_CENTER,
                                clat, clon, p.absolute_altitude_m)
    r["orbit_accepted"] = True
    try:
        await w.until("Orbit (PX4's POSCTL.ORBIT)", 3.0, lambda: w.mode == "POSCTL")
    except TimeoutError:
        pass
    r["mode_in_orbit"] = w.mode
    save(out, r)
    t0 = w.t
    headings = []

    async def heading_seen():
        while True:
            q = w.pos
            if w.heading is not None and w.t - t0 > 5.0:
                to_centre = bearing(q.latitude_deg, q.longitude_deg, clat, clon)
                headings.append((w.heading - to_centre + 180.0) % 360.0 - 180.0)
            await asyncio.sleep(0.1)

    seen = asyncio.ensure_future(heading_seen())
    await w.sleep(40.0)
    seen.cancel()
    track = [(t, distance(clat, clon, la, lo), g, la, lo) for (t, _a, g, la, lo, _aa) in w.log
             if t >= t0 + 5.0]
    errors = [d - 10.0 for (_, d, *_rest) in track]
    r["samples"] = len(track)
    r["radius_rms_error_m"] = math.sqrt(sum(e * e for e in errors) / len(errors)) if errors else None
    r["radius_max_error_m"] = max(abs(e) for e in errors) if errors else None
    speeds = sorted(g for (_, _, g, *_rest) in track)
    r["speed_median_m_s"] = speeds[len(speeds) // 2] if speeds else None
    # the angle swept round the centre, clockwise positive (seen from above)
    swept = 0.0
    for (_, _, _, la0, lo0), (_, _, _, la1, lo1) in zip(track, track[1:]):
        b0 = bearing(clat, clon, la0, lo0)
        b1 = bearing(clat, clon, la1, lo1)
        swept += (b1 - b0 + 180.0) % 360.0 - 180.0
    r["swept_deg"] = swept
    r["swept_s"] = track[-1][0] - track[0][0] if track else None
    r["heading_error_max_deg"] = max(abs(h) for h in headings) if headings else None
    r["mode_at_end"] = w.mode
    save(out, r)
    await land_and_report(drone, w, r, out)
    return r


async def follow(url: str, grpc_port: int, out: str) -> dict:
    r: dict = {}
    drone, w = await hovering_at_10_m(url, grpc_port)
    await drone.follow_me.set_config(FollowConfig(
        follow_height_m=10.0, follow_distance_m=8.0, responsiveness=0.1,
        altitude_mode=FollowConfig.FollowAltitudeMode.CONSTANT, max_tangential_vel_m_s=5.0,
        follow_angle_deg=90.0))
    r["params"] = {n: await drone.param.get_param_float(n)
                   for n in ("FLW_TGT_DST", "FLW_TGT_HT", "FLW_TGT_FA", "FLW_TGT_MAX_VEL",
                             "FLW_TGT_RS")}
    r["params"]["FLW_TGT_ALT_M"] = await drone.param.get_param_int("FLW_TGT_ALT_M")
    save(out, r)
    p = w.pos
    home_alt = p.absolute_altitude_m - p.relative_altitude_m
    # the walker starts 10 m west and 5 m south of the vehicle, on the ground at home's height
    lat0, lon0 = offset(p.latitude_deg, p.longitude_deg, -5.0, -10.0)
    speed = 1.0

    def walker(t: float):
        return offset(lat0, lon0, speed * t, 0.0)

    await drone.follow_me.start()
    r["started"] = True
    t0 = w.t
    try:
        await w.until("FollowMe mode", 5.0, lambda: w.mode == "FOLLOW_ME")
    except TimeoutError:
        pass
    r["mode_in_follow"] = w.mode
    save(out, r)
    samples = []  # (t since start, distance, angle from the target's right, rel alt, speed)
    log_from = len(w.log)
    while w.t - t0 < 45.0:
        lat, lon = walker(w.t - t0)
        try:
            await drone.follow_me.set_target_location(
                TargetLocation(lat, lon, home_alt, speed, 0.0, 0.0))
        except FollowMeError as e:
            # NOT_ACTIVE until MAVSDK has seen a heartbeat in the mode
            r.setdefault("target_errors", []).append(str(e))
        await w.sleep(0.2)
    track = []  # once a second: (t since start, north, east of the target, rel alt)
    for (t, alt, g, la, lo, _aa) in w.log[log_from:]:
        tla, tlo = walker(t - t0)
        n, e = north_east(tla, tlo, la, lo)
        if not track or t - t0 >= track[-1][0] + 1.0:
            track.append((round(t - t0, 2), round(n, 2), round(e, 2), round(alt, 2)))
        if t - t0 < 25.0 or t - t0 > 45.0:
            continue
        # to the right of a target walking north is east of it: 90 deg from north
        angle = math.degrees(math.atan2(e, n)) - 90.0
        samples.append((t - t0, math.hypot(n, e), angle, alt, g))
    r["track"] = track
    r["samples"] = len(samples)
    if samples:
        errors = [d - 8.0 for (_, d, *_r) in samples]
        r["distance_mean_m"] = sum(d for (_, d, *_r) in samples) / len(samples)
        r["distance_max_error_m"] = max(abs(x) for x in errors)
        r["distance_rms_error_m"] = math.sqrt(sum(x * x for x in errors) / len(errors))
        r["angle_max_error_deg"] = max(abs(a) for (_, _, a, *_r) in samples)
        r["rel_alt_min_m"] = min(a for (_, _, _, a, _g) in samples)
        r["rel_alt_max_m"] = max(a for (_, _, _, a, _g) in samples)
        speeds = sorted(g for (*_r, g) in samples)
        r["speed_median_m_s"] = speeds[len(speeds) // 2]
    r["mode_at_end"] = w.mode
    save(out, r)
    await drone.follow_me.stop()
    try:
        await w.until("Hold after stop()", 5.0, lambda: w.mode == "HOLD")
    except TimeoutError:
        pass
    r["mode_after_stop"] = w.mode
    save(out, r)
    await land_and_report(drone, w, r, out)
    return r


async def main(flights: dict, kind: str, url: str, out: str, grpc_port: int):
    started = time.monotonic()
    r = await flights[kind](url, grpc_port, out)
    r["wall_s"] = time.monotonic() - started
    save(out, r)


def run(flights: dict):
    """Flies `flights[argv[1]]` on `argv[2]`, its result to `argv[3]`, its mavsdk_server on
    gRPC port `argv[4]` (MAVSDK's 50051 if missing), then leaves at once."""
    kind, url, out = sys.argv[1:4]
    port = int(sys.argv[4]) if len(sys.argv) > 4 else 50051
    asyncio.run(main(flights, kind, url, out, port))
    # mavsdk_server and the gRPC channel can keep the interpreter alive: leave at once
    sys.stdout.flush()
    import os
    os._exit(0)


if __name__ == "__main__":
    run({"takeoff-goto": takeoff_goto, "mission": mission, "orbit": orbit, "follow": follow})
