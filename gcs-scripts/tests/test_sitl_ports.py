"""Twelve vehicles on PX4's ports: the API links of system id 10 and up all push to 14549, so
the ground stations' 14550 hears every vehicle once (its GCS link), and one MAVSDK on 14549
sees systems 10-12 as several systems on one connection and flies one of them.

Uncapped, system id 11 would push its API link to 14540+10 = 14550: a ground station there
would hear that vehicle twice, once from its API bind port 14590.
"""

import pathlib
import socket
import sys
import time
from collections import Counter, defaultdict

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from x4sitl import sitl  # noqa: E402  (first: it selects pymavlink's MAVLink 2 dialect)

from pymavlink import mavutil  # noqa: E402

from mavsdk import ComponentType, Configuration, Mavsdk  # noqa: E402
from mavsdk.plugins.action import Action  # noqa: E402
from mavsdk.plugins.telemetry import FlightMode, LandedState, Telemetry  # noqa: E402

VEHICLES = 12
HOST = "127.0.0.1"


def wait_for(predicate, timeout: float, what: str, period: float = 0.05) -> float:
    """Polls `predicate` until true; the seconds it took. Raises TimeoutError naming `what`."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if predicate():
            return time.monotonic() - t0
        time.sleep(period)
    raise TimeoutError(f"timed out after {timeout} s waiting for {what}")


def listen_on_gcs_port(port: int, expected: set, heartbeats: int, timeout: float):
    """Listens on `HOST`:`port` until every source port in `expected` has sent `heartbeats`
    HEARTBEATs, so every link pushing there had as many 1 Hz periods to be heard. Returns
    {source port: Counter of (system id, message name)}, with a datagram that did not parse
    counted as (None, None), and the seconds listened."""
    heard = defaultdict(Counter)
    beats = Counter()
    parsers = {}
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        s.bind((HOST, port))
        s.settimeout(0.2)
        t0 = time.monotonic()
        while any(beats[p] < heartbeats for p in expected):
            if time.monotonic() - t0 > timeout:
                raise TimeoutError(f"not every link heartbeated {heartbeats} times in {timeout} s: "
                                   f"{dict(beats)}")
            try:
                data, (host, source) = s.recvfrom(65535)
            except socket.timeout:
                continue
            assert host == HOST, host
            mav = parsers.setdefault(source, mavutil.mavlink.MAVLink(None, srcSystem=254))
            msgs = mav.parse_buffer(data) or []
            for m in msgs:
                heard[source][(m.get_srcSystem(), m.get_type())] += 1
                beats[source] += m.get_type() == "HEARTBEAT"
            if not msgs:
                heard[source][(None, None)] += 1
        return dict(heard), time.monotonic() - t0
    finally:
        s.close()


def test_gcs_port_hears_one_link_per_vehicle_and_mavsdk_on_14549_flies_system_11():
    with sitl(vehicles=VEHICLES) as swarm:
        off = swarm.port_offset
        v = swarm.vehicles

        # the start-up table (parsed by x4sitl): PX4's places, API pushes capped at 14549
        assert [x.sysid for x in v] == list(range(1, VEHICLES + 1))
        assert [x.api_bind - off for x in v] == list(range(14580, 14592))
        assert [x.gcs_bind - off for x in v] == list(range(18570, 18582))
        assert [x.api_push - off for x in v] == [*range(14540, 14550), 14549, 14549]
        assert {x.gcs_push - off for x in v} == {14550}
        hints = [line for line in swarm.output if f"shared by systems 10-{VEHICLES}" in line]
        assert [h.split(":")[0].strip() for h in hints] == ["vehicle 10", "vehicle 11", "vehicle 12"]
        assert all(f"udpin://0.0.0.0:{14549 + off}" in h for h in hints)

        # (a) the ground stations' port: every vehicle's GCS link, each with its own system id,
        # and the formation leader; nothing from an API bind port
        gcs_links = {18570 + off + i: i + 1 for i in range(VEHICLES)}
        leader = swarm.leader_port
        assert leader == 14530 + off
        heard, listened = listen_on_gcs_port(14550 + off, {*gcs_links, leader}, 3, 20.0)
        print(f"14550+{off}: listened {listened:.2f} s; datagram sources "
              + ", ".join(f"{p}: {sum(c.values())} msgs" for p, c in sorted(heard.items())))
        api_binds = {14580 + off + i for i in range(VEHICLES)}
        assert not api_binds & heard.keys(), sorted(api_binds & heard.keys())
        assert heard.keys() == {*gcs_links, leader}
        for port, sysid in gcs_links.items():
            assert {k[0] for k in heard[port]} == {sysid}, (port, heard[port])
            assert heard[port][(sysid, "HEARTBEAT")] >= 3, (port, heard[port])
        assert {k[0] for k in heard[leader]} == {250}

        # (b) one MAVSDK where system id 10 and up push their API link
        sdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
        try:
            sdk.add_any_connection(f"udpin://0.0.0.0:{14549 + off}")
            found: dict = {}

            def autopilots():
                found.update({s.get_system_id(): s for s in sdk.get_systems()
                              if s.has_autopilot() and s.get_system_id() not in found})
                return {10, 11, 12} <= found.keys()

            discovered = wait_for(autopilots, 15.0, "systems 10, 11 and 12 on one connection",
                                  period=0.2)
            print(f"MAVSDK on 14549+{off}: systems {sorted(found)} after {discovered:.2f} s")
            assert sorted(found) == [10, 11, 12]

            telemetry, action = Telemetry(found[11]), Action(found[11])
            others = {k: Telemetry(found[k]) for k in (10, 12)}
            t0 = time.monotonic()
            wait_for(telemetry.health_all_ok, 15.0, "system 11: health all OK (home set)")
            wait_for(lambda: telemetry.flight_mode() == FlightMode.HOLD, 10.0, "HOLD on the ground")
            target = action.get_takeoff_altitude()
            action.arm()
            wait_for(telemetry.armed, 5.0, "system 11 armed")
            action.takeoff()
            climbed = wait_for(lambda: telemetry.landed_state() == LandedState.IN_AIR
                               and telemetry.flight_mode() == FlightMode.HOLD
                               and abs(telemetry.position().relative_altitude_m - target) < 0.15,
                               40.0, f"system 11 hovering at {target} m")
            altitude = telemetry.position().relative_altitude_m
            print(f"system 11 hovering at {altitude:.2f} m ({climbed:.1f} s after take-off; "
                  f"MIS_TAKEOFF_ALT {target:.2f} m)")
            assert 2.0 <= target <= 10.0 and abs(altitude - target) < 0.3
            # the others on the same connection stayed on the ground, disarmed
            for k, t in others.items():
                wait_for(lambda t=t: t.landed_state() == LandedState.ON_GROUND, 10.0,
                         f"system {k}'s landed state")
                assert not t.armed(), k
                assert abs(t.position().relative_altitude_m) < 0.2, k
            action.land()
            landed = wait_for(lambda: telemetry.landed_state() == LandedState.ON_GROUND,
                              60.0, "system 11 touchdown")
            wait_for(lambda: not telemetry.armed(), 15.0, "system 11 auto-disarm")
            assert abs(telemetry.position().relative_altitude_m) < 0.2
            print(f"system 11 landed {landed:.1f} s after LAND; flight "
                  f"{time.monotonic() - t0:.1f} s in all")
            # still the same three systems on 14549, tens of seconds later
            assert sorted(s.get_system_id() for s in sdk.get_systems()) == [10, 11, 12]
        finally:
            sdk.destroy()
