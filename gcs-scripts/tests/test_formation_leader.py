"""The formation leader flies the chapter's section 7 through MAVLink alone.

`x4 sitl --vehicles 3 --scenario paper --speed 1`: the leader (system 250) arms the
vehicles, hands them to OFFBOARD, streams the formation, sets the wind and injects the
rotor-1 fault on follower 1 at t = 4 s. A pymavlink ground station on the GCS port
computes the pairwise separations from GLOBAL_POSITION_INT, paired by vehicle time: from 8 to
12 s their RMS error is at most 0.05 m for d = 3 m and none is off by more than 0.15 m, the
formation `x4 sim paper` flies headless (the leader computes at instants of vehicle time, so
the scheduling of datagrams does not show). `--scenario formation --vehicles 10`, over its
18 nearest-neighbour pairs, within 0.08 m RMS and 0.40 m at worst (the pairs deep in its
rows catch up after the staggered start).
"""

import itertools
import math
import pathlib
import socket
import sys
import time

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from pymavlink import mavutil  # noqa: E402
from formation_telemetry import instant, scenario_zero  # noqa: E402
from x4sitl import sitl  # noqa: E402

D = 3.0
# WGS-84 radii of curvature at the tangent plane's origin latitude, as the vehicles use
A = 6378137.0
E2 = 6.69437999014e-3


def _ned(lat0, lon0, m):
    """GLOBAL_POSITION_INT as north, east, down metres from (lat0, lon0)."""
    phi = math.radians(lat0)
    s = 1.0 - E2 * math.sin(phi) ** 2
    rn = A / math.sqrt(s)
    rm = A * (1.0 - E2) / s ** 1.5
    n = math.radians(m.lat * 1e-7 - lat0) * rm
    e = math.radians(m.lon * 1e-7 - lon0) * rn * math.cos(phi)
    return (n, e, -m.alt * 1e-3)


def _home_ned(lat0, lon0, h):
    """HOME_POSITION as north, east, down metres from (lat0, lon0)."""
    class G:
        lat, lon, alt = h.latitude, h.longitude, h.altitude
    return _ned(lat0, lon0, G)


def _neighbours(homes, n):
    """Nearest-neighbour pairs of the lattice, from where the vehicles stand on the ground
    (below their slots): neighbours stand at most d apart horizontally, the next ring well
    beyond 1.25·d; chosen before the flight, so a pair that drifts apart still counts."""
    return [(a, b) for a, b in itertools.combinations(range(1, n + 1), 2)
            if math.dist(homes[a][:2], homes[b][:2]) < 1.25 * D]


# (RMS, max) separation error from 8 to 12 s, m
LIMITS = {"paper": (0.05, 0.15), "formation": (0.08, 0.40)}


@pytest.mark.parametrize("n, scenario", [(3, "paper"), (10, "formation")])
def test_formation_through_mavlink_keeps_its_separations(n, scenario):
    with sitl(vehicles=n, speed=1.0, args=("--scenario", scenario)) as swarm:
        gcs = mavutil.mavlink_connection(swarm.gcs_url, source_system=255, source_component=190)
        # ten vehicles' GCS streams outrun Python now and then: room to queue them
        gcs.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
        try:
            t0 = scenario_zero(swarm.output, 15.0)
            homes = {}
            while len(homes) < n:
                m = gcs.recv_match(type="HOME_POSITION", blocking=True, timeout=5.0)
                assert m is not None, "no HOME_POSITION from every vehicle"
                if 1 <= m.get_srcSystem() <= n:
                    homes[m.get_srcSystem()] = m
            lat0, lon0 = homes[1].latitude * 1e-7, homes[1].longitude * 1e-7
            pairs = _neighbours({k: _home_ned(lat0, lon0, h) for k, h in homes.items()}, n)
            assert len(pairs) == {3: 3, 10: 18}[n], pairs
            by_time = {}  # 50 ms slot of time_boot_ms -> {sysid: NED}
            errors = []
            flight = []  # whether the sample is from 8-10 s (else 10-12 s)
            deadline = time.monotonic() + 30.0
            while time.monotonic() < deadline:
                m = gcs.recv_match(type="GLOBAL_POSITION_INT", blocking=True, timeout=1.0)
                if m is None:
                    continue
                sysid = m.get_srcSystem()
                if not 1 <= sysid <= n:
                    continue
                t = m.time_boot_ms * 1e-3 - t0
                if t > 12.0:
                    break
                if t < 8.0:
                    continue
                fixes = by_time.setdefault(instant(m.time_boot_ms), {})
                fixes[sysid] = _ned(lat0, lon0, m)
                if len(fixes) == n:
                    for a, b in pairs:
                        errors.append(math.dist(fixes[a], fixes[b]) - D)
                        flight.append(t < 10.0)
        finally:
            gcs.close()
    assert len(errors) >= len(pairs) * 30, f"only {len(errors)} separation samples after 8 s"
    rms = math.sqrt(sum(e * e for e in errors) / len(errors))
    worst = max(abs(e) for e in errors)
    during = [e for e, f in zip(errors, flight) if f]
    rms_early = math.sqrt(sum(e * e for e in during) / max(len(during), 1))
    print(f"{scenario}, {n} vehicles, {len(pairs)} pairs: separation error after 8 s: RMS {rms:.3f} m, max {worst:.3f} m over {len(errors)} samples "
          f"(8-10 s alone: RMS {rms_early:.3f} m)")
    rms_limit, max_limit = LIMITS[scenario]
    assert rms <= rms_limit, f"separation RMS error {rms:.3f} m > {rms_limit} m"
    assert worst <= max_limit, f"separation error {worst:.3f} m > {max_limit} m"
