"""Link loss and safety, end to end with pymavlink at --speed 5: a vehicle hovering
at 2.5 m refuses a reposition beyond its geofence (COMMAND_ACK DENIED, STATUSTEXT naming
GF_MAX_HOR_DIST), and when its ground station stops heartbeating for COM_DL_LOSS_T (5 s of
simulated time) it flies NAV_DLL_ACT = 2: RTL, HEARTBEAT system_status CRITICAL, and a
STATUSTEXT saying why. The per-value, to-the-tick checks are in autopilot/src/vehicle/
failsafe_tests.rs and geofence_tests.rs."""

import math
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from pymavlink_gcs import Gcs  # noqa: E402
from x4sitl import sitl  # noqa: E402
from pymavlink import mavutil  # noqa: E402

import pytest  # noqa: E402

mav = mavutil.mavlink
SPEED = 5


@pytest.fixture(scope="module")
def swarm():
    with sitl(vehicles=1, speed=SPEED) as s:
        yield s


def test_geofence_refusal_then_ground_station_loss_returns_to_launch(swarm):
    g = Gcs(swarm.vehicles[0].pymavlink_url)
    assert g.recv("HEARTBEAT") is not None
    g.set_param("NAV_DLL_ACT", 2, mav.MAV_PARAM_TYPE_INT32)
    g.set_param("COM_DL_LOSS_T", 5.0, mav.MAV_PARAM_TYPE_REAL32)
    g.set_param("GF_MAX_HOR_DIST", 30.0, mav.MAV_PARAM_TYPE_REAL32)
    g.c.mav.command_long_send(1, 1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)
    nan = math.nan
    g.c.mav.command_long_send(1, 1, mav.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, nan, nan, nan, nan)
    pos = g.recv("GLOBAL_POSITION_INT", timeout=20, cond=lambda m: m.relative_alt > 2400)
    assert pos is not None, g.texts
    # the take-off is over (Hold) once its climb has come to rest, a little after 2.4 m
    hb = g.recv("HEARTBEAT", timeout=5, cond=lambda m: mavutil.mode_string_v10(m) == "LOITER")
    assert hb is not None, g.texts

    # 50 m north: beyond the 30 m fence
    north = pos.lat / 1e7 + 50.0 / 111_320.0
    g.c.mav.command_int_send(1, 1, mav.MAV_FRAME_GLOBAL, mav.MAV_CMD_DO_REPOSITION, 0, 0,
                             -1, 0, 0, nan, int(north * 1e7), pos.lon, pos.alt / 1000.0)
    ack = g.recv("COMMAND_ACK", cond=lambda m: m.command == mav.MAV_CMD_DO_REPOSITION)
    assert ack is not None and ack.result == mav.MAV_RESULT_DENIED, ack
    assert g.text("GF_MAX_HOR_DIST 30 m") is not None, g.texts

    # still heartbeating: still holding
    hb = g.recv("HEARTBEAT", timeout=3)
    assert hb is not None and mavutil.mode_string_v10(hb) == "LOITER", hb

    g.beating = False
    lost = g.text("Ground station link lost", timeout=15)
    assert lost == "Ground station link lost for 5.0 s (COM_DL_LOSS_T): returning to launch", g.texts
    hb = g.recv("HEARTBEAT", timeout=3, cond=lambda m: mavutil.mode_string_v10(m) == "RTL")
    assert hb is not None and hb.system_status == mav.MAV_STATE_CRITICAL, hb

    g.beating = True
    assert g.text("Ground station link regained") is not None, g.texts
