"""Security, proven with pymavlink's own MAVLink 2 signing (`setup_signing`):
`x4 sitl --signing-key FILE` drops unsigned and wrongly signed messages without answering
or learning the sender, signs everything it sends (pymavlink, once signing is set up, rejects
anything unsigned or badly signed, so every message it hands over passed its check), carries
the timestamp over from FILE.timestamp and writes it back at exit, and takes SETUP_SIGNING
from loopback only while disarmed."""

import pathlib
import struct
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from x4sitl import sitl  # noqa: E402
from pymavlink import mavutil  # noqa: E402

mav = mavutil.mavlink
KEY = bytes(range(32))
WRONG = bytes(32 - i for i in range(32))
NEW_KEY = bytes([0x5A] * 32)
AHEAD = 30 * 100_000  # 30 s, in the 10 µs units of signing timestamps


def signing_clock():
    return int((time.time() - 1_420_070_400) * 100_000)


def connect(url, key=None):
    c = mavutil.mavlink_connection(url, source_system=255, source_component=190)
    c.target_system, c.target_component = 1, 1
    if key is not None:
        c.setup_signing(key, sign_outgoing=True)
    return c


def first(c, kind, timeout=3.0, cond=lambda m: True):
    """The first `kind` from vehicle 1 within `timeout` s, heartbeating as a GCS meanwhile."""
    deadline = time.monotonic() + timeout
    beat = 0.0
    while time.monotonic() < deadline:
        if time.monotonic() - beat > 0.5:
            c.mav.heartbeat_send(mav.MAV_TYPE_GCS, mav.MAV_AUTOPILOT_INVALID, 0, 0, 0)
            beat = time.monotonic()
        m = c.recv_match(blocking=True, timeout=0.1)
        if m is not None and m.get_srcSystem() == 1 and m.get_type() == kind and cond(m):
            return m
    return None


def stamp(m):
    """The signature timestamp of a received signed message."""
    buf = m.get_msgbuf()
    return struct.unpack("<Q", buf[-12:-6] + b"\0\0")[0]


def test_signing_drops_strangers_signs_everything_and_keeps_its_timestamp(tmp_path):
    key_file = tmp_path / "swarm.key"
    key_file.write_text(KEY.hex() + "\n")
    # as if a previous run had signed 30 s ahead of this clock (within the spec's one minute a
    # new stream may lag, so peers with a true clock are still accepted)
    ahead = signing_clock() + AHEAD
    (tmp_path / "swarm.key.timestamp").write_text(f"{ahead}\n")
    with sitl(vehicles=1, speed=1, args=["--signing-key", key_file]) as s:
        assert any(line.startswith("signing: MAVLink 2") for line in s.output)
        url = s.vehicles[0].pymavlink_url

        # unsigned and wrongly signed: not a single byte back (no reply, no peer learned)
        for key in (None, WRONG):
            c = connect(url, key)
            c.mav.param_request_read_send(1, 1, b"NAV_DLL_ACT", -1)
            assert first(c, "PARAM_VALUE", timeout=2.0) is None
            assert c.recv_match(blocking=True, timeout=0.5) is None
            c.close()

        # the right key: answered, and everything that arrives passed pymavlink's check
        c = connect(url, KEY)
        hb = first(c, "HEARTBEAT")
        assert hb is not None and hb._signed
        assert stamp(hb) > ahead, (stamp(hb), ahead)
        c.mav.param_request_read_send(1, 1, b"NAV_DLL_ACT", -1)
        p = first(c, "PARAM_VALUE", cond=lambda m: m.param_id == "NAV_DLL_ACT")
        assert p is not None and p._signed

        # SETUP_SIGNING: refused while armed, taken while disarmed
        c.mav.command_long_send(1, 1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)
        assert first(c, "HEARTBEAT", cond=lambda m: m.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED)
        c.mav.setup_signing_send(1, 1, NEW_KEY, signing_clock())
        assert first(c, "STATUSTEXT", cond=lambda m: "SETUP_SIGNING refused: disarm first" in m.text)
        c.mav.command_long_send(1, 1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 0, 0, 0, 0, 0, 0, 0, 0)
        assert first(c, "HEARTBEAT", cond=lambda m: not m.base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED)
        c.mav.setup_signing_send(1, 1, NEW_KEY, signing_clock())
        time.sleep(0.5)
        # the old key no longer opens the door, the new one does
        c.mav.param_request_read_send(1, 1, b"NAV_DLL_ACT", -1)
        assert first(c, "PARAM_VALUE", timeout=1.5) is None
        c.close()
        c = connect(url, NEW_KEY)
        assert first(c, "HEARTBEAT") is not None
        last = stamp(first(c, "HEARTBEAT"))
        c.close()
    saved = int((tmp_path / "swarm.key.timestamp").read_text())
    assert saved >= last > ahead
