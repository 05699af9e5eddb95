"""Start `x4 sitl` for a test harness, and stop it again.

    from x4sitl import sitl

    with sitl(vehicles=3) as swarm:
        print(swarm.gcs_url)                 # pymavlink: every vehicle, told apart by sysid
        for v in swarm.vehicles:
            print(v.sysid, v.mavsdk_url, v.pymavlink_url)

The context manager picks a free --port-offset (so parallel runs never collide), starts the
binary, reads the start-up table, waits until every vehicle has sent a HEARTBEAT, hands back
the connection strings, and always stops the process it started (by its pid: SIGINT, then
SIGKILL if it does not exit). In pytest, use the ``swarm`` fixture (``from x4sitl import
swarm``) or ``sitl_fixture(vehicles=N)`` for another size.
"""

from __future__ import annotations

import contextlib
import os
import pathlib
import random
import re
import signal
import socket
import subprocess
import threading
import time
from dataclasses import dataclass, field
from typing import Iterator, List, Optional

ROOT = pathlib.Path(__file__).resolve().parents[1]
# pymavlink picks its dialect module at import: MAVLink 2 (x4 sitl speaks 2, PARAM_ERROR is 345)
os.environ.setdefault("MAVLINK20", "1")
LEADER = re.compile(r"^formation leader: sysid (\d+) compid 191, bound (\S+):(\d+)")
ROW = re.compile(r"^\s*(\d+)\s+(\d+)\s+(\S+):(\d+)\s+(\S+):(\d+)\s+(\S+):(\d+)\s+(\S+):(\d+)\s*$")


@dataclass
class Vehicle:
    """One vehicle's system id and ports, as the start-up table shows them."""

    index: int
    sysid: int
    api_bind: int
    api_push: int
    gcs_bind: int
    gcs_push: int
    host: str = "127.0.0.1"

    @property
    def mavsdk_url(self) -> str:
        """MAVSDK listens where the vehicle's API link pushes (PX4's 14540+i, 14549 from system
        id 10 on: one MAVSDK there sees every such vehicle, pick it by `get_system_id()`)."""
        return f"udpin://0.0.0.0:{self.api_push}"

    @property
    def pymavlink_url(self) -> str:
        """pymavlink sends first to the vehicle's own GCS port (18570+i); one vehicle only."""
        return f"udpout:{self.host}:{self.gcs_bind}"


@dataclass
class Swarm:
    """A running `x4 sitl`."""

    process: subprocess.Popen
    vehicles: List[Vehicle]
    port_offset: int
    output: List[str] = field(default_factory=list)
    leader_port: Optional[int] = None

    @property
    def leader_url(self) -> str:
        """pymavlink sending to the formation leader's own port (14530 + offset)."""
        return f"udpout:127.0.0.1:{self.leader_port}"

    @property
    def gcs_url(self) -> str:
        """pymavlink listening where every vehicle's GCS link pushes (PX4's 14550)."""
        return f"udpin:127.0.0.1:{self.vehicles[0].gcs_push}"


def binary() -> pathlib.Path:
    """The x4 binary: $X4_BIN, else the release build of this checkout."""
    return pathlib.Path(os.environ.get("X4_BIN", ROOT / "target" / "release" / "x4"))


def _ports_free(ports) -> bool:
    socks = []
    try:
        for p in ports:
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            socks.append(s)
            s.bind(("127.0.0.1", p))
        return True
    except OSError:
        return False
    finally:
        for s in socks:
            s.close()


def api_push_port(sysid: int, offset: int = 0) -> int:
    """Where system id `sysid` pushes its API link: PX4's 14540+sysid-1, capped at 14549."""
    return 14540 + offset + min(sysid - 1, 9)


def swarm_ports(vehicles: int, offset: int, first_sysid: int = 1) -> set:
    """Every port of a swarm, bound and pushed (PX4 layout), with the formation leader's:
    system id s binds 14580+s-1 and 18570+s-1."""
    # from system id 10 on the API pushes share 14549: a set, not a list
    ports = {14550 + offset, 14530 + offset}
    for s in range(first_sysid, first_sysid + vehicles):
        ports |= {api_push_port(s, offset), 14580 + offset + s - 1, 18570 + offset + s - 1}
    return ports


def _ephemeral_low() -> int:
    """The first port the kernel hands out to unbound sockets (Linux's ip_local_port_range)."""
    try:
        return int(pathlib.Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return 32768


def free_offset(vehicles: int, extra: int = 0) -> int:
    """A --port-offset whose every port (bound and pushed, PX4 layout) is free right now,
    for system ids 1..vehicles and `extra` more ports above 14600 (a router's), all below
    the kernel's ephemeral range: a port the swarm pushes to must never become some client's
    own port later (a pymavlink or mavsdk_server socket would then hear another vehicle's
    traffic), as PX4's own ports never do."""
    rng = random.Random(os.getpid() ^ time.monotonic_ns())
    top = _ephemeral_low()
    for _ in range(200):
        off = rng.randrange(1000, max(1010, top - 18570 - 260), 10)
        ports = swarm_ports(vehicles, off) | {14600 + off + k for k in range(extra)}
        if max(ports) < top and _ports_free(sorted(ports)):
            return off
    raise RuntimeError("no free port block found for x4 sitl")


def _wait_heartbeats(url: str, sysids, timeout: float) -> None:
    from pymavlink import mavutil

    conn = mavutil.mavlink_connection(url, source_system=254, source_component=190)
    try:
        missing = set(sysids)
        deadline = time.monotonic() + timeout
        while missing and time.monotonic() < deadline:
            m = conn.recv_match(type="HEARTBEAT", blocking=True, timeout=0.5)
            if m is not None:
                missing.discard(m.get_srcSystem())
        if missing:
            raise TimeoutError(f"no HEARTBEAT from sysids {sorted(missing)} within {timeout} s")
    finally:
        conn.close()


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is not None:
        return
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=10)


def interrupt(proc: subprocess.Popen) -> str:
    """Stops a process started with stdout=PIPE as Ctrl-C does (SIGINT, then a kill after
    10 s) and returns what it printed."""
    proc.send_signal(signal.SIGINT)
    try:
        out, _ = proc.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate(timeout=10)
    return out


@contextlib.contextmanager
def sitl(vehicles: int = 3, speed: float = 1.0, args=(), timeout: float = 20.0,
         x4: Optional[pathlib.Path] = None, offset: Optional[int] = None,
         first_sysid: int = 1) -> Iterator[Swarm]:
    """Runs `x4 sitl` with `vehicles` vehicles on free ports until the block exits: system
    ids from `first_sysid` (--first-sysid), on `offset` (--port-offset; a free one if None,
    which a second process of the same swarm must then be given)."""
    exe = pathlib.Path(x4) if x4 else binary()
    if not exe.exists():
        raise FileNotFoundError(f"x4 binary not found at {exe}; run: cargo build --release -p x4-cli")
    if offset is None:
        offset = free_offset(first_sysid - 1 + vehicles)
    cmd = [str(exe), "sitl", "--vehicles", str(vehicles), "--speed", str(speed),
           "--port-offset", str(offset), *map(str, args)]
    if first_sysid != 1:
        cmd += ["--first-sysid", str(first_sysid)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1)
    try:
        output: List[str] = []
        ready = threading.Event()

        def drain():
            assert proc.stdout is not None
            for line in proc.stdout:
                output.append(line.rstrip("\n"))
                if line.startswith("ready"):
                    ready.set()
            ready.set()

        threading.Thread(target=drain, daemon=True).start()
        if not ready.wait(timeout) or proc.poll() is not None:
            raise RuntimeError("x4 sitl did not start:\n" + "\n".join(output))
        table = []
        for line in output:
            m = ROW.match(line)
            if m:
                table.append(Vehicle(int(m[1]), int(m[2]), int(m[4]), int(m[6]), int(m[8]), int(m[10]), m[7]))
        if len(table) != vehicles:
            raise RuntimeError("unexpected start-up table:\n" + "\n".join(output))
        leader = next((m for m in map(LEADER.match, output) if m), None)
        swarm = Swarm(proc, table, offset, output, int(leader[3]) if leader else None)
        _wait_heartbeats(swarm.gcs_url, [v.sysid for v in table], timeout)
        yield swarm
    finally:
        _stop(proc)


def sitl_fixture(vehicles: int = 3, speed: float = 1.0, scope: str = "module"):
    """A pytest fixture running a swarm of `vehicles` for the fixture's scope."""
    import pytest

    @pytest.fixture(scope=scope)
    def _swarm():
        with sitl(vehicles=vehicles, speed=speed) as s:
            yield s

    return _swarm


swarm = sitl_fixture(3)
