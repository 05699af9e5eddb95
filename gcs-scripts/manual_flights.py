"""Manual flight with MAVSDK-Python's asyncio API (`mavsdk-grpc`, imported as `mavsdk_grpc`),
as QGroundControl's virtual joystick or a gamepad flies it: MANUAL_CONTROL streamed by
`manual_control.set_manual_control_input(x, y, z, r)`, PX4's Position and Altitude modes
entered by `start_position_control()` and `start_altitude_control()`.

    x4 sitl --vehicles 1 &
    gcs-scripts/.venv/bin/python gcs-scripts/manual_flights.py sticks udpin://127.0.0.1:14540 out.json

`sticks`: the sticks made linear (MPC_XY_MAN_EXPO, MPC_Z_MAN_EXPO and MPC_HOLD_DZ set to 0),
take-off to 10 m, Position mode; half a pitch stick for 12 s (the ground speed over its last
5 s), centred sticks (how far the vehicle wanders over 10 s once stopped); Altitude mode with
the throttle stick at 3/4 and 1/4 (the climb and sink rates) and centred (the altitude held);
back in Position mode the stream stops: how long until the RC-loss failsafe's Return mode
shows, and what it said.

Times are the vehicle's own (HIGHRES_IMU's timestamp), so `--speed K` changes nothing. The
result goes to the JSON file as soon as each step is measured.
"""

from __future__ import annotations

import asyncio
import statistics

from px4_flights import connect, distance, run, save


def speeds_since(w, t0: float) -> list:
    """Ground speeds logged since vehicle time `t0`."""
    return [gs for (t, _a, gs, *_r) in w.log if t >= t0]


def climb_rate(w, t0: float, t1: float) -> float:
    """Mean climb rate between vehicle times `t0` and `t1`, m/s (from the relative altitude)."""
    pts = [(t, a) for (t, a, *_r) in w.log if t0 <= t <= t1]
    return (pts[-1][1] - pts[0][1]) / (pts[-1][0] - pts[0][0])


async def sticks_flight(url: str, grpc_port: int, out: str) -> dict:
    r: dict = {}
    drone, w = await connect(url, grpc_port)
    for name in ("MPC_XY_MAN_EXPO", "MPC_Z_MAN_EXPO", "MPC_HOLD_DZ"):
        await drone.param.set_param_float(name, 0.0)
    vman = await drone.param.get_param_float("MPC_VEL_MANUAL")
    up = await drone.param.get_param_float("MPC_Z_VEL_MAX_UP")
    down = await drone.param.get_param_float("MPC_Z_VEL_MAX_DN")
    loss_t = await drone.param.get_param_float("COM_RC_LOSS_T")
    r.update(mpc_vel_manual=vman, z_vel_max_up=up, z_vel_max_dn=down, com_rc_loss_t=loss_t)
    sticks = {"x": 0.0, "y": 0.0, "z": 0.5, "r": 0.0, "on": True, "last_t": None}

    async def stream():
        # a joystick's rate: 50 Hz of wall time
        while True:
            if sticks["on"]:
                await drone.manual_control.set_manual_control_input(
                    sticks["x"], sticks["y"], sticks["z"], sticks["r"])
                sticks["last_t"] = w.t
            await asyncio.sleep(0.02)

    sender = asyncio.ensure_future(stream())
    await drone.action.set_takeoff_altitude(10.0)
    await drone.action.arm()
    await drone.action.takeoff()
    # HOLD is also the mode on the ground: wait for the altitude first
    await w.until("10 m", 30.0, lambda: w.pos.relative_altitude_m > 9.5)
    await w.until("Hold after the take-off", 30.0, lambda: w.mode == "HOLD")
    await w.sleep(1.0)
    await drone.manual_control.start_position_control()
    await w.until("Position mode", 3.0, lambda: w.mode == "POSCTL")
    r["mode_after_start_position_control"] = w.mode
    save(out, r)

    # half a pitch stick: half MPC_VEL_MANUAL once settled
    sticks["x"] = 0.5
    t0 = w.t
    await w.sleep(12.0)
    v = speeds_since(w, t0 + 7.0)
    r.update(half_stick_samples=len(v), half_stick_median_m_s=statistics.median(v),
             half_stick_min_m_s=min(v), half_stick_max_m_s=max(v))
    save(out, r)

    # centred: a stop, then the position held
    sticks["x"] = 0.0
    t0 = w.t
    await w.until("stopped", 15.0, lambda: speeds_since(w, w.t - 0.5) and max(speeds_since(w, w.t - 0.5)) < 0.05)
    r["stop_s"] = w.t - t0
    await w.sleep(2.0)
    ref, t1 = w.pos, w.t
    await w.sleep(10.0)
    held = [(lat, lon, alt) for (t, _a, _gs, lat, lon, alt) in w.log if t >= t1]
    r["hold_samples"] = len(held)
    r["hold_max_horizontal_m"] = max(distance(ref.latitude_deg, ref.longitude_deg, lat, lon)
                                     for (lat, lon, _alt) in held)
    r["hold_max_vertical_m"] = max(abs(alt - ref.absolute_altitude_m) for (*_ll, alt) in held)
    save(out, r)

    # Altitude mode: the throttle stick is the climb rate
    await drone.manual_control.start_altitude_control()
    await w.until("Altitude mode", 3.0, lambda: w.mode == "ALTCTL")
    r["mode_after_start_altitude_control"] = w.mode
    sticks["z"] = 0.75
    t0 = w.t
    await w.sleep(6.0)
    r["throttle_3_4_climb_m_s"] = climb_rate(w, t0 + 2.0, w.t)
    sticks["z"] = 0.25
    t0 = w.t
    await w.sleep(6.0)
    r["throttle_1_4_climb_m_s"] = climb_rate(w, t0 + 2.0, w.t)
    sticks["z"] = 0.5
    await w.sleep(3.0)
    t1 = w.t
    alt0 = w.pos.relative_altitude_m
    await w.sleep(5.0)
    r["altitude_hold_max_m"] = max(abs(a - alt0) for (t, a, *_r) in w.log if t >= t1)
    save(out, r)

    # the stream stops in Position mode: NAV_RCL_ACT's Return after COM_RC_LOSS_T
    await drone.manual_control.start_position_control()
    await w.until("Position mode again", 3.0, lambda: w.mode == "POSCTL")
    await w.sleep(2.0)
    sticks["on"] = False
    await asyncio.sleep(0.1)
    last = sticks["last_t"]
    await w.until("Return after the sticks stopped", 10.0, lambda: w.mode == "RETURN_TO_LAUNCH")
    r["rc_loss_mode_after_s"] = w.t - last
    r["rc_loss_mode"] = w.mode
    await w.sleep(0.5)
    r["rc_loss_texts"] = [t for t in w.texts if "Manual control" in t]
    save(out, r)
    sender.cancel()
    await drone.action.land()
    r["texts"] = w.texts
    save(out, r)
    return r


if __name__ == "__main__":
    run({"sticks": sticks_flight})
