"""The formation leader's command surface, end to end with pymavlink.

- Its FORM_* parameters are listed, read and set on its own port (14530 + offset); a value
  out of range gets PARAM_ERROR and a STATUSTEXT naming the parameter.
- FORM_D changed from 3 to 4 m by PARAM_SET in flight: every separation settles within
  0.3 m of 4 m within 5 s (measured from GLOBAL_POSITION_INT on the GCS port).
- Engaging from a ground station arms and takes off vehicles on the ground; the followers
  take their slots around the leader vehicle; FORM_D reshapes them; a reassigned leader is
  left in Hold for its user and the old one follows; the leader cannot be removed (DENIED
  and a STATUSTEXT), a follower can (it holds), and disengaging puts the followers in
  Hold. Engaging again takes the vehicles where they hover, without the removed one.
"""

import math
import pathlib
import socket
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from pymavlink import mavutil  # noqa: E402
from formation_telemetry import (  # noqa: E402
    DISENGAGE, ENGAGE, LEADER_COMPONENT, LEADER_SYSTEM, REASSIGN_LEADER, REMOVE_VEHICLE,
    leader_command,
    instant, ned_of_global, scenario_zero, separations, wait_for_slots)
from x4sitl import sitl  # noqa: E402

REAL32 = mavutil.mavlink.MAV_PARAM_TYPE_REAL32
# The chapter's sinusoid without wind, long enough to change the spacing at 7 s and watch
# it for 8 s more (the built-in `formation` ends at 10 s).
SCENARIO = """
name = "form-d"
duration = 16.0
[commands]
kind = "formation"
path = { kind = "sinusoid", origin = [0.0, 0.0, 0.0], speed = 2.0, amplitude = 1.0, wavelength = 10.0, altitude = 2.0, climb_time = 2.0, speed_ramp_time = 2.0 }
"""


def _connect(url, buffer=False):
    c = mavutil.mavlink_connection(url, source_system=255, source_component=190)
    if buffer:
        c.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
    return c


def _leader(swarm):
    c = _connect(swarm.leader_url)
    c.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
    hb = c.recv_match(type="HEARTBEAT", blocking=True, timeout=5.0)
    assert hb is not None and hb.get_srcSystem() == LEADER_SYSTEM, hb
    assert hb.get_srcComponent() == LEADER_COMPONENT
    assert hb.type == mavutil.mavlink.MAV_TYPE_ONBOARD_CONTROLLER
    return c


def _param(c, name, timeout=3.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        m = c.recv_match(type=["PARAM_VALUE", "PARAM_ERROR"], blocking=True, timeout=0.5)
        if m is not None and m.param_id == name:
            return m
    raise AssertionError(f"no PARAM_VALUE/PARAM_ERROR for {name}")


def _ack(c, command, timeout=3.0):
    texts = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        m = c.recv_match(type=["COMMAND_ACK", "STATUSTEXT"], blocking=True, timeout=0.5)
        if m is None:
            continue
        if m.get_type() == "STATUSTEXT":
            texts.append(m.text)
        elif m.command == command:
            # a refusal's STATUSTEXT follows its ACK
            end = time.monotonic() + 0.5
            while time.monotonic() < end:
                t = c.recv_match(type="STATUSTEXT", blocking=True, timeout=0.1)
                if t is not None:
                    texts.append(t.text)
            return m.result, texts
    raise AssertionError(f"no COMMAND_ACK for {command}")


def test_form_parameters_are_listed_set_and_refused_by_name():
    with sitl(vehicles=3, speed=1.0) as swarm:
        c = _leader(swarm)
        try:
            c.mav.param_request_list_send(LEADER_SYSTEM, LEADER_COMPONENT)
            seen = {}
            deadline = time.monotonic() + 3.0
            while len(seen) < 6 and time.monotonic() < deadline:
                m = c.recv_match(type="PARAM_VALUE", blocking=True, timeout=0.5)
                if m is not None:
                    seen[m.param_id] = m
            assert set(seen) == {"FORM_D", "FORM_H", "FORM_PATTERN", "FORM_LEADER",
                                 "FORM_MIN_SEP", "FORM_ENABLE"}, seen
            assert seen["FORM_D"].param_value == 3.0 and seen["FORM_H"].param_value == 1.0
            assert seen["FORM_D"].param_count == 6
            c.mav.param_set_send(LEADER_SYSTEM, LEADER_COMPONENT, b"FORM_D", 5.0, REAL32)
            assert _param(c, "FORM_D").param_value == 5.0
            c.mav.param_set_send(LEADER_SYSTEM, LEADER_COMPONENT, b"FORM_D", 0.2, REAL32)
            err = _param(c, "FORM_D")
            assert err.get_type() == "PARAM_ERROR"
            assert err.error == mavutil.mavlink.MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE
            t = c.recv_match(type="STATUSTEXT", blocking=True, timeout=2.0)
            assert t is not None and "FORM_D" in t.text, t
            c.mav.param_request_read_send(LEADER_SYSTEM, LEADER_COMPONENT, b"FORM_D", -1)
            assert _param(c, "FORM_D").param_value == 5.0, "a refused set changed FORM_D"
            # a leader that is not a vehicle of the formation
            c.mav.param_set_send(LEADER_SYSTEM, LEADER_COMPONENT, b"FORM_LEADER", 9.0,
                                 mavutil.mavlink.MAV_PARAM_TYPE_INT32)
            assert _param(c, "FORM_LEADER").get_type() == "PARAM_ERROR"
        finally:
            c.close()


def test_form_d_from_3_to_4_m_in_flight_settles_within_5_s(tmp_path):
    path = tmp_path / "form-d.toml"
    path.write_text(SCENARIO)
    with sitl(vehicles=3, speed=1.0, args=("--scenario", path)) as swarm:
        gcs = _connect(swarm.gcs_url, buffer=True)
        leader = _leader(swarm)
        try:
            t0 = scenario_zero(swarm.output, 15.0)
            home = gcs.recv_match(type="HOME_POSITION", blocking=True, timeout=5.0)
            assert home is not None
            lat0, lon0 = home.latitude * 1e-7, home.longitude * 1e-7
            by_time, samples = {}, []  # (t, {pair: separation})
            t_change = None
            deadline = time.monotonic() + 30.0
            while time.monotonic() < deadline:
                m = gcs.recv_match(type="GLOBAL_POSITION_INT", blocking=True, timeout=1.0)
                if m is None or not 1 <= m.get_srcSystem() <= 3:
                    continue
                t = m.time_boot_ms * 1e-3 - t0
                if t_change is None and t >= 7.0:
                    leader.mav.param_set_send(LEADER_SYSTEM, LEADER_COMPONENT, b"FORM_D", 4.0, REAL32)
                    t_change = t
                if t_change is not None and t > t_change + 8.0:
                    break
                fixes = by_time.setdefault(instant(m.time_boot_ms), {})
                fixes[m.get_srcSystem()] = ned_of_global(lat0, lon0, m)
                if len(fixes) == 3 and t >= 5.0:
                    samples.append((t, separations(fixes)))
            assert t_change is not None, "the flight never reached 7 s"
            echo = _param(leader, "FORM_D")
            assert echo.get_type() == "PARAM_VALUE" and echo.param_value == 4.0
        finally:
            gcs.close()
            leader.close()
    before = [max(abs(d - 3.0) for d in s.values()) for t, s in samples if t < t_change]
    after = [(t, max(abs(d - 4.0) for d in s.values())) for t, s in samples if t >= t_change]
    assert before and after
    late = [e for t, e in after if t >= t_change + 5.0]
    assert len(late) >= 10, f"only {len(late)} samples 5 s after the change"
    unsettled = [t for t, e in after if e > 0.3]
    settle = (max(unsettled) - t_change) if unsettled else 0.0
    print(f"FORM_D 3 -> 4 m at t = {t_change:.2f} s: worst |sep - 4| after 5 s {max(late):.3f} m, "
          f"settled within 0.3 m {settle:.2f} s after the set (before it: worst |sep - 3| {max(before):.3f} m)")
    assert max(late) <= 0.3, f"5 s after FORM_D = 4 a separation is {max(late):.3f} m off"
    assert settle <= 5.0


def _wait_modes(gcs, want, timeout=5.0):
    """Reads HEARTBEATs until every vehicle of `want` (sysid -> mode name) shows its mode;
    returns the latest mode of each vehicle seen."""
    modes = {}
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        m = gcs.recv_match(type="HEARTBEAT", blocking=True, timeout=0.5)
        if m is not None and 1 <= m.get_srcSystem() <= 3:
            modes[m.get_srcSystem()] = mavutil.mode_string_v10(m)
            if all(modes.get(k) == v for k, v in want.items()):
                break
    return modes


def test_engage_from_the_ground_then_reshape_reassign_remove_and_disengage():
    with sitl(vehicles=3, speed=1.0) as swarm:
        gcs = _connect(swarm.gcs_url, buffer=True)
        leader = _leader(swarm)
        try:
            leader_command(leader, ENGAGE)
            result, _ = _ack(leader, ENGAGE)
            assert result == mavutil.mavlink.MAV_RESULT_ACCEPTED
            worst = wait_for_slots(gcs, [1, 2, 3], 3.0, 40.0)
            tail = worst[-20:]
            print(f"engaged from the ground: every separation within {max(tail):.3f} m of 3 m over the last {len(tail)} samples")
            assert max(tail) <= 0.2
            modes = _wait_modes(gcs, {2: "OFFBOARD", 3: "OFFBOARD"})
            assert modes[2] == modes[3] == "OFFBOARD", modes
            # a new spacing around the leader vehicle
            leader.mav.param_set_send(LEADER_SYSTEM, LEADER_COMPONENT, b"FORM_D", 4.0, REAL32)
            assert _param(leader, "FORM_D").param_value == 4.0
            worst = wait_for_slots(gcs, [1, 2, 3], 4.0, 20.0)
            print(f"FORM_D = 4 around the hovering leader: within {max(worst[-10:]):.3f} m of 4 m")
            # vehicle 2 leads: it is left to its user (Hold), vehicle 1 follows
            leader_command(leader, REASSIGN_LEADER, 2.0)
            assert _ack(leader, REASSIGN_LEADER)[0] == mavutil.mavlink.MAV_RESULT_ACCEPTED
            modes = _wait_modes(gcs, {1: "OFFBOARD", 2: "LOITER", 3: "OFFBOARD"}, timeout=8.0)
            assert modes == {1: "OFFBOARD", 2: "LOITER", 3: "OFFBOARD"}, modes
            worst = wait_for_slots(gcs, [1, 2, 3], 4.0, 25.0)
            print(f"vehicle 2 leading: within {max(worst[-10:]):.3f} m of 4 m")
            # the leader vehicle cannot leave
            leader_command(leader, REMOVE_VEHICLE, 2.0)
            result, texts = _ack(leader, REMOVE_VEHICLE)
            assert result == mavutil.mavlink.MAV_RESULT_DENIED
            assert any("leads the formation" in t for t in texts), texts
            # vehicle 1 (the left slot now) leaves and holds; vehicle 3 keeps the right one
            leader_command(leader, REMOVE_VEHICLE, 1.0)
            result, _ = _ack(leader, REMOVE_VEHICLE)
            assert result == mavutil.mavlink.MAV_RESULT_ACCEPTED
            assert _wait_modes(gcs, {1: "LOITER"})[1] == "LOITER"
            leader_command(leader, DISENGAGE)
            assert _ack(leader, DISENGAGE)[0] == mavutil.mavlink.MAV_RESULT_ACCEPTED
            modes = _wait_modes(gcs, {1: "LOITER", 3: "LOITER"})
            assert modes[1] == "LOITER" and modes[3] == "LOITER", modes
            # engaging again takes the vehicles where they hover; vehicle 1 stays removed
            for _ in range(10):
                leader_command(leader, ENGAGE)
                if _ack(leader, ENGAGE)[0] == mavutil.mavlink.MAV_RESULT_ACCEPTED:
                    break
                time.sleep(0.3)
            modes = _wait_modes(gcs, {1: "LOITER", 3: "OFFBOARD"}, timeout=10.0)
            assert modes[1] == "LOITER" and modes[3] == "OFFBOARD", modes
            worst = wait_for_slots(gcs, [2, 3], 4.0, 20.0)
            assert max(worst[-10:]) <= 0.2
        finally:
            gcs.close()
            leader.close()
