"""PX4's Stabilized, Manual and Acro modes flown as a QGroundControl user flies them: the
sticks as MANUAL_CONTROL streamed by MAVSDK-Python's (`mavsdk-grpc`, imported as
`mavsdk_grpc`) `manual_control.set_manual_control_input(x, y, z, r)`, the mode picked by
MAV_CMD_DO_SET_MODE with PX4's custom main mode (MAVSDK-Python has no call for these
modes; pymavlink sends it on the vehicle's ground-station link, given as `X4_GCS_URL`), and
what the pilot sees read back with MAVSDK's telemetry.

    x4 sitl --vehicles 1 &
    X4_GCS_URL=udpout:127.0.0.1:18570 gcs-scripts/.venv/bin/python \\
        gcs-scripts/attitude_flights.py stabilized-acro udpin://0.0.0.0:14540 out.json

`stabilized-acro`: take-off to 8 m, Position mode; Stabilized (7) with centred sticks and
the throttle stick at its centre (the tilt and the vertical speed over 2 s), then half a
roll stick (the roll over its last second); Position mode again until it has stopped;
Manual (1); Acro (5) with the throttle stick at MPC_THR_HOVER (Acro's throttle is the
collective itself), a roll stick held for 1.6 s (the roll rate once settled), the throttle
stick following the tilt as a pilot's thumb does and centred
(the roll held over the next 1.5 s); Position mode brakes it to a stop.

Times are the vehicle's own (HIGHRES_IMU's timestamp). The result goes to the JSON file as
soon as each step is measured.
"""

from __future__ import annotations

import asyncio
import math
import os
import statistics

from pymavlink_gcs import Gcs
from px4_flights import connect, run, save


def superexpo(x: float, e: float, g: float) -> float:
    """PX4's `math::superexpo`: the Acro stick curve."""
    x = max(-1.0, min(1.0, x))
    g = max(0.0, min(0.99, g))
    return ((1 - e) * x + e * x ** 3) * (1 - g) / (1 - abs(x) * g)


def set_mode(g: Gcs, main: int):
    """DO_SET_MODE's result for PX4's custom main mode `main` (None: no answer)."""
    ack = g.set_mode(main, timeout=3.0)
    return None if ack is None else ack.result


async def stabilized_acro(url: str, grpc_port: int, out: str) -> dict:
    r: dict = {}
    drone, w = await connect(url, grpc_port)
    g = Gcs(os.environ["X4_GCS_URL"])
    g.beating = False
    p = drone.param
    tilt = await p.get_param_float("MPC_MAN_TILT_MAX")
    hover = await p.get_param_float("MPC_THR_HOVER")
    r_max = await p.get_param_float("MC_ACRO_R_MAX")
    expo = await p.get_param_float("MC_ACRO_EXPO")
    supexpo = await p.get_param_float("MC_ACRO_SUPEXPO")
    r.update(mpc_man_tilt_max=tilt, mpc_thr_hover=hover, mc_acro_r_max=r_max)
    att = {"roll": None, "pitch": None, "p": None, "log": []}

    async def euler():
        async for e in drone.telemetry.attitude_euler():
            att["roll"], att["pitch"] = e.roll_deg, e.pitch_deg
            if w.t is not None and w.vel is not None and att["p"] is not None:
                att["log"].append((w.t, e.roll_deg, e.pitch_deg, att["p"], w.vel.down_m_s))

    async def rates():
        async for a in drone.telemetry.attitude_angular_velocity_body():
            att["p"] = math.degrees(a.roll_rad_s)

    tasks = [asyncio.ensure_future(euler()), asyncio.ensure_future(rates())]
    sticks = {"x": 0.0, "y": 0.0, "z": 0.5, "r": 0.0, "acro_thumb": False}

    async def stream():
        # a joystick's rate: 50 Hz of wall time
        while True:
            if sticks["acro_thumb"] and att["roll"] is not None:
                # the pilot's thumb in Acro: the hover thrust's share that holds the weight
                # at this tilt (Acro's throttle is the collective itself)
                tilt = math.radians(math.hypot(att["roll"], att["pitch"]))
                sticks["z"] = min(1.0, hover / max(0.5, math.cos(tilt)))
            await drone.manual_control.set_manual_control_input(
                sticks["x"], sticks["y"], sticks["z"], sticks["r"])
            await asyncio.sleep(0.02)

    def since(t0):
        return [row for row in att["log"] if row[0] >= t0]

    sender = asyncio.ensure_future(stream())
    await drone.action.set_takeoff_altitude(8.0)
    await drone.action.arm()
    await drone.action.takeoff()
    await w.until("8 m", 30.0, lambda: w.pos.relative_altitude_m > 7.5)
    await w.until("Hold after the take-off", 30.0, lambda: w.mode == "HOLD")
    await drone.manual_control.start_position_control()
    await w.until("Position mode", 3.0, lambda: w.mode == "POSCTL")
    await w.sleep(1.0)

    # Stabilized, sticks centred, throttle centred: level, neither climbing nor sinking much
    r["stabilized_ack"] = await asyncio.to_thread(set_mode, g, 7)
    await w.until("Stabilized", 3.0, lambda: w.mode == "STABILIZED")
    r["mode_stabilized"] = w.mode
    t0 = w.t
    await w.sleep(3.0)
    rows = since(t0 + 1.0)
    r["level_samples"] = len(rows)
    r["level_max_tilt_deg"] = max(math.hypot(ro, pi) for (_t, ro, pi, _p, _vz) in rows)
    r["level_max_vz_m_s"] = max(abs(vz) for (*_a, vz) in rows)
    save(out, r)

    # half a roll stick: half MPC_MAN_TILT_MAX, held
    sticks["y"] = 0.5
    t0 = w.t
    await w.sleep(2.0)
    rolls = [ro for (_t, ro, *_r) in since(t0 + 1.0)]
    r["half_roll_samples"] = len(rolls)
    r["half_roll_median_deg"] = statistics.median(rolls)
    r["half_roll_min_deg"], r["half_roll_max_deg"] = min(rolls), max(rolls)
    sticks["y"] = 0.0
    save(out, r)

    # Position mode brakes to a stop
    await drone.manual_control.start_position_control()
    await w.until("Position mode again", 3.0, lambda: w.mode == "POSCTL")
    await w.until("stopped", 15.0, lambda: math.hypot(w.vel.north_m_s, w.vel.east_m_s) < 0.3)
    await w.sleep(1.0)

    # Manual: flown as Stabilized
    r["manual_ack"] = await asyncio.to_thread(set_mode, g, 1)
    await w.until("Manual", 3.0, lambda: w.mode == "MANUAL")
    r["mode_manual"] = w.mode
    await w.sleep(1.0)

    # Acro: throttle stick at the hover thrust (Acro's throttle is the collective); a roll
    # stick held is a roll rate, centred the roll it reached is kept
    sticks["z"] = hover
    sticks["acro_thumb"] = True
    r["acro_ack"] = await asyncio.to_thread(set_mode, g, 5)
    await w.until("Acro", 3.0, lambda: w.mode == "ACRO")
    r["mode_acro"] = w.mode
    await w.sleep(0.5)
    stick = 0.5
    r["acro_commanded_deg_s"] = superexpo(stick, expo, supexpo) * r_max
    sticks["y"] = stick
    t0 = w.t
    await w.sleep(1.6)
    sticks["y"] = 0.0
    # the rate held, once the attitude loop has caught up with the stick's step (0.9 s on)
    plateau = [(t, ro, p) for (t, ro, _pi, p, _vz) in att["log"] if t0 + 0.9 <= t <= t0 + 1.55]
    r["acro_rate_samples"] = len(plateau)
    r["acro_rate_median_deg_s"] = statistics.median(p for (_t, _ro, p) in plateau)
    # ... and the roll angle's slope over it, what the pilot sees
    ts, rolls = [t for (t, _ro, _p) in plateau], [ro for (_t, ro, _p) in plateau]
    r["acro_roll_slope_deg_s"] = statistics.linear_regression(ts, rolls).slope
    # the first second: the rate's overshoot while the attitude loop catches up
    first = [p for (t, _ro, _pi, p, _vz) in att["log"] if t0 <= t <= t0 + 0.9]
    r["acro_rate_peak_deg_s"] = max(first)
    t1 = w.t
    await w.sleep(1.7)
    held = [ro for (t, ro, *_r) in since(t1 + 0.2)]
    r["acro_held_samples"] = len(held)
    r["acro_held_start_deg"] = held[0]
    r["acro_held_spread_deg"] = max(held) - min(held)
    save(out, r)

    # Position mode catches it: braked to a stop, level
    sticks["acro_thumb"] = False
    sticks["z"] = 0.5
    await drone.manual_control.start_position_control()
    await w.until("Position mode to recover", 3.0, lambda: w.mode == "POSCTL")
    t0 = w.t
    await w.until("stopped and level after Acro", 20.0,
                  lambda: math.hypot(w.vel.north_m_s, w.vel.east_m_s) < 0.1
                  and math.hypot(att["roll"], att["pitch"]) < 1.0)
    r["recovered_after_s"] = w.t - t0
    r["texts"] = w.texts
    save(out, r)
    sender.cancel()
    for t in tasks:
        t.cancel()
    return r


if __name__ == "__main__":
    run({"stabilized-acro": stabilized_acro})
