"""QGroundControl's initial-connect sequence, played with pymavlink against one vehicle of
`x4 sitl`, step by step in QGroundControl's order (its InitialConnectStateMachine):
AUTOPILOT_VERSION, PROTOCOL_VERSION, the standard modes (AVAILABLE_MODES), COMPONENT_METADATA
and the files it names (downloaded over MAVLink FTP with burst reads, checked against their
CRC32s), the whole parameter list (missing ones asked again one by one, as QGroundControl
does), then the mission, geofence and rally point downloads.

    x4 sitl --vehicles 3 &
    gcs-scripts/.venv/bin/python gcs-scripts/qgc_connect.py 127.0.0.1:18570 1

prints one line per step with its time and what it found, and the whole connect's time.
"""

from __future__ import annotations

import json
import os
import struct
import sys
import time
import zlib

os.environ.setdefault("MAVLINK20", "1")
from pymavlink import mavutil  # noqa: E402

GCS_SYSID, GCS_COMPID = 255, 190
# FTP opcodes and header layout (PX4's mavlink_ftp.h)
OPEN_RO, READ, BURST, TERMINATE, ACK, NAK = 4, 5, 15, 1, 128, 129


def px4_crc32(data: bytes) -> int:
    """PX4's crc32part from 0 without the final inversion (zlib's, undone at both ends)."""
    return zlib.crc32(data, 0xFFFFFFFF) ^ 0xFFFFFFFF


class StepFailed(AssertionError):
    pass


class Connect:
    """One vehicle's connect, over a pymavlink link of its own to the vehicle's GCS port."""

    def __init__(self, address: str, sysid: int, timeout: float = 3.0):
        self.sysid = sysid
        self.timeout = timeout
        self.conn = mavutil.mavlink_connection(f"udpout:{address}", dialect="all",
                                               source_system=GCS_SYSID, source_component=GCS_COMPID)
        self.report: dict = {"sysid": sysid, "steps": {}}
        self.ftp_seq = 0
        self.ftp_req = None
        self.ftp_payload = None

    def close(self):
        self.conn.close()

    # -- plumbing
    def recv(self, types, timeout=None, cond=lambda m: True):
        deadline = time.monotonic() + (timeout or self.timeout)
        while time.monotonic() < deadline:
            m = self.conn.recv_match(type=types, blocking=True, timeout=0.05)
            if m is not None and self.source(m) == self.sysid and cond(m):
                return m
        return None

    @staticmethod
    def source(m):
        """The sender's system id (a message pymavlink's dialect lacks keeps its whole frame,
        MAVLink 2: the system id is byte 5)."""
        if m.get_type().startswith("UNKNOWN_"):
            return m.data[5] if len(m.data) > 9 else None
        return m.get_srcSystem()

    @staticmethod
    def payload(m) -> bytes:
        """The payload of a MAVLink 2 frame pymavlink could not decode."""
        return bytes(m.data[10:10 + m.data[1]])

    def heartbeat(self):
        self.conn.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID,
                                     0, 0, 0)

    def command(self, cmd, *params, tries=3):
        """COMMAND_LONG, resent until its ACK comes (QGroundControl resends 3 times)."""
        p = list(params) + [0.0] * (7 - len(params))
        for i in range(tries):
            self.conn.mav.command_long_send(self.sysid, 1, cmd, i, *p)
            ack = self.recv("COMMAND_ACK", cond=lambda m: m.command == cmd)
            if ack is not None:
                return ack.result
        raise StepFailed(f"no COMMAND_ACK for command {cmd}")

    def request_message(self, msg_id, want, param2=0.0, decode=None):
        """REQUEST_MESSAGE and the message it asks for (pymavlink's dialect may lack it:
        then its raw payload, decoded by `decode`)."""
        for _ in range(3):
            self.conn.mav.command_long_send(self.sysid, 1, 512, 0, msg_id, param2, 0, 0, 0, 0, 0)
            ack = self.recv("COMMAND_ACK", cond=lambda m: m.command == 512)
            if ack is None:
                continue
            if ack.result != 0:
                raise StepFailed(f"REQUEST_MESSAGE {msg_id}: result {ack.result}")
            m = self.recv(want)
            if m is not None:
                return decode(self.payload(m)) if decode else m
        raise StepFailed(f"REQUEST_MESSAGE {msg_id}: no answer")

    def step(self, name, fn):
        t0 = time.monotonic()
        out = fn()
        self.report["steps"][name] = {"s": round(time.monotonic() - t0, 3), **(out or {})}
        return out

    # -- FTP
    def ftp(self, opcode, data=b"", offset=0, size=None):
        self.ftp_seq = (self.ftp_seq + 1) & 0xFFFF
        self.ftp_req = opcode
        size = len(data) if size is None else size
        hdr = struct.pack("<HBBBBBBI", self.ftp_seq, 0, opcode, size, 0, 0, 0, offset)
        self.ftp_payload = list((hdr + data).ljust(251, b"\0"))
        self.conn.mav.file_transfer_protocol_send(0, self.sysid, 1, self.ftp_payload)

    def ftp_request(self, opcode, data=b"", offset=0, size=None, tries=3):
        """One request and its reply, sent again unchanged (the same sequence number) when
        no reply comes, as QGroundControl retries: the server answers a repeated request
        with the reply it gave, so a reply that was only slow is not taken for a second
        Open (which would find the session busy)."""
        self.ftp(opcode, data, offset, size)
        for attempt in range(tries):
            r = self.ftp_reply()
            if r is not None or attempt == tries - 1:
                return r
            self.conn.mav.file_transfer_protocol_send(0, self.sysid, 1, self.ftp_payload)
        return None

    def ftp_reply(self, timeout=None):
        """The reply to the last request sent, as QGroundControl matches it: the opcode it
        answers, and (but for a burst's many replies) the request's sequence number + 1. A
        late reply to an earlier request (a retry's twin, a slow Terminate's ACK) is not
        this one's."""
        sent, seq_sent = self.ftp_req, self.ftp_seq

        def ours(m):
            seq, _, _, _, req = struct.unpack("<HBBBB", bytes(m.payload)[:6])
            return req == sent and (sent == BURST or seq == (seq_sent + 1) & 0xFFFF)

        m = self.recv("FILE_TRANSFER_PROTOCOL", timeout, cond=ours)
        if m is None:
            return None
        p = bytes(m.payload)
        seq, session, op, size, req, burst_done, _, offset = struct.unpack("<HBBBBBBI", p[:12])
        return {"seq": seq, "op": op, "req": req, "size": size, "offset": offset,
                "burst_complete": bool(burst_done), "data": p[12:12 + size]}

    def ftp_download(self, path: str) -> bytes:
        """OpenFileRO, BurstReadFile until the end (gaps read again one by one), Terminate."""
        r = self.ftp_request(OPEN_RO, path.encode() + b"\0")
        if r is None or r["op"] != ACK:
            raise StepFailed(f"FTP open {path}: {r}")
        size = struct.unpack("<I", r["data"][:4])[0]
        data = bytearray(size)
        have = set()
        offset = 0
        while offset < size:
            self.ftp(BURST, offset=offset, size=239)
            while True:
                r = self.ftp_reply(timeout=1.0)
                if r is None or r["req"] != BURST:
                    break
                if r["op"] == NAK:
                    break
                data[r["offset"]:r["offset"] + r["size"]] = r["data"]
                have.add(r["offset"])
                offset = max(offset, r["offset"] + r["size"])
                if r["burst_complete"] or offset >= size:
                    break
        for off in range(0, size, 239):
            if off not in have:
                r = self.ftp_request(READ, offset=off, size=239)
                if r is None or r["op"] != ACK:
                    raise StepFailed(f"FTP read {path} at {off}: {r}")
                data[off:off + r["size"]] = r["data"]
        self.ftp_request(TERMINATE)
        return bytes(data)

    # -- the steps, in QGroundControl's order
    def autopilot_version(self):
        m = self.request_message(148, "AUTOPILOT_VERSION")
        caps = m.capabilities
        if not caps & mavutil.mavlink.MAV_PROTOCOL_CAPABILITY_FTP:
            raise StepFailed("AUTOPILOT_VERSION does not offer FTP")
        self.report["capabilities"] = caps
        return {"capabilities": caps}

    def protocol_version(self):
        v = self.request_message(300, "UNKNOWN_300",
                                 decode=lambda b: struct.unpack("<HHH", b.ljust(22, b"\0")[:6]))
        if v != (200, 100, 200):
            raise StepFailed(f"PROTOCOL_VERSION {v}")
        return {"version": v[0], "min": v[1], "max": v[2]}

    def standard_modes(self):
        first = self.request_message(435, "AVAILABLE_MODES", param2=0)
        modes = {first.mode_index: first}
        while len(modes) < first.number_modes:
            m = self.recv("AVAILABLE_MODES")
            if m is None:
                # QGroundControl asks for the missing ones by index
                missing = min(set(range(1, first.number_modes + 1)) - set(modes))
                m = self.request_message(435, "AVAILABLE_MODES", param2=missing)
            modes[m.mode_index] = m
        cur = self.request_message(436, "CURRENT_MODE")
        customs = {m.custom_mode for m in modes.values()}
        if cur.custom_mode not in customs:
            raise StepFailed(f"CURRENT_MODE {cur.custom_mode:#x} not among the available modes")
        self.report["modes"] = {i: (m.standard_mode, m.custom_mode, m.mode_name) for i, m in modes.items()}
        return {"modes": len(modes), "current": hex(cur.custom_mode)}

    def component_metadata(self):
        def decode(b):
            b = b.ljust(108, b"\0")
            boot_ms, crc = struct.unpack("<II", b[:8])
            return crc, b[8:108].split(b"\0")[0].decode()

        crc, uri = self.request_message(397, "UNKNOWN_397", decode=decode)
        if not uri.startswith("mftp://"):
            raise StepFailed(f"COMPONENT_METADATA uri {uri}")
        general = self.ftp_download(uri[len("mftp://"):])
        if px4_crc32(general) != crc:
            raise StepFailed("general metadata CRC differs from COMPONENT_METADATA's")
        g = json.loads(general)
        files = {}
        for t in g["metadataTypes"]:
            body = self.ftp_download(t["uri"][len("mftp://"):])
            if px4_crc32(body) != t["fileCrc"]:
                raise StepFailed(f"metadata type {t['type']} CRC differs")
            files[t["type"]] = json.loads(body)
        self.report["parameter_metadata"] = {p["name"]: p for p in files[1]["parameters"]}
        return {"uri": uri, "types": sorted(files), "parameters_described": len(files[1]["parameters"]),
                "bytes": len(general) + sum(len(json.dumps(f)) for f in files.values())}

    def parameters(self):
        self.conn.mav.param_request_list_send(self.sysid, 1)
        values, count = {}, None
        deadline = time.monotonic() + 20
        quiet = 0
        while time.monotonic() < deadline and (count is None or len(values) < count):
            m = self.recv("PARAM_VALUE", timeout=0.3)
            if m is None:
                quiet += 1
                if count is not None:
                    # QGroundControl asks for every missing index again
                    for i in sorted(set(range(count)) - set(values))[:10]:
                        self.conn.mav.param_request_read_send(self.sysid, 1, b"", i)
                elif quiet > 6:
                    self.conn.mav.param_request_list_send(self.sysid, 1)
                continue
            count = m.param_count
            values[m.param_index] = m.param_id
        if count is None or len(values) < count:
            raise StepFailed(f"parameters: {len(values)} of {count}")
        names = set(values.values())
        self.report["parameters"] = sorted(names)
        return {"count": count}

    def mission_download(self, mission_type):
        for _ in range(3):
            self.conn.mav.mission_request_list_send(self.sysid, 1, mission_type)
            c = self.recv("MISSION_COUNT", cond=lambda m: m.mission_type == mission_type)
            if c is not None:
                break
        else:
            raise StepFailed(f"no MISSION_COUNT of type {mission_type}")
        for seq in range(c.count):
            self.conn.mav.mission_request_int_send(self.sysid, 1, seq, mission_type)
            if self.recv("MISSION_ITEM_INT", cond=lambda m: m.seq == seq) is None:
                raise StepFailed(f"mission type {mission_type}: no item {seq}")
        self.conn.mav.mission_ack_send(self.sysid, 1, 0, mission_type)
        return {"count": c.count}

    def run(self):
        t0 = time.monotonic()
        self.heartbeat()
        self.step("autopilot_version", self.autopilot_version)
        self.step("protocol_version", self.protocol_version)
        self.step("standard_modes", self.standard_modes)
        self.step("component_metadata", self.component_metadata)
        self.step("parameters", self.parameters)
        self.step("mission", lambda: self.mission_download(0))
        self.step("geofence", lambda: self.mission_download(1))
        self.step("rally", lambda: self.mission_download(2))
        self.report["connect_s"] = round(time.monotonic() - t0, 3)
        return self.report


if __name__ == "__main__":
    c = Connect(sys.argv[1], int(sys.argv[2]))
    try:
        r = c.run()
    finally:
        c.close()
    for name, s in r["steps"].items():
        print(f"{name:20s} {s}")
    print(f"connected in {r['connect_s']} s")
