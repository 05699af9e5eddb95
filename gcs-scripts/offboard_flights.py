"""Every PX4 offboard setpoint MAVSDK-Python's asyncio API (`mavsdk-grpc`, imported as
`mavsdk_grpc`) sends, flown in one flight and measured as its user would see it:

    x4 sitl --vehicles 1 &
    gcs-scripts/.venv/bin/python gcs-scripts/offboard_flights.py offboard udpin://127.0.0.1:14540 out.json

Take-off to 10 m, then in Offboard, one after the other: `set_attitude` (a 10° roll each way
on the thrust that carries the weight at that tilt, MPC_THR_HOVER / cos 10°), then level;
`set_attitude_rate` (30°/s of yaw); `set_position_ned` (a point 5 m away); `set_velocity_ned`
(2 m/s north); `set_velocity_body` (1.5 m/s forward while facing east); `set_acceleration_ned`
(0.5 m/s² north); `set_position_velocity_ned` (a 1 m/s line streamed at 20 Hz);
`set_position_velocity_acceleration_ned` (a 5 m circle at 1 m/s, streamed likewise);
`set_position_global` (a point 5 m north of home at 10 m above it); and a `set_attitude` with
a thrust of 1.5, refused until the stream counts as lost (COM_OF_LOSS_T) and the vehicle
holds. Then `land()`.

Times are the vehicle's own (the telemetry's timestamps), so `--speed K` changes nothing.
The result goes to the JSON file after each step, so a run that fails halfway still says
how far it got.
"""

from __future__ import annotations

import asyncio
import math
import sys
import time

from mavsdk_grpc.offboard import (AccelerationNed, Attitude, AttitudeRate, OffboardError,
                                  PositionGlobalYaw, PositionNedYaw, VelocityBodyYawspeed,
                                  VelocityNedYaw)

from px4_flights import connect, north_east, offset, save


class Local:
    """The latest local position, velocity and attitude, with vehicle time."""

    def __init__(self, drone):
        self.drone = drone
        self.pv = None  # (t, north, east, down, vn, ve, vd)
        self.att = None  # (t, roll, pitch, yaw) deg
        self.tasks = []

    async def start(self):
        d = self.drone

        async def pv():
            async for m in d.telemetry.position_velocity_ned():
                self.pv = (self.t, m.position.north_m, m.position.east_m, m.position.down_m,
                           m.velocity.north_m_s, m.velocity.east_m_s, m.velocity.down_m_s)

        async def att():
            async for a in d.telemetry.attitude_euler():
                self.att = (a.timestamp_us * 1e-6, a.roll_deg, a.pitch_deg, a.yaw_deg)

        await d.telemetry.set_rate_position_velocity_ned(50.0)
        await d.telemetry.set_rate_attitude_euler(100.0)
        for f in (pv, att):
            self.tasks.append(asyncio.ensure_future(f()))
        while self.pv is None or self.att is None:
            await asyncio.sleep(0.05)

    @property
    def t(self):
        return self.att[0] if self.att else None


async def sample(loc: Local, secs: float, each=None) -> list:
    """`loc`'s samples over `secs` of vehicle time (one per attitude update); `each(t)` is
    awaited at every new sample with the time since the start."""
    t0 = loc.t
    out, last = [], None
    while loc.t - t0 < secs:
        if loc.att is not last:
            last = loc.att
            out.append((loc.t - t0, loc.att, loc.pv))
            if each is not None:
                await each(loc.t - t0)
        await asyncio.sleep(0.005)
    return out


def unwrap_rate(samples, idx) -> float:
    """Mean rate of an angle (deg) over `samples`, deg/s."""
    turned = 0.0
    for (_, a0, _), (_, a1, _) in zip(samples, samples[1:]):
        turned += (a1[idx] - a0[idx] + 180.0) % 360.0 - 180.0
    return turned / (samples[-1][0] - samples[0][0])


def velocity_error(samples, target) -> float:
    """Largest distance of the NED velocity from `target` after the first 3 s, m/s."""
    return max(math.dist(p[4:7], target) for (t, _, p) in samples if t > 3.0)


def slope(samples, idx) -> float:
    """Least-squares slope of the local state's column `idx` against time."""
    ts = [s[0] for s in samples]
    ys = [s[2][idx] for s in samples]
    tm, ym = sum(ts) / len(ts), sum(ys) / len(ys)
    return sum((t - tm) * (y - ym) for t, y in zip(ts, ys)) / sum((t - tm) ** 2 for t in ts)


async def offboard(url: str, grpc_port: int, out: str) -> dict:
    r: dict = {}
    drone, w = await connect(url, grpc_port)
    loc = Local(drone)
    await loc.start()
    hover = await drone.param.get_param_float("MPC_THR_HOVER")
    r["mpc_thr_hover"] = hover
    await drone.action.set_takeoff_altitude(10.0)
    await drone.action.arm()
    await drone.action.takeoff()
    await w.until("take-off to 10 m", 30.0, lambda: w.mode == "HOLD" and w.pos.relative_altitude_m > 9.8)
    await w.sleep(1.0)
    save(out, r)

    # set_attitude: +10° then -10° of roll on the thrust that holds the height at 10° of tilt
    heading = loc.att[3]
    tilt_thrust = hover / math.cos(math.radians(10.0))
    await drone.offboard.set_attitude(Attitude(0.0, 0.0, heading, hover))
    await drone.offboard.start()
    # start() returns on the COMMAND_ACK; the mode reaches the telemetry stream with the
    # next HEARTBEAT, a moment later
    await w.until("Offboard", 3.0, lambda: w.mode == "OFFBOARD")
    r["offboard_started"] = w.mode
    z0 = loc.pv[3]
    errors = []
    for roll in (10.0, -10.0):
        await drone.offboard.set_attitude(Attitude(roll, 0.0, heading, tilt_thrust))
        s = await sample(loc, 2.5)
        held = [x for x in s if x[0] > 1.5]
        errors += [abs(a[1] - roll) for (_, a, _) in held]
        r[f"roll_{roll:+.0f}_mean_deg"] = sum(a[1] for (_, a, _) in held) / len(held)
    r["roll_samples"] = len(errors)
    r["roll_max_error_deg"] = max(errors)
    r["roll_height_change_m"] = -(loc.pv[3] - z0)
    await drone.offboard.set_attitude(Attitude(0.0, 0.0, heading, hover))
    await sample(loc, 1.5)
    save(out, r)

    # set_attitude_rate: 30 deg/s of yaw, level, on the hover thrust
    await drone.offboard.set_attitude_rate(AttitudeRate(0.0, 0.0, 30.0, hover))
    s = await sample(loc, 4.0)
    r["yaw_rate_deg_s"] = unwrap_rate([x for x in s if x[0] > 2.0], 3)
    r["yaw_rate_max_tilt_deg"] = max(max(abs(a[1]), abs(a[2])) for (_, a, _) in s)
    save(out, r)

    # set_position_ned: 5 m north-east of here, facing north
    _, n, e, d, *_ = loc.pv
    target = (n + 3.0, e + 4.0, d)
    await drone.offboard.set_position_ned(PositionNedYaw(*target, 0.0))
    await sample(loc, 10.0)
    _, n, e, d, *_ = loc.pv
    r["position_ned_error_m"] = math.dist((n, e, d), target)
    r["position_ned_heading_deg"] = loc.att[3]
    save(out, r)

    # set_velocity_ned: 2 m/s north
    await drone.offboard.set_velocity_ned(VelocityNedYaw(2.0, 0.0, 0.0, 0.0))
    r["velocity_ned_max_error_m_s"] = velocity_error(await sample(loc, 5.0), (2.0, 0.0, 0.0))
    save(out, r)

    # set_velocity_body: turn to face east, then 1.5 m/s forward (east)
    await drone.offboard.set_velocity_ned(VelocityNedYaw(0.0, 0.0, 0.0, 90.0))
    await sample(loc, 4.0)
    await drone.offboard.set_velocity_body(VelocityBodyYawspeed(1.5, 0.0, 0.0, 0.0))
    r["velocity_body_max_error_m_s"] = velocity_error(await sample(loc, 5.0), (0.0, 1.5, 0.0))
    save(out, r)

    # set_acceleration_ned: 0.5 m/s² north from rest
    await drone.offboard.set_velocity_ned(VelocityNedYaw(0.0, 0.0, 0.0, 90.0))
    await sample(loc, 3.0)
    await drone.offboard.set_acceleration_ned(AccelerationNed(0.5, 0.0, 0.0))
    s = await sample(loc, 3.0)
    r["acceleration_north_m_s2"] = slope([x for x in s if x[0] > 1.0], 4)
    await drone.offboard.set_velocity_ned(VelocityNedYaw(0.0, 0.0, 0.0, 90.0))
    await sample(loc, 4.0)
    save(out, r)

    # set_position_velocity_ned: a line north at 1 m/s, streamed at 20 Hz of vehicle time
    _, n0, e0, d0, *_ = loc.pv
    sent = {"t": -1.0}

    async def line(t):
        if t - sent["t"] >= 0.05:
            sent["t"] = t
            await drone.offboard.set_position_velocity_ned(
                PositionNedYaw(n0 + 1.0 * t, e0, d0, 0.0), VelocityNedYaw(1.0, 0.0, 0.0, 0.0))

    s = await sample(loc, 8.0, line)
    off = [math.dist(p[1:4], (n0 + 1.0 * t, e0, d0)) for (t, _, p) in s if t > 3.0]
    r["line_rms_error_m"] = math.sqrt(sum(x * x for x in off) / len(off))
    save(out, r)

    # set_position_velocity_acceleration_ned: a 5 m circle at 1 m/s round a centre 5 m east
    await drone.offboard.set_position_ned(PositionNedYaw(n0 + 8.0, e0, d0, 0.0))
    await sample(loc, 4.0)
    _, cn, ce, cd, *_ = loc.pv
    ce += 5.0
    rad, om = 5.0, 1.0 / 5.0
    sent["t"] = -1.0

    def on_circle(t):
        a = math.pi + om * t
        return ((cn + rad * math.cos(a), ce + rad * math.sin(a), cd),
                (-rad * om * math.sin(a), rad * om * math.cos(a), 0.0),
                (-rad * om * om * math.cos(a), -rad * om * om * math.sin(a), 0.0))

    async def circle(t):
        if t - sent["t"] >= 0.05:
            sent["t"] = t
            p, v, a = on_circle(t)
            await drone.offboard.set_position_velocity_acceleration_ned(
                PositionNedYaw(*p, 0.0), VelocityNedYaw(*v, 0.0), AccelerationNed(*a))

    s = await sample(loc, 12.0, circle)
    off = [math.dist(p[1:4], on_circle(t)[0]) for (t, _, p) in s if t > 3.0]
    r["circle_rms_error_m"] = math.sqrt(sum(x * x for x in off) / len(off))
    save(out, r)

    # set_position_global: 5 m north of home, 10 m above it
    home = await anext(drone.telemetry.home())
    lat, lon = offset(home.latitude_deg, home.longitude_deg, 5.0, 0.0)
    await drone.offboard.set_position_global(
        PositionGlobalYaw(lat, lon, 10.0, 0.0, PositionGlobalYaw.AltitudeType.REL_HOME))
    await w.sleep(12.0)
    p = w.pos
    north, east = north_east(lat, lon, p.latitude_deg, p.longitude_deg)
    r["position_global_error_m"] = math.hypot(north, east, p.relative_altitude_m - 10.0)
    save(out, r)

    # a thrust of 1.5: refused (STATUSTEXT), so the stream counts as lost after COM_OF_LOSS_T
    w.texts.clear()
    await drone.offboard.set_attitude(Attitude(0.0, 0.0, 0.0, 1.5))
    t0 = w.t
    await w.until("hold after the refused stream", 5.0, lambda: w.mode == "HOLD")
    r["refused_to_hold_s"] = w.t - t0
    r["refused_texts"] = list(w.texts)
    save(out, r)
    try:
        await drone.offboard.stop()
    except OffboardError:
        pass

    await drone.action.land()
    await w.until("disarmed after landing", 60.0, lambda: w.armed is False)
    r["landed"] = True
    save(out, r)
    return r


async def main(kind: str, url: str, out: str, grpc_port: int):
    started = time.monotonic()
    r = await {"offboard": offboard}[kind](url, grpc_port, out)
    r["wall_s"] = time.monotonic() - started
    save(out, r)


if __name__ == "__main__":
    kind, url, out = sys.argv[1:4]
    port = int(sys.argv[4]) if len(sys.argv) > 4 else 50051
    asyncio.run(main(kind, url, out, port))
    # mavsdk_server and the gRPC channel can keep the interpreter alive: leave at once
    sys.stdout.flush()
    import os
    os._exit(0)
