"""A pymavlink ground station for the end-to-end tests: it heartbeats as a GCS while
`beating`, streams MANUAL_CONTROL at 20 Hz while it has `sticks`, waits for a message of a kind and condition, and reassembles STATUSTEXT chunks
(MAVLink 2 splits texts over 50 characters), so a test reads every text whole."""

import time

from pymavlink import mavutil

mav = mavutil.mavlink


class Gcs:
    """A ground station that heartbeats at 2 Hz of wall time while `beating`, and sends
    `sticks` (MANUAL_CONTROL's x, y, z, r) at 20 Hz while they are not None."""

    def __init__(self, url):
        self.c = mavutil.mavlink_connection(url, source_system=255, source_component=190)
        self.c.target_system, self.c.target_component = 1, 1
        self.beating = True
        self.last_beat = 0.0
        self.sticks = None
        self.last_sticks = 0.0
        self.texts = []
        self.chunks = {}

    def recv(self, kind, timeout=5.0, cond=lambda m: True):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.beating and time.monotonic() - self.last_beat > 0.5:
                self.c.mav.heartbeat_send(mav.MAV_TYPE_GCS, mav.MAV_AUTOPILOT_INVALID, 0, 0, 0)
                self.last_beat = time.monotonic()
            if self.sticks is not None and time.monotonic() - self.last_sticks > 0.05:
                x, y, z, r = self.sticks
                self.c.mav.manual_control_send(1, x, y, z, r, 0)
                self.last_sticks = time.monotonic()
            m = self.c.recv_match(blocking=True, timeout=0.05)
            if m is None or m.get_srcSystem() != 1:
                continue
            if m.get_type() == "STATUSTEXT" and not self._whole_text(m):
                continue
            if m.get_type() == kind and cond(m):
                return m
        return None

    def _whole_text(self, m) -> bool:
        """Joins MAVLink 2's STATUSTEXT chunks (texts over 50 characters come in pieces
        sharing an id): True with `m.full` the whole text once it is complete."""
        part = self.chunks.pop(m.id, "") + m.text
        if m.id != 0 and len(m.text) == 50:
            self.chunks[m.id] = part
            return False
        self.texts.append(part)
        m.full = part
        return True

    def drain(self):
        """Reads what queued up while nobody read (the vehicle streams its telemetry to every
        ground station it has heard), keeping the texts: a full socket buffer would drop the
        reply to the next request, where a ground station that reads all the time gets it."""
        while (m := self.c.recv_match(blocking=False)) is not None:
            if m.get_srcSystem() == 1 and m.get_type() == "STATUSTEXT":
                self._whole_text(m)

    def pump(self, secs):
        """Heartbeats, streams the sticks and collects texts for `secs` s."""
        self.recv("", timeout=secs, cond=lambda m: False)

    def text(self, part, timeout=5.0):
        m = self.recv("STATUSTEXT", timeout, cond=lambda m: part in m.full)
        return m.full if m is not None else None

    def set_param(self, name, value, kind):
        self.drain()
        self.c.mav.param_set_send(1, 1, name.encode(), value, kind)
        got = self.recv("PARAM_VALUE", cond=lambda m: m.param_id == name)
        assert got is not None, name

    def set_mode(self, main, timeout=5.0):
        """MAV_CMD_DO_SET_MODE with PX4's custom main mode `main`, as QGroundControl sends
        it; its COMMAND_ACK (None: no answer)."""
        self.drain()
        self.c.mav.command_long_send(1, 1, mav.MAV_CMD_DO_SET_MODE, 0,
                                     mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, main, 0, 0, 0, 0, 0)
        return self.recv("COMMAND_ACK", timeout, cond=lambda m: m.command == mav.MAV_CMD_DO_SET_MODE)

    def arm(self, timeout=5.0):
        """MAV_CMD_COMPONENT_ARM_DISARM 1; its COMMAND_ACK (None: no answer)."""
        self.drain()
        self.c.mav.command_long_send(1, 1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)
        return self.recv("COMMAND_ACK", timeout,
                         cond=lambda m: m.command == mav.MAV_CMD_COMPONENT_ARM_DISARM)
