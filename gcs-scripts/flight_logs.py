"""Flight logs with MAVSDK-Python's asyncio API (`mavsdk-grpc`, imported as `mavsdk_grpc`),
as a PX4 SITL user fetches them from `x4 sitl`:

    x4 sitl --vehicles 1 --log-dir /tmp/x4-logs &
    gcs-scripts/.venv/bin/python gcs-scripts/flight_logs.py flight udpin://0.0.0.0:14540 out.json

Arms, takes off to 5 m, holds 3 s, lands and waits for the disarm (which closes the log);
then lists the logs (`log_files.get_entries`), downloads the newest next to `out.json`
(`download_log_file`), erases them all (`erase_all_log_files`) and lists again. The highest
relative altitude the telemetry showed, the entries and each step's result go to the JSON.
"""

from __future__ import annotations

import pathlib
import time

from mavsdk_grpc.log_files import LogFilesError
from px4_flights import connect, run, save


async def flight(url: str, grpc_port: int, out: str) -> dict:
    r: dict = {}
    drone, w = await connect(url, grpc_port)
    await drone.action.set_takeoff_altitude(5.0)
    await drone.action.arm()
    t0 = w.t
    await drone.action.takeoff()
    await w.until("4.9 m", 30.0, lambda: w.pos.relative_altitude_m >= 4.9)
    await w.sleep(3.0)
    await drone.action.land()
    await w.until("disarmed after landing", 60.0, lambda: w.armed is False)
    r["flight_s"] = w.t - t0
    r["max_relative_altitude_m"] = max(a for (t, a, *_r) in w.log if t >= t0)
    save(out, r)

    entries = await drone.log_files.get_entries()
    r["entries"] = [[e.id, e.date, e.size_bytes] for e in entries]
    save(out, r)
    newest = entries[-1]
    path = pathlib.Path(out).parent / "downloaded.ulg"
    started = time.monotonic()
    async for p in drone.log_files.download_log_file(newest, str(path)):
        r["progress"] = p.progress
    r["download_s"] = round(time.monotonic() - started, 3)
    r["downloaded"] = str(path)
    save(out, r)

    await drone.log_files.erase_all_log_files()
    try:
        after = await drone.log_files.get_entries()
        r["entries_after_erase"] = [[e.id, e.date, e.size_bytes] for e in after]
    except LogFilesError as e:
        r["entries_after_erase"] = e._result.result.name
    r["done"] = True
    return r


if __name__ == "__main__":
    run({"flight": flight})
