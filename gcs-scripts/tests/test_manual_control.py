"""Manual flight end to end, as a joystick flies PX4: MAVSDK-Python's (`mavsdk-grpc` 4.0.5,
asyncio) `set_manual_control_input` and `start_position_control()` / `start_altitude_control()`
on `x4 sitl` (the flight is `manual_flights.py sticks` in a process group of its own), and
PX4's rules with pymavlink: Position mode refused for now without sticks, arming in it refused
with the throttle above the centre, a throttle up takes off, down lands and disarms, sticks
out of range are named. The per-rule, to-the-tick checks are in autopilot's unit tests
(vehicle/manual/, dispatch/manual_tests.rs)."""

import os
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(HERE))

from flight_runner import fly  # noqa: E402
from pymavlink_gcs import Gcs  # noqa: E402
from x4sitl import sitl  # noqa: E402
from pymavlink import mavutil  # noqa: E402

mav = mavutil.mavlink
# MAVSDK's flight at twice real time; the sticks stream at 50 Hz of wall time, 25 Hz of the
# vehicle's, well inside COM_RC_LOSS_T (0.5 s)
SPEED = 2
GRPC_BASE = 52000


def test_position_and_altitude_mode_on_mavsdk_sticks_and_the_rc_loss_failsafe(tmp_path):
    grpc = GRPC_BASE + (os.getpid() % 300) * 3
    with sitl(vehicles=1, speed=SPEED) as swarm:
        r = fly("manual_flights.py", "sticks", swarm.vehicles[0].mavsdk_url, tmp_path, 240, grpc)
    assert r.get("mode_after_start_position_control") == "POSCTL", r
    # half a linear pitch stick is half MPC_VEL_MANUAL (10 m/s): the stick trajectory settles
    # on it exactly (unit tests), what is left is the cascade's tracking in calm air and the
    # 20 Hz telemetry, so 5 % on the median and 10 % on every sample of the last 5 s
    half = 0.5 * r["mpc_vel_manual"]
    assert r["half_stick_samples"] > 40, r
    assert abs(r["half_stick_median_m_s"] - half) < 0.05 * half, r
    assert half * 0.9 < r["half_stick_min_m_s"] and r["half_stick_max_m_s"] < half * 1.1, r
    # centred sticks: PX4's brake, then the position held within 0.3 m for 10 s
    assert r["stop_s"] < 8.0, r
    assert r["hold_samples"] > 80, r
    assert r["hold_max_horizontal_m"] < 0.3, r
    assert r["hold_max_vertical_m"] < 0.3, r
    # Altitude mode: 3/4 throttle climbs at half MPC_Z_VEL_MAX_UP, 1/4 sinks at half _DN
    assert r["mode_after_start_altitude_control"] == "ALTCTL", r
    assert abs(r["throttle_3_4_climb_m_s"] - 0.5 * r["z_vel_max_up"]) < 0.1, r
    assert abs(r["throttle_1_4_climb_m_s"] + 0.5 * r["z_vel_max_dn"]) < 0.1, r
    assert r["altitude_hold_max_m"] < 0.3, r
    # the stream stops: NAV_RCL_ACT 2 (Return) after COM_RC_LOSS_T, said so
    assert r["rc_loss_mode"] == "RETURN_TO_LAUNCH", r
    assert r["com_rc_loss_t"] - 0.1 < r["rc_loss_mode_after_s"] < r["com_rc_loss_t"] + 1.0, r
    assert any("Manual control lost for 0.5 s (COM_RC_LOSS_T): returning to launch" in t
               for t in r["rc_loss_texts"]), r


def test_pymavlink_position_mode_needs_sticks_and_arming_a_throttle_not_above_centre():
    with sitl(vehicles=1, speed=1) as swarm:
        g = Gcs(swarm.vehicles[0].pymavlink_url)
        assert g.recv("HEARTBEAT") is not None
        # no sticks yet: PX4's TEMPORARILY_REJECTED, and why
        ack = g.set_mode(3)
        assert ack is not None and ack.result == mav.MAV_RESULT_TEMPORARILY_REJECTED, ack
        assert g.text("Switching to Position is currently not possible: no manual control input")
        # an axis out of MAVLink's range is named
        g.c.mav.manual_control_send(1, 2000, 0, 500, 0, 0)
        assert g.text("MANUAL_CONTROL rejected: x 2000 outside -1000..1000")
        # full throttle: Position accepted, arming refused as PX4 refuses it
        g.sticks = (0, 0, 1000, 0)
        g.pump(0.3)
        ack = g.set_mode(3)
        assert ack is not None and ack.result == mav.MAV_RESULT_ACCEPTED, ack
        hb = g.recv("HEARTBEAT", cond=lambda m: m.custom_mode == 3 << 16)
        assert hb is not None and mavutil.mode_string_v10(hb) == "POSCTL", hb
        assert hb.base_mode & mav.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED, hb
        ack = g.arm()
        assert ack is not None and ack.result == mav.MAV_RESULT_DENIED, ack
        assert g.text("Arming denied: throttle above center")
        # centred throttle: armed, and it stays on the ground
        g.sticks = (0, 0, 500, 0)
        g.pump(0.3)
        ack = g.arm()
        assert ack is not None and ack.result == mav.MAV_RESULT_ACCEPTED, ack
        low = g.recv("GLOBAL_POSITION_INT", timeout=2.0, cond=lambda m: m.relative_alt > 200)
        assert low is None, low
        # throttle up: it takes off and climbs; centred it holds; full down lands and disarms
        g.sticks = (0, 0, 800, 0)
        up = g.recv("GLOBAL_POSITION_INT", timeout=10.0, cond=lambda m: m.relative_alt > 2000)
        assert up is not None
        g.sticks = (0, 0, 500, 0)
        g.pump(2.0)
        g.sticks = (0, 0, 0, 0)
        hb = g.recv("HEARTBEAT", timeout=20.0,
                    cond=lambda m: not m.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED)
        assert hb is not None, g.texts
        assert mavutil.mode_string_v10(hb) == "POSCTL", hb
        assert any("Landing detected" in t for t in g.texts), g.texts
