"""Bad input, end to end over UDP with pymavlink: a hovering vehicle is sent garbage
datagrams, bad-CRC frames, NaN and 1e9 setpoints, commands and parameters beyond its limits,
geofence polygons of one vertex and circles of NaN radius. Every refusal is a COMMAND_ACK
DENIED, a PARAM_ERROR or a MISSION_ACK result plus a STATUSTEXT naming the field; the vehicle
stays within 0.2 m of its hover, keeps its heartbeat and its mode, and lands on a normal
command afterwards. (The pure, much longer fuzz runs in tests/tests/fuzz_receive.rs.)"""

import math
import pathlib
import random
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from x4sitl import sitl_fixture  # noqa: E402
from pymavlink import mavutil  # noqa: E402

swarm = sitl_fixture(1)
mav = mavutil.mavlink


def recv(c, kind, timeout=3.0, cond=lambda m: True):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        m = c.recv_match(type=kind, blocking=True, timeout=0.2)
        if m is not None and m.get_srcSystem() == 1 and cond(m):
            return m
    return None


def position(c):
    m = recv(c, "LOCAL_POSITION_NED", cond=lambda m: True)
    assert m is not None
    return (m.x, m.y, m.z)


def denied_with_text(c, send, command, field):
    """Sends a command, expects COMMAND_ACK DENIED for it and a STATUSTEXT naming `field`."""
    send()
    ack = recv(c, "COMMAND_ACK", cond=lambda m: m.command == command)
    assert ack is not None and ack.result == mav.MAV_RESULT_DENIED, ack
    assert recv(c, "STATUSTEXT", cond=lambda m: field in m.text) is not None, field


def test_a_hovering_vehicle_refuses_bad_input_by_field_and_stays_put(swarm):
    v = swarm.vehicles[0]
    c = mavutil.mavlink_connection(v.pymavlink_url, source_system=255, source_component=0)
    c.target_system, c.target_component = 1, 1
    c.mav.heartbeat_send(mav.MAV_TYPE_GCS, mav.MAV_AUTOPILOT_INVALID, 0, 0, 0)
    assert recv(c, "HEARTBEAT", timeout=5) is not None
    c.mav.command_long_send(1, 1, 400, 0, 1, 0, 0, 0, 0, 0, 0)
    c.mav.command_long_send(1, 1, 22, 0, 0, 0, 0, math.nan, math.nan, math.nan, math.nan)
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        if abs(position(c)[2] + 2.5) < 0.05:
            break
    time.sleep(2.0)
    hover = position(c)
    assert abs(hover[2] + 2.5) < 0.1, hover

    nan = math.nan
    denied_with_text(
        c, lambda: c.mav.command_long_send(1, 1, 192, 0, -1, 0, 0, nan, nan, nan, 1e9), 192, "away"
    )
    # a speed above MPC_XY_VEL_MAX is flown at the limit with a warning, as PX4 does; one that
    # is not a number is refused
    denied_with_text(
        c, lambda: c.mav.command_long_send(1, 1, 178, 0, 1, nan, -1, 0, 0, 0, 0), 178, "speed"
    )
    denied_with_text(
        c,
        lambda: c.mav.command_int_send(1, 1, 1, 192, 0, 0, -1, 0, 0, nan, 1000, 1000, -5.0),
        192,
        "frame 1",
    )
    c.mav.param_set_send(1, 1, b"SMDO_XY_TS", 1e9, mav.MAV_PARAM_TYPE_REAL32)
    err = recv(c, "PARAM_ERROR")
    assert err is not None and err.param_id == "SMDO_XY_TS", err
    c.mav.set_position_target_local_ned_send(0, 1, 1, 1, 0x0DF8, nan, 0, -2.5, 0, 0, 0, 0, 0, 0, 0, 0)
    assert recv(c, "STATUSTEXT", cond=lambda m: "position" in m.text) is not None

    # geofence uploads a fence decoder must refuse: a polygon of one vertex, a circle of NaN
    # radius; each a MISSION_ACK with PX4's result and a STATUSTEXT naming the item (in its
    # first 50-character chunk)
    for cmd, p1, result, text in [
        (5001, 1.0, mav.MAV_MISSION_ERROR, "Geofence rejected: polygon (items 0-0)"),
        (5003, nan, mav.MAV_MISSION_INVALID_PARAM1, "Geofence rejected: mission item 0: param1"),
    ]:
        c.mav.mission_count_send(1, 1, 1, mav.MAV_MISSION_TYPE_FENCE)
        req = recv(c, "MISSION_REQUEST_INT", cond=lambda m: m.mission_type == 1)
        assert req is not None and req.seq == 0, req
        c.mav.mission_item_int_send(1, 1, 0, mav.MAV_FRAME_GLOBAL_INT, cmd, 0, 0, p1, 0, 0, 0,
                                    473977420, 85455940, 0, mav.MAV_MISSION_TYPE_FENCE)
        ack = recv(c, "MISSION_ACK", cond=lambda m: m.mission_type == 1)
        assert ack is not None and ack.type == result, ack
        assert recv(c, "STATUSTEXT", cond=lambda m: text in m.text) is not None, text

    # two thousand hostile datagrams: noise, truncated frames, and bit-flipped frames of a Land
    # command that fail their CRC
    rng = random.Random(7)
    good = mav.MAVLink_command_long_message(1, 1, 21, 0, 0, 0, 0, 0, 0, 0, 0).pack(c.mav)
    for _ in range(2000):
        kind = rng.randrange(4)
        if kind == 0:
            d = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 300)))
        elif kind == 1:
            d = good[: rng.randrange(len(good))]
        else:
            b = bytearray(good)
            # one to three distinct bits after the magic byte: the X.25 CRC catches every one
            # (a repeated position would cancel out and send a valid Land)
            for at in rng.sample(range(8, len(b) * 8), 1 + rng.randrange(3)):
                b[at // 8] ^= 1 << (at % 8)
            d = bytes(b)
        c.write(d)
    time.sleep(1.0)

    here = position(c)
    moved = math.dist(here, hover)
    assert moved < 0.2, f"moved {moved:.3f} m"
    hb = recv(c, "HEARTBEAT")
    assert hb is not None and mavutil.mode_string_v10(hb) == "LOITER" and hb.base_mode & 128

    # and a normal command still works
    c.mav.command_long_send(1, 1, 21, 0, 0, 0, 0, 0, 0, 0, 0)
    ack = recv(c, "COMMAND_ACK", cond=lambda m: m.command == 21)
    c.close()
    assert ack is not None and ack.result == mav.MAV_RESULT_ACCEPTED
