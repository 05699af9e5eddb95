"""Formation geometry from MAVLink telemetry, for the formation scripts and their tests.

Positions are north, east, down metres from a reference latitude/longitude on WGS-84 radii
of curvature, as the vehicles compute them; separations are the distances between those.
"""

from __future__ import annotations

import itertools
import math
import re
import time
from typing import Dict, Iterable, List, Sequence, Tuple

# WGS-84
A = 6378137.0
E2 = 6.69437999014e-3
LEADER_SYSTEM, LEADER_COMPONENT = 250, 191
# The formation leader's commands (docs/formation-leader.md): MAV_CMD_USER_1..5
ENGAGE, DISENGAGE, REASSIGN_LEADER, ADD_VEHICLE, REMOVE_VEHICLE = range(31010, 31015)

Ned = Tuple[float, float, float]


def ned(lat0: float, lon0: float, lat_deg: float, lon_deg: float, alt_m: float) -> Ned:
    """(lat, lon, alt) as north, east, down metres from (lat0, lon0) at altitude 0."""
    phi = math.radians(lat0)
    s = 1.0 - E2 * math.sin(phi) ** 2
    rn = A / math.sqrt(s)
    rm = A * (1.0 - E2) / s ** 1.5
    return (math.radians(lat_deg - lat0) * rm,
            math.radians(lon_deg - lon0) * rn * math.cos(phi),
            -alt_m)


def ned_of_global(lat0: float, lon0: float, m) -> Ned:
    """A GLOBAL_POSITION_INT as NED metres from (lat0, lon0)."""
    return ned(lat0, lon0, m.lat * 1e-7, m.lon * 1e-7, m.alt * 1e-3)


def instant(time_boot_ms: int) -> int:
    """The 50 ms slot of a vehicle time: the vehicles step in lockstep and stream at 10 Hz
    on the GCS link, but a loaded machine can publish one vehicle's sample a step or two
    after another's; within a slot they are the same instant (2 mm apart at 2 m/s)."""
    return (time_boot_ms + 25) // 50


def pairs(ids: Iterable[int]) -> List[Tuple[int, int]]:
    """Every pair of the ids, in order."""
    return list(itertools.combinations(sorted(ids), 2))


def separations(fixes: Dict[int, Ned]) -> Dict[Tuple[int, int], float]:
    """Distance of every pair of `fixes` (sysid -> NED)."""
    return {(a, b): math.dist(fixes[a], fixes[b]) for a, b in pairs(fixes)}


def rms(errors: Sequence[float]) -> float:
    """Root mean square of `errors` (0 for none)."""
    return math.sqrt(sum(e * e for e in errors) / len(errors)) if errors else 0.0


def leader_command(conn, command: int, param1: float = 0.0) -> None:
    """COMMAND_LONG `command` to the formation leader over pymavlink connection `conn`."""
    nan = float("nan")
    conn.mav.command_long_send(LEADER_SYSTEM, LEADER_COMPONENT, command, 0,
                               param1, nan, nan, nan, nan, nan, nan)


T0 = re.compile(r"scenario time 0 = vehicle time ([0-9.]+) s")


def scenario_zero(output: List[str], timeout: float) -> float:
    """Vehicle time (s) of scenario time 0, from the lines `x4 sitl --scenario` printed."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        for line in list(output):
            m = T0.search(line)
            if m:
                return float(m[1])
        time.sleep(0.05)
    raise AssertionError("the leader never armed every vehicle:\n" + "\n".join(output))


def wait_for_slots(gcs, ids: Sequence[int], spacing: float, timeout: float,
                   within: float = 0.1, hold_s: float = 2.0) -> List[float]:
    """Reads GLOBAL_POSITION_INT from pymavlink connection `gcs` until every pair of the
    vehicles `ids`, all above 1.5 m, has stayed within `within` of `spacing` for `hold_s`; returns the worst separation error of every sample (the last ones
    are the settled formation). Raises AssertionError if that never happens."""
    home = gcs.recv_match(type="HOME_POSITION", blocking=True, timeout=5.0)
    assert home is not None, "no HOME_POSITION"
    lat0, lon0 = home.latitude * 1e-7, home.longitude * 1e-7
    by_time: Dict[int, Dict[int, Ned]] = {}
    alt: Dict[int, float] = {}
    worst: List[float] = []
    settled_at = None
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        m = gcs.recv_match(type="GLOBAL_POSITION_INT", blocking=True, timeout=1.0)
        if m is None or m.get_srcSystem() not in ids:
            continue
        alt[m.get_srcSystem()] = m.relative_alt * 1e-3
        fixes = by_time.setdefault(instant(m.time_boot_ms), {})
        fixes[m.get_srcSystem()] = ned_of_global(lat0, lon0, m)
        if len(fixes) == len(ids) and len(alt) == len(ids) and min(alt.values()) > 1.5:
            e = max(abs(d - spacing) for d in separations(fixes).values())
            worst.append(e)
            if e > within:
                settled_at = None
            elif settled_at is None:
                settled_at = time.monotonic()
            if settled_at is not None and time.monotonic() > settled_at + hold_s:
                return worst
    raise AssertionError(f"the followers never took their slots; last errors {worst[-5:]}")
