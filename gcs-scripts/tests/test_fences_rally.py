"""Rally points, geofences and a QGroundControl .plan as a MAVSDK-Python (`mavsdk-grpc` 4.0.5,
asyncio) user sees them on `x4 sitl`: rally points upload and download equal and RTL lands on
the closest one; an inclusion polygon and an exclusion circle upload and download equal, a
go-to outside the polygon is refused naming it, and velocity pushes across them trigger
GF_ACTION (Hold, then RTL); `gcs-scripts/plans/fence_rally.plan` imported with
`import_qgroundcontrol_mission` uploads its mission, fence and rally points and flies to
completion, its RTL landing on the closest rally point.

Each flight is `fence_rally_flights.py` in a process group of its own, killed with that group
(and its mavsdk_server) if it overruns, its result read from a JSON file. Times are the
vehicle's, so the swarm runs at `--speed 4`.
"""

import json
import os
import pathlib
import signal
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(HERE))

from x4sitl import sitl  # noqa: E402
from pymavlink import mavutil  # noqa: E402

mav = mavutil.mavlink

SPEED = 4
KINDS = ["rally", "fence", "plan"]
# each System's own mavsdk_server gRPC port, away from MAVSDK's default and the speed tests'
GRPC_BASE = 52000


def flight(kind: str, tmp_path: pathlib.Path, timeout: float, then=None) -> dict:
    """Runs one flight of fence_rally_flights.py against a fresh one-vehicle swarm; `then`
    gets the swarm and the result afterwards, while the swarm still runs."""
    out = tmp_path / f"{kind}.json"
    log = tmp_path / f"{kind}.log"
    grpc = GRPC_BASE + (os.getpid() % 300) * 3 + KINDS.index(kind)
    with sitl(vehicles=1, speed=SPEED) as swarm, open(log, "w") as f:
        script = [sys.executable, str(HERE / "fence_rally_flights.py"), kind,
                  swarm.vehicles[0].mavsdk_url, str(out), str(grpc)]
        p = subprocess.Popen(script, stdout=f, stderr=subprocess.STDOUT, start_new_session=True)
        try:
            p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            pass
        # the group holds the script and its mavsdk_server, which may outlive it
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        p.wait(timeout=10)
        r = json.loads(out.read_text()) if out.exists() else {}
        if then is not None:
            then(swarm, r)
    print(kind, json.dumps(r, indent=1))
    print(log.read_text()[-3000:])
    return r


def clear_rally_points(swarm, r: dict):
    """MISSION_CLEAR_ALL of the rally points with pymavlink (MAVSDK-Python has no call for
    it, and refuses an empty upload): acknowledged, and the list is empty after."""
    c = mavutil.mavlink_connection(swarm.vehicles[0].pymavlink_url, source_system=255)
    try:
        c.mav.heartbeat_send(mav.MAV_TYPE_GCS, mav.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        c.wait_heartbeat(timeout=5)
        c.mav.mission_clear_all_send(1, 1, mav.MAV_MISSION_TYPE_RALLY)
        ack = c.recv_match(type="MISSION_ACK", blocking=True, timeout=3)
        r["clear_ack"] = None if ack is None else [ack.mission_type, ack.type]
        c.mav.mission_request_list_send(1, 1, mav.MAV_MISSION_TYPE_RALLY)
        count = c.recv_match(type="MISSION_COUNT", blocking=True, timeout=3)
        r["after_clear"] = None if count is None else [count.mission_type, count.count]
    finally:
        c.close()


def test_rally_points_upload_download_and_rtl_lands_on_the_closest(tmp_path):
    r = flight("rally", tmp_path, timeout=180, then=clear_rally_points)
    # mission_raw.upload_rally_points: stored and downloaded as sent
    assert r.get("uploaded") and r["downloaded"] == 2 and r["download_equal"], r
    assert r["mode_in_rtl"] == "RETURN_TO_LAUNCH", r
    # 45 m north: the rally point 60 m north (15 m away) is closer than home; landed on it
    assert r["landed_from_rally_0_m"] < 1.0, r
    assert abs(r["landed_rel_alt_m"]) < 0.5, r
    assert any("returning to rally point 0" in t for t in r["rally_texts"]), r
    rally = mav.MAV_MISSION_TYPE_RALLY
    assert r["clear_ack"] == [rally, mav.MAV_MISSION_ACCEPTED] and r["after_clear"] == [rally, 0], r


def test_polygon_and_circle_fences_refuse_targets_and_breaches_fly_gf_action(tmp_path):
    r = flight("fence", tmp_path, timeout=240)
    assert r.get("uploaded"), r
    assert (r["downloaded_polygons"], r["downloaded_circles"]) == (1, 1), r
    # MISSION_ITEM_INT keeps 1e-7 degrees: a centimetre
    assert r["download_max_error_deg"] < 2e-7, r
    assert abs(r["download_radius_m"] - 8.0) < 1e-6, r
    assert r["download_types"] == ["INCLUSION", "EXCLUSION"], r
    # the go-to 60 m north, beyond the square's 40 m: refused, the reason names the polygon
    assert r["goto_outside_accepted"] is False, r
    assert "DENIED" in r["goto_outside_error"], r
    assert any("outside the geofence inclusion polygon (items 0-3)" in t for t in r["goto_texts"]), r
    # 3 m/s east into the circle (edge 12 m east): Hold where the breach was, after braking
    # from 3 m/s past it (1.5 m at MPC_ACC_HOR 3 m/s², the position loop's overshoot on top)
    hold = r["hold_breach"]
    assert hold["mode"] == "HOLD", r
    assert 12.0 < hold["farthest_m"] < 15.0, r
    assert any("inside the geofence exclusion circle (item 4): holding position" in t
               for t in r["hold_texts"]), r
    rest = r["hold_settled"]
    assert rest["mode"] == "HOLD" and 11.8 < rest["east_m"] < 12.6 and abs(rest["north_m"]) < 0.5, r
    # GF_ACTION 3: 3 m/s north out of the square (edge 40 m north): RTL from the edge (the
    # climb holds the breach point after the same braking), landed at home
    rtl = r["rtl_breach"]
    assert rtl["mode"] == "RETURN_TO_LAUNCH", r
    assert 40.0 < rtl["farthest_m"] < 43.0, r
    assert any("outside the geofence inclusion polygon (items 0-3): returning to launch" in t
               for t in r["breach_texts"]), r
    assert r["landed_from_home_m"] < 1.0, r
    assert r["after_clear"] == 0, r


def test_a_qgroundcontrol_plan_uploads_its_mission_fence_and_rally_points_and_flies(tmp_path):
    r = flight("plan", tmp_path, timeout=300)
    # take-off, 3 waypoints, RTL; a square and a circle; two rally points
    assert r["imported"] == [5, 5, 2], r
    assert r.get("uploaded") and r["download_equal"] == [True, True, True], r
    # every waypoint flown; the mission's last item, NAV_RETURN_TO_LAUNCH (index 4), hands over
    # to RTL, which lands and disarms
    assert r["rtl_at_item"] == [4, 5] and r["progress"] == [4, 5], r
    # the last waypoint is 40 m east of home: the rally point 22 m from it is closer
    assert r["landed_from_rally_0_m"] < 1.0, r
