"""A low-battery return, as a MAVSDK-Python (`mavsdk-grpc`, asyncio) user of PX4 SITL
scripts it: speed the battery up (SIM_BAT_DRAIN), choose the failsafe (COM_LOW_BAT_ACT 3:
return at the critical level, land at the emergency one), take off to 10 m and hover while
`telemetry.battery()` counts down; record the charge at which each warning and mode change
came, then let the vehicle come home.

    x4 sitl --vehicles 1 &
    gcs-scripts/.venv/bin/python gcs-scripts/px4_battery.py low-battery udpin://127.0.0.1:14540 out.json

Times are the vehicle's own, so `--speed K` changes nothing.
"""

from __future__ import annotations

import asyncio
import os
import sys
import time

from px4_flights import connect, save


async def low_battery_return(url: str, grpc_port: int, out: str) -> dict:
    r: dict = {"battery": []}
    drone, w = await connect(url, grpc_port)
    battery = {}

    async def watch_battery():
        async for b in drone.telemetry.battery():
            battery["pct"] = b.remaining_percent
            battery["v"] = b.voltage_v
            if w.t is not None:
                r["battery"].append((w.t, b.remaining_percent, b.voltage_v, w.mode))

    task = asyncio.ensure_future(watch_battery())
    await drone.telemetry.set_rate_battery(10.0)
    # the pack empties in 120 s at hover, to the end (no floor)
    await drone.param.set_param_float("SIM_BAT_DRAIN", 120.0)
    await drone.param.set_param_float("SIM_BAT_MIN_PCT", 0.0)
    await drone.param.set_param_int("COM_LOW_BAT_ACT", 3)
    r["thresholds"] = {n: await drone.param.get_param_float(n)
                       for n in ("BAT_LOW_THR", "BAT_CRIT_THR", "BAT_EMERGEN_THR")}
    await w.until("a battery reading", 5.0, lambda: "pct" in battery)
    r["start_pct"] = battery["pct"]
    r["start_v"] = battery["v"]
    save(out, r)
    await drone.action.set_takeoff_altitude(10.0)
    await drone.action.arm()
    await drone.action.takeoff()
    await w.until("10 m", 30.0, lambda: w.pos.relative_altitude_m > 9.5)
    await w.until("RTL", 150.0, lambda: w.mode == "RETURN_TO_LAUNCH")
    r["rtl_pct"] = battery["pct"]
    r["rtl_alt_m"] = w.pos.relative_altitude_m
    save(out, r)
    await w.until("landing or disarm", 150.0, lambda: w.mode == "LAND" or not w.armed)
    r["end_mode"] = w.mode
    r["end_pct"] = battery["pct"]
    await w.until("disarm", 150.0, lambda: not w.armed)
    r["disarmed"] = True
    r["texts"] = w.texts
    task.cancel()
    save(out, r)
    return r


async def main(url: str, out: str, grpc_port: int):
    started = time.monotonic()
    r = await low_battery_return(url, grpc_port, out)
    r["wall_s"] = time.monotonic() - started
    save(out, r)


if __name__ == "__main__":
    # the one flight this script has, named as flight_runner runs scripts: KIND URL OUT [PORT]
    kind, url, out = sys.argv[1:4]
    if kind != "low-battery":
        sys.exit(f"unknown flight {kind!r}: low-battery")
    port = int(sys.argv[4]) if len(sys.argv) > 4 else 50051
    asyncio.run(main(url, out, port))
    # mavsdk_server and the gRPC channel can keep the interpreter alive: leave at once
    sys.stdout.flush()
    os._exit(0)
