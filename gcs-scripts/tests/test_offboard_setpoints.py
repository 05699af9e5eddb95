"""Every offboard setpoint MAVSDK-Python (`mavsdk-grpc` 4.0.5, asyncio) sends, flown on
`x4 sitl` as PX4 flies it: attitude and thrust (a 10° roll each way held within 1°), body rates
and thrust (30°/s of yaw within 3 %), position, velocity (NED and body), acceleration,
position + velocity and position + velocity + acceleration streams, a global position; and
a thrust outside 0..1 refused with a STATUSTEXT until the stream counts as lost
(COM_OF_LOSS_T) and the vehicle holds. With pymavlink, what MAVSDK cannot send: NaN and
non-unit quaternions and masks that ignore attitude and rates or the thrust, each refused
saying why, Offboard denied until a good SET_ATTITUDE_TARGET arrives.

The flight is `offboard_flights.py` run by `flight_runner.fly`: in a process group of its
own, killed with that group (and its mavsdk_server) if it overruns, its result read from a
JSON file. Times are the vehicle's; `--speed 2` keeps MAVSDK's 100 Hz of attitude at 50
samples per vehicle second.
"""

import os
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(HERE))

from flight_runner import fly  # noqa: E402
from x4sitl import sitl  # noqa: E402

SPEED = 2
# the System's own mavsdk_server gRPC port, away from MAVSDK's default and the other tests'
GRPC_BASE = 53000


def _fly(url: str, tmp_path: pathlib.Path, timeout: float) -> dict:
    return fly("offboard_flights.py", "offboard", url, tmp_path, timeout, GRPC_BASE + os.getpid() % 900)


def test_every_offboard_setpoint_mavsdk_sends_is_flown(tmp_path):
    with sitl(vehicles=1, speed=SPEED) as swarm:
        r = _fly(swarm.vehicles[0].mavsdk_url, tmp_path, timeout=240)
    # MPC_THR_HOVER is the X-4's own hover share of full thrust
    assert abs(r["mpc_thr_hover"] - 0.441) < 0.002, r
    # set_attitude then start(): PX4's attitude offboard
    assert r["offboard_started"] == "OFFBOARD", r
    # a 10° roll each way, held within 1° once settled, on a thrust that keeps the height
    assert r["roll_samples"] > 50, r
    assert r["roll_max_error_deg"] < 1.0, r
    assert abs(r["roll_+10_mean_deg"] - 10.0) < 0.5 and abs(r["roll_-10_mean_deg"] + 10.0) < 0.5, r
    assert abs(r["roll_height_change_m"]) < 0.5, r
    # 30°/s of body yaw rate, level
    assert abs(r["yaw_rate_deg_s"] / 30.0 - 1.0) < 0.03, r
    assert r["yaw_rate_max_tilt_deg"] < 2.0, r
    # a point 5 m away reached and held, facing north
    assert r["position_ned_error_m"] < 0.2, r
    assert abs((r["position_ned_heading_deg"] + 180.0) % 360.0 - 180.0) < 2.0, r
    # velocities held within 0.1 m/s (NED and body frame, facing east)
    assert r["velocity_ned_max_error_m_s"] < 0.1, r
    assert r["velocity_body_max_error_m_s"] < 0.1, r
    # 0.5 m/s² commanded, within 10 %
    assert abs(r["acceleration_north_m_s2"] - 0.5) < 0.05, r
    # streamed trajectories followed within 0.2 m RMS
    assert r["line_rms_error_m"] < 0.2, r
    assert r["circle_rms_error_m"] < 0.2, r
    # a global point reached
    assert r["position_global_error_m"] < 0.3, r
    # thrust 1.5 refused, saying why; the stream lost after COM_OF_LOSS_T (1 s): Hold
    assert any("thrust 1.5 is outside 0..1" in t for t in r["refused_texts"]), r
    assert any("Offboard setpoints lost" in t for t in r["refused_texts"]), r
    assert 0.9 < r["refused_to_hold_s"] < 1.5, r
    assert r.get("landed"), r


def test_set_attitude_target_refusals_and_offboard_entry_over_pymavlink():
    """What MAVSDK cannot send: a NaN or non-unit quaternion, a mask that ignores attitude and
    rates, or the thrust; each is refused with a STATUSTEXT saying why, and Offboard is denied
    (COMMAND_ACK DENIED) until a good SET_ATTITUDE_TARGET arrives, then accepted."""
    import math
    import time

    from pymavlink_gcs import Gcs, mav

    def attitude(g, mask, q, thrust=0.3):
        g.c.mav.set_attitude_target_send(0, 1, 1, mask, q, 0.0, 0.0, 0.0, thrust)

    def offboard(g):
        g.c.mav.command_long_send(1, 1, mav.MAV_CMD_DO_SET_MODE, 0, 1, 6, 0, 0, 0, 0, 0)
        return g.recv("COMMAND_ACK", cond=lambda m: m.command == mav.MAV_CMD_DO_SET_MODE)

    with sitl(vehicles=1, speed=1) as swarm:
        g = Gcs(swarm.vehicles[0].pymavlink_url)
        assert g.recv("HEARTBEAT") is not None
        ack = offboard(g)
        assert ack is not None and ack.result == mav.MAV_RESULT_DENIED, ack
        assert g.text("no setpoint received")
        level = [1.0, 0.0, 0.0, 0.0]
        for mask, q, text in [
            (7, [math.nan, 0.0, 0.0, 0.0], "attitude quaternion is not a number"),
            (7, [1.0, 0.1, 0.0, 0.0], "attitude quaternion is not of unit length (norm 1.0050)"),
            (128 | 7, level, "type_mask ignores attitude and body rates"),
            (7 | 64, level, "type_mask ignores the thrust"),
        ]:
            time.sleep(1.1)  # the link says one refusal of a malformed message a second
            attitude(g, mask, q)
            assert g.text(text), text
        attitude(g, 7, level, thrust=1.5)
        assert g.text("thrust 1.5 is outside 0..1")
        ack = offboard(g)
        assert ack is not None and ack.result == mav.MAV_RESULT_DENIED, ack
        # a good one: Offboard accepted (on the ground, disarmed, below MPC_THR_HOVER)
        attitude(g, 7, level)
        ack = offboard(g)
        assert ack is not None and ack.result == mav.MAV_RESULT_ACCEPTED, ack
        assert g.recv("HEARTBEAT", cond=lambda m: (m.custom_mode >> 16) & 0xFF == 6) is not None
