"""PX4's Stabilized, Manual and Acro end to end, as a QGroundControl user flies them: MAVSDK-
Python's (`mavsdk-grpc` 4.0.5, asyncio) sticks and telemetry, the mode picked by
MAV_CMD_DO_SET_MODE with PX4's custom main mode (the flight is `attitude_flights.py
stabilized-acro` in a process group of its own), and PX4's rules with pymavlink: the modes
refused without sticks, arming in them refused unless the throttle is at the bottom. The
per-rule, to-the-tick checks are in autopilot's unit tests (vehicle/manual/attitude.rs,
acro.rs, throttle.rs, vehicle/stick_attitude_tests.rs)."""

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
GRPC_BASE = 53000


def test_stabilized_manual_and_acro_fly_the_sticks_as_px4(tmp_path, monkeypatch):
    grpc = GRPC_BASE + (os.getpid() % 300) * 3
    with sitl(vehicles=1, speed=1) as swarm:
        v = swarm.vehicles[0]
        monkeypatch.setenv("X4_GCS_URL", v.pymavlink_url)
        r = fly("attitude_flights.py", "stabilized-acro", v.mavsdk_url, tmp_path, 180, grpc)
    accepted = mav.MAV_RESULT_ACCEPTED
    assert r.get("stabilized_ack") == accepted and r.get("mode_stabilized") == "STABILIZED", r
    # centred sticks, centred throttle (MPC_THR_HOVER): level within 1°, and the vertical
    # speed within 0.3 m/s (no altitude hold: only the hover thrust's accuracy holds it)
    assert r["level_samples"] > 100, r
    assert r["level_max_tilt_deg"] < 1.0, r
    assert r["level_max_vz_m_s"] < 0.3, r
    # half a roll stick: half MPC_MAN_TILT_MAX, within 1° on every sample of its last second
    half = 0.5 * r["mpc_man_tilt_max"]
    assert r["half_roll_samples"] > 50, r
    assert half - 1.0 < r["half_roll_min_deg"] and r["half_roll_max_deg"] < half + 1.0, r
    assert r.get("manual_ack") == accepted and r.get("mode_manual") == "MANUAL", r
    assert r.get("acro_ack") == accepted and r.get("mode_acro") == "ACRO", r
    # Acro: the held roll stick's rate (PX4's super-expo of MC_ACRO_R_MAX) within 5 %, then
    # centred sticks keep the roll it reached (within 1.5° over 1.5 s)
    want = r["acro_commanded_deg_s"]
    assert r["acro_rate_samples"] > 15, r
    assert abs(r["acro_rate_median_deg_s"] - want) < 0.05 * want, r
    assert abs(r["acro_roll_slope_deg_s"] - want) < 0.05 * want, r
    assert abs(r["acro_held_start_deg"]) > 10.0, r
    assert r["acro_held_samples"] > 100, r
    assert r["acro_held_spread_deg"] < 1.5, r
    # Position mode brakes it to a stop (below 0.1 m/s) and levels it (within 1°)
    assert r["recovered_after_s"] < 15.0, r


def test_pymavlink_attitude_modes_need_sticks_and_arm_with_the_throttle_down():
    with sitl(vehicles=1, speed=1) as swarm:
        g = Gcs(swarm.vehicles[0].pymavlink_url)
        assert g.recv("HEARTBEAT") is not None
        for main, label in ((7, "Stabilized"), (5, "Acro"), (1, "Manual")):
            ack = g.set_mode(main)
            assert ack is not None and ack.result == mav.MAV_RESULT_TEMPORARILY_REJECTED, ack
            assert g.text(f"Switching to {label} is currently not possible: "
                          "no manual control input")
        # centred throttle: Stabilized accepted, reported as PX4 encodes it, arming refused
        g.sticks = (0, 0, 500, 0)
        g.pump(0.3)
        ack = g.set_mode(7)
        assert ack is not None and ack.result == mav.MAV_RESULT_ACCEPTED, ack
        hb = g.recv("HEARTBEAT", cond=lambda m: m.custom_mode == 7 << 16)
        assert hb is not None and mavutil.mode_string_v10(hb) == "STABILIZED", hb
        assert hb.base_mode & mav.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED, hb
        assert not hb.base_mode & mav.MAV_MODE_FLAG_GUIDED_ENABLED, hb
        ack = g.arm()
        assert ack is not None and ack.result == mav.MAV_RESULT_DENIED, ack
        assert g.text("Arming denied: high throttle")
        # throttle at the bottom: armed, on the ground; raised past hover it takes off
        g.sticks = (0, 0, 0, 0)
        g.pump(0.3)
        ack = g.arm()
        assert ack is not None and ack.result == mav.MAV_RESULT_ACCEPTED, ack
        g.sticks = (0, 0, 600, 0)
        up = g.recv("GLOBAL_POSITION_INT", timeout=10.0, cond=lambda m: m.relative_alt > 1000)
        assert up is not None, g.texts
        # the pilot's thumb on the throttle: a sink of about 0.5 m/s down to the ground, then
        # the stick at the bottom; it lands (PX4's land detector) and disarms
        for _ in range(400):
            m = g.recv("GLOBAL_POSITION_INT", timeout=1.0)
            if m is None or m.relative_alt < 150:
                break
            faster = m.vz / 100.0 - 0.5  # m/s beyond the sink wanted (NED: down positive)
            g.sticks = (0, 0, int(max(0, min(1000, 500 + 300 * faster))), 0)
        g.sticks = (0, 0, 0, 0)
        hb = g.recv("HEARTBEAT", timeout=20.0,
                    cond=lambda m: not m.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED)
        assert hb is not None, g.texts
        assert mavutil.mode_string_v10(hb) == "STABILIZED", hb
        assert any("Landing detected" in t for t in g.texts), g.texts
