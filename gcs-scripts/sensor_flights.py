"""Sensor failures injected as a PX4 SITL user injects them, with MAVSDK-Python's asyncio API
(`mavsdk-grpc`, imported as `mavsdk_grpc`), measuring what that user sees.

    x4 sitl --vehicles 1 &
    gcs-scripts/.venv/bin/python gcs-scripts/sensor_flights.py gps-off udpin://127.0.0.1:14540 out.json

`gps-off`: SYS_FAILURE_EN 1, take-off to 20 m, Hold, then
`failure.inject(SENSOR_GPS, OFF, 0)`: when `telemetry.health()` says the global and local
positions are no longer ok, the mode the vehicle switches to, every STATUSTEXT, the sink rate
over the last metre above the ground, the touchdown and the disarm; then
`failure.inject(SENSOR_GPS, OK, 0)` on the ground and when the health is back.

Times are the vehicle's own (HIGHRES_IMU's timestamp), so `--speed K` changes nothing. The
result goes to the JSON file as soon as each step is measured.
"""

from __future__ import annotations

import asyncio
import math

from mavsdk_grpc.failure import FailureType, FailureUnit

from px4_flights import connect, run, save


async def gps_off(url: str, grpc_port: int, out: str) -> dict:
    r: dict = {}
    drone, w = await connect(url, grpc_port)
    health = {"global": None, "local": None}

    async def watch_health():
        async for h in drone.telemetry.health():
            health["global"] = h.is_global_position_ok
            health["local"] = h.is_local_position_ok

    w.tasks.append(asyncio.ensure_future(watch_health()))
    await drone.param.set_param_int("SYS_FAILURE_EN", 1)
    await drone.action.set_takeoff_altitude(20.0)
    await drone.action.arm()
    await drone.action.takeoff()
    await w.until("20 m", 60.0, lambda: w.pos.relative_altitude_m >= 19.8)
    await w.until("Hold after the take-off", 10.0, lambda: w.mode == "HOLD")
    await w.sleep(2.0)
    r["altitude_before_m"] = w.pos.relative_altitude_m
    r["health_before"] = dict(health)
    lat0, lon0 = w.pos.latitude_deg, w.pos.longitude_deg
    save(out, r)

    # the vehicle's time just before the command leaves (HIGHRES_IMU's, a sample behind)
    t0 = w.t
    await drone.failure.inject(FailureUnit.SENSOR_GPS, FailureType.OFF, 0)
    r["inject_accepted"] = True
    save(out, r)
    # each seen at its first poll (20 ms): the health going false and the mode turning
    seen = {}
    while len(seen) < 3:
        if w.t - t0 > 8.0:
            raise TimeoutError(f"after the loss only {sorted(seen)} within 8 s")
        for key, now in (("global_false_after_s", health["global"] is False),
                         ("local_false_after_s", health["local"] is False),
                         ("land_after_s", w.mode == "LAND")):
            if now and key not in seen:
                seen[key] = w.t - t0
        await asyncio.sleep(0.02)
    r.update(seen)
    r["mode_after_loss"] = w.mode
    save(out, r)

    # down to the ground: the sink rate over the last metre, sampled at 50 Hz
    last_metre = []
    lowest = math.inf
    while w.armed:
        if w.t - t0 > 120.0:
            raise TimeoutError("not disarmed within 120 s of the loss")
        a = w.pos.relative_altitude_m
        lowest = min(lowest, a)
        if a < 1.0:
            last_metre.append(w.vel.down_m_s)
        await asyncio.sleep(0.02)
    r["local_position_ok_in_descent"] = health["local"]
    r["disarmed_after_s"] = w.t - t0
    r["touchdown_sink_max_m_s"] = max(last_metre) if last_metre else None
    r["last_metre_samples"] = len(last_metre)
    r["lowest_rel_alt_m"] = lowest
    r["held_position_moved_m"] = math.hypot(w.pos.latitude_deg - lat0, w.pos.longitude_deg - lon0)
    r["mode_after_disarm"] = w.mode
    save(out, r)

    t1 = w.t
    await drone.failure.inject(FailureUnit.SENSOR_GPS, FailureType.OK, 0)
    await w.until("health back", 5.0, lambda: health["global"] is True and health["local"] is True)
    r["health_back_after_s"] = w.t - t1
    r["texts"] = w.texts
    save(out, r)
    return r


if __name__ == "__main__":
    run({"gps-off": gps_off})
