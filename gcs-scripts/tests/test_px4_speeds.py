"""PX4's automatic-flight speeds, repositions and orbits, as a MAVSDK-Python (`mavsdk-grpc` 4.0.5,
asyncio) user sees them on `x4 sitl`: a take-off to 10 m climbs at MPC_TKO_SPEED, a go-to sent
1 s into the take-off is accepted and flown at MPC_XY_CRUISE, and a 3-waypoint mission at
10 m/s with RTL after it flies, returns, lands and disarms (a speed above MPC_XY_VEL_MAX is
stored with a STATUSTEXT warning, not refused); `do_orbit` of 10 m at 2 m/s flies its circle
in PX4's Orbit mode.

Each flight is `px4_flights.py` run by `flight_runner.fly`: in a process group of its own,
killed with that group (and its mavsdk_server) if it overruns, its result read from a JSON file. Times are
the vehicle's, so the swarm runs at `--speed 4`.
"""

import math
import os
import pathlib
import sys

import pytest

HERE = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(HERE))

from flight_runner import fly  # noqa: E402
from x4sitl import sitl  # noqa: E402

SPEED = 4
# each System's own mavsdk_server gRPC port, away from MAVSDK's default 50051
GRPC_BASE = 51000


def _fly(kind: str, url: str, tmp_path: pathlib.Path, timeout: float) -> dict:
    kinds = ["takeoff-goto", "mission", "orbit", "follow"]
    grpc = GRPC_BASE + (os.getpid() % 300) * len(kinds) + kinds.index(kind)
    return fly("px4_flights.py", kind, url, tmp_path, timeout, grpc)


def test_takeoff_to_10_m_and_a_goto_sent_1_s_later_fly_at_px4s_speeds(tmp_path):
    with sitl(vehicles=1, speed=SPEED) as swarm:
        r = _fly("takeoff-goto", swarm.vehicles[0].mavsdk_url, tmp_path, timeout=120)
    # MPC_TKO_SPEED 1.5 m/s: 10 m within 10 s of the command, spool-up included
    assert r["takeoff_9_5m_s"] < 10.0, r
    assert r["takeoff_9_9m_s"] < 10.0, r
    assert abs(r["climb_rate_m_s"] - 1.5) < 0.1, r
    assert r["mode_after_takeoff"] == "HOLD", r
    assert abs(r["takeoff_altitude_m"] - 10.0) < 0.3, r
    # MAVSDK switches to Hold and sends DO_REPOSITION: accepted in the take-off
    assert r.get("goto_accepted"), r
    assert r["mode_after_goto"] == "HOLD", r
    # MPC_XY_CRUISE 5 m/s over the middle 100 m of the 200 m
    assert r["cruise_samples"] > 20, r
    assert abs(r["cruise_median_m_s"] - 5.0) < 0.25, r
    assert r["cruise_min_m_s"] > 4.5 and r["cruise_max_m_s"] < 5.5, r
    assert r["final_error_m"] < 2.0, r
    assert r["mode_at_end"] == "HOLD", r


def test_a_mission_at_10_m_s_with_rtl_after_returns_lands_and_disarms(tmp_path):
    with sitl(vehicles=1, speed=SPEED) as swarm:
        r = _fly("mission", swarm.vehicles[0].mavsdk_url, tmp_path, timeout=240)
    # with MPC_XY_VEL_MAX at 8 m/s each 10 m/s item is stored and a warning says so
    assert len(r.get("clamp_texts", [])) == 3, r
    assert all("will fly 8 m/s" in t for t in r["clamp_texts"]), r
    # is_mission_finished() once the last waypoint is behind it, RTL flown, disarmed
    assert r.get("finished_at_s") is not None, r
    assert r["mode_when_finished"] == "RETURN_TO_LAUNCH", r
    assert r["progress"][-1] == [3, 3], r
    assert r.get("disarmed_at_s", 0) > r["finished_at_s"], r
    modes = r["modes"]
    assert modes[modes.index("MISSION"):] == ["MISSION", "RETURN_TO_LAUNCH", "HOLD"], r
    # the legs between waypoints at the mission's 10 m/s (under MPC_XY_VEL_MAX 12)
    assert r["leg_samples"] > 20, r
    assert abs(r["leg_median_m_s"] - 10.0) < 0.5, r
    assert r["leg_max_m_s"] < 11.0, r
    # RTL climbed to RTL_RETURN_ALT (60 m) and landed at home
    assert abs(r["top_rel_alt_m"] - 60.0) < 1.5, r
    assert r["landed_from_home_m"] < 1.0, r
    assert abs(r["landed_rel_alt_m"]) < 0.5, r


def test_do_orbit_circles_10_m_at_2_m_s_facing_the_centre_in_orbit_mode(tmp_path):
    with sitl(vehicles=1, speed=SPEED) as swarm:
        r = _fly("orbit", swarm.vehicles[0].mavsdk_url, tmp_path, timeout=120)
    assert r.get("orbit_accepted"), r
    # PX4's Orbit is POSCTL's sub mode: MAVSDK reports its main mode
    assert r["mode_in_orbit"] == "POSCTL", r
    # 35 s of vehicle time at --speed 4 with MAVSDK's position at 20 Hz of wall time
    assert r["samples"] > 120, r
    assert r["radius_rms_error_m"] <= 0.5, r
    assert r["radius_max_error_m"] <= 1.0, r
    assert abs(r["speed_median_m_s"] - 2.0) < 0.2, r
    # 2 m/s on a 10 m circle: 11.5 deg/s, clockwise
    rate = r["swept_deg"] / r["swept_s"]
    assert abs(rate - math.degrees(0.2)) < 1.0, r
    assert r["heading_error_max_deg"] <= 10.0, r
    assert r.get("landed"), r
