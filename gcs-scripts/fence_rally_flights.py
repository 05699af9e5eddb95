"""Rally points, geofences and a QGroundControl .plan with MAVSDK-Python's asyncio API
(`mavsdk-grpc`, imported as `mavsdk_grpc`), written as a PX4 SITL user would write them,
measuring what that user would see.

    x4 sitl --vehicles 1 &
    gcs-scripts/.venv/bin/python gcs-scripts/fence_rally_flights.py rally udpin://127.0.0.1:14540 out.json
    gcs-scripts/.venv/bin/python gcs-scripts/fence_rally_flights.py fence udpin://127.0.0.1:14540 out.json
    gcs-scripts/.venv/bin/python gcs-scripts/fence_rally_flights.py plan udpin://127.0.0.1:14540 out.json

`rally`: two rally points (60 m north and 150 m south of home) uploaded with
`mission_raw.upload_rally_points` and downloaded back; a take-off to 10 m, a go-to 45 m north,
then `return_to_launch()`: where the vehicle lands and disarms (RTL_TYPE 0 picks the closest
of home and the rally points). `fence`: an inclusion square
80 m across round home and an exclusion circle of 8 m, 20 m east, uploaded with
`geofence.upload_geofence` and downloaded back; a `goto_location` 60 m north is refused; an
offboard velocity of 3 m/s east into the circle triggers GF_ACTION 2 (Hold), one of 3 m/s
north out of the square GF_ACTION 3 (RTL); `clear_geofence()` empties it. `plan`:
`gcs-scripts/plans/fence_rally.plan` imported with `mission_raw.import_qgroundcontrol_mission`,
its mission, fence and rally points uploaded and downloaded back, the mission flown to its
RTL, which lands on the closest rally point.

Times are the vehicle's, so `--speed K` changes nothing. The result goes to the JSON file as
soon as each step is measured, so a run that fails halfway still says how far it got.
"""

from __future__ import annotations

import asyncio
import pathlib

from mavsdk_grpc.geofence import Circle, FenceType, GeofenceData, Point, Polygon
from mavsdk_grpc.mission_raw import MissionItem
from mavsdk_grpc.offboard import VelocityNedYaw

from px4_flights import connect, distance, north_east, offset, run, save

HERE = pathlib.Path(__file__).resolve().parent
PLAN = HERE / "plans" / "fence_rally.plan"

# MAV_MISSION_TYPE, MAV_FRAME and MAV_CMD numbers of the items built here
RALLY, GLOBAL_RELATIVE_ALT_INT, NAV_RALLY_POINT = 2, 6, 5100


def rally_point(seq: int, lat: float, lon: float) -> MissionItem:
    """A rally point on the ground (0 m above home)."""
    return MissionItem(seq, GLOBAL_RELATIVE_ALT_INT, NAV_RALLY_POINT, 0, 0, 0.0, 0.0, 0.0, 0.0,
                       round(lat * 1e7), round(lon * 1e7), 0.0, RALLY)


def same_items(a: list, b: list) -> bool:
    """Whether two item lists carry the same frames, commands, positions and parameters."""
    key = lambda i: (i.frame, i.command, i.x, i.y, round(i.z, 3), round(i.param1, 3))  # noqa: E731
    return [key(i) for i in a] == [key(i) for i in b]


async def start(url: str, grpc_port: int) -> tuple:
    """Connected, with home known, and RTL_RETURN_ALT 15 m and RTL_DESCEND_ALT 10 m (the same
    stages as PX4's defaults, less climbing)."""
    drone, w = await connect(url, grpc_port)
    async for home in drone.telemetry.home():
        break
    await drone.param.set_param_float("RTL_RETURN_ALT", 15.0)
    await drone.param.set_param_float("RTL_DESCEND_ALT", 10.0)
    return drone, w, home


async def take_off(drone, w, alt: float):
    await drone.action.set_takeoff_altitude(alt)
    await drone.action.arm()
    await drone.action.takeoff()
    await w.until(f"{alt} m", 30.0, lambda: w.pos.relative_altitude_m >= alt - 0.2)
    await w.until("Hold after the take-off", 10.0, lambda: w.mode == "HOLD")


async def landed(w, r: dict, at: tuple, home):
    """Waits for the disarm after an RTL; how far from `at` and from home it landed, m."""
    await w.until("disarmed after the RTL", 120.0, lambda: w.armed is False)
    p = w.pos
    r["landed_from_rally_0_m"] = distance(p.latitude_deg, p.longitude_deg, *at)
    r["landed_from_home_m"] = distance(p.latitude_deg, p.longitude_deg,
                                       home.latitude_deg, home.longitude_deg)
    r["landed_rel_alt_m"] = p.relative_altitude_m


async def rally(url: str, grpc_port: int, out: str) -> dict:
    r: dict = {}
    drone, w, home = await start(url, grpc_port)
    points = [offset(home.latitude_deg, home.longitude_deg, 60.0, 0.0),
              offset(home.latitude_deg, home.longitude_deg, -150.0, 0.0)]
    items = [rally_point(k, la, lo) for k, (la, lo) in enumerate(points)]
    await drone.mission_raw.upload_rally_points(items)
    r["uploaded"] = True
    back = await drone.mission_raw.download_rallypoints()
    r["downloaded"] = len(back)
    r["download_equal"] = same_items(items, back)
    save(out, r)
    await take_off(drone, w, 10.0)
    lat, lon = offset(home.latitude_deg, home.longitude_deg, 45.0, 0.0)
    await drone.action.goto_location(lat, lon, home.absolute_altitude_m + 10.0, float("nan"))
    await w.until("at the go-to", 40.0,
                  lambda: distance(w.pos.latitude_deg, w.pos.longitude_deg, lat, lon) < 1.0)
    await drone.action.return_to_launch()
    await w.until("RTL", 3.0, lambda: w.mode == "RETURN_TO_LAUNCH")
    r["mode_in_rtl"] = w.mode
    await landed(w, r, points[0], home)
    r["rally_texts"] = [t for t in w.texts if "rally point" in t]
    save(out, r)
    return r


async def fence(url: str, grpc_port: int, out: str) -> dict:
    r: dict = {}
    drone, w, home = await start(url, grpc_port)
    la, lo = home.latitude_deg, home.longitude_deg
    square = [Point(*offset(la, lo, n, e)) for (n, e) in [(-40, -40), (40, -40), (40, 40), (-40, 40)]]
    centre = Point(*offset(la, lo, 0.0, 20.0))
    data = GeofenceData([Polygon(square, FenceType.INCLUSION)],
                        [Circle(centre, 8.0, FenceType.EXCLUSION)])
    await drone.geofence.upload_geofence(data)
    r["uploaded"] = True
    back = await drone.geofence.download_geofence()
    r["downloaded_polygons"] = len(back.polygons)
    r["downloaded_circles"] = len(back.circles)
    err = 0.0
    for p, q in zip(square, back.polygons[0].points if back.polygons else []):
        err = max(err, abs(p.latitude_deg - q.latitude_deg), abs(p.longitude_deg - q.longitude_deg))
    for c in back.circles:
        err = max(err, abs(c.point.latitude_deg - centre.latitude_deg),
                  abs(c.point.longitude_deg - centre.longitude_deg))
    r["download_max_error_deg"] = err
    r["download_radius_m"] = back.circles[0].radius if back.circles else None
    r["download_types"] = [str(back.polygons[0].fence_type) if back.polygons else None,
                           str(back.circles[0].fence_type) if back.circles else None]
    save(out, r)
    await take_off(drone, w, 5.0)
    # a go-to beyond the inclusion square is refused, naming the fence
    lat, lon = offset(la, lo, 60.0, 0.0)
    try:
        await drone.action.goto_location(lat, lon, home.absolute_altitude_m + 5.0, float("nan"))
        r["goto_outside_accepted"] = True
    except Exception as e:  # ActionError: the COMMAND_ACK result
        r["goto_outside_accepted"] = False
        r["goto_outside_error"] = str(e)
    await w.sleep(0.5)
    r["goto_texts"] = [t for t in w.texts if "Reposition denied" in t]
    save(out, r)

    def north_east_of(la1, lo1):
        return north_east(la, lo, la1, lo1)

    async def push(north: float, east: float, what: str, mode: str) -> dict:
        """An offboard velocity until the fence acts: the mode it switched to, and from the
        position log the farthest the vehicle went along the push (it brakes from the push's
        speed past the edge, then flies back to where the breach was)."""
        await drone.offboard.set_velocity_ned(VelocityNedYaw(0.0, 0.0, 0.0, 0.0))
        await drone.offboard.start()
        # the mode before (Hold) must not pass for the fence's Hold
        await w.until("Offboard", 5.0, lambda: w.mode == "OFFBOARD")
        t0 = w.t
        await drone.offboard.set_velocity_ned(VelocityNedYaw(north, east, 0.0, 0.0))
        await w.until(what, 40.0, lambda: w.mode == mode)
        seen = w.mode
        await w.sleep(3.0)
        along = [north_east_of(la1, lo1)[0 if north else 1] for (t, _a, _g, la1, lo1, _aa) in w.log
                 if t >= t0]
        return {"mode": seen, "farthest_m": max(along) if along else None}

    async def settled() -> dict:
        """Where the vehicle comes to rest (ground speed under 0.1 m/s for 1 s)."""
        t_slow, t0 = None, w.t
        while (t_slow is None or w.t - t_slow < 1.0) and w.t - t0 < 20.0:
            v = w.vel
            slow = v is not None and abs(v.north_m_s) < 0.1 and abs(v.east_m_s) < 0.1
            t_slow = (t_slow or w.t) if slow else None
            await asyncio.sleep(0.02)
        n, e = north_east_of(w.pos.latitude_deg, w.pos.longitude_deg)
        return {"mode": w.mode, "north_m": n, "east_m": e}

    # GF_ACTION 2 (PX4's default): into the exclusion circle, Hold where the breach was
    r["hold_breach"] = await push(0.0, 3.0, "Hold on the circle's breach", "HOLD")
    await drone.offboard.stop()
    r["hold_texts"] = [t for t in w.texts if "Geofence breached" in t]
    r["hold_settled"] = await settled()
    save(out, r)
    # back home (allowed: outside the circle, inside the square), then GF_ACTION 3 north
    await drone.action.goto_location(la, lo, home.absolute_altitude_m + 5.0, float("nan"))
    await w.until("back over home", 30.0,
                  lambda: distance(w.pos.latitude_deg, w.pos.longitude_deg, la, lo) < 1.0)
    await drone.param.set_param_int("GF_ACTION", 3)
    r["rtl_breach"] = await push(3.0, 0.0, "RTL on the square's breach", "RETURN_TO_LAUNCH")
    r["breach_texts"] = [t for t in w.texts if "Geofence breached" in t]
    save(out, r)
    await w.until("disarmed after the RTL", 120.0, lambda: w.armed is False)
    p = w.pos
    r["landed_from_home_m"] = distance(p.latitude_deg, p.longitude_deg, la, lo)
    await drone.geofence.clear_geofence()
    back = await drone.geofence.download_geofence()
    r["after_clear"] = len(back.polygons) + len(back.circles)
    save(out, r)
    return r


async def plan(url: str, grpc_port: int, out: str) -> dict:
    r: dict = {}
    drone, w, home = await start(url, grpc_port)
    data = await drone.mission_raw.import_qgroundcontrol_mission(str(PLAN))
    r["imported"] = [len(data.mission_items), len(data.geofence_items), len(data.rally_items)]
    await drone.mission_raw.upload_geofence(data.geofence_items)
    await drone.mission_raw.upload_rally_points(data.rally_items)
    await drone.mission_raw.upload_mission(data.mission_items)
    r["uploaded"] = True
    r["download_equal"] = [
        same_items(data.mission_items, await drone.mission_raw.download_mission()),
        same_items(data.geofence_items, await drone.mission_raw.download_geofence()),
        same_items(data.rally_items, await drone.mission_raw.download_rallypoints()),
    ]
    save(out, r)
    await drone.action.arm()
    await drone.mission_raw.start_mission()
    reached = []

    async def progress():
        async for p in drone.mission_raw.mission_progress():
            reached.append([p.current, p.total])

    task = asyncio.ensure_future(progress())
    await w.until("RTL after the last waypoint", 180.0, lambda: w.mode == "RETURN_TO_LAUNCH")
    r["rtl_at_item"] = reached[-1] if reached else None
    rally0 = data.rally_items[0]
    await landed(w, r, (rally0.x * 1e-7, rally0.y * 1e-7), home)
    task.cancel()
    r["progress"] = reached[-1] if reached else None
    r["home"] = [home.latitude_deg, home.longitude_deg]
    r["texts"] = w.texts
    save(out, r)
    return r


if __name__ == "__main__":
    run({"rally": rally, "fence": fence, "plan": plan})
