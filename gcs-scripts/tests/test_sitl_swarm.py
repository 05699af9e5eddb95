"""A 20-vehicle swarm: distinct ports, and every vehicle answers within 5 s."""

import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from pymavlink import mavutil  # noqa: E402
from x4sitl import sitl  # noqa: E402


def test_twenty_vehicles_start_on_distinct_ports_and_all_heartbeat():
    t0 = time.monotonic()
    with sitl(vehicles=20, timeout=5.0) as swarm:
        started = time.monotonic() - t0
        ports = [p for v in swarm.vehicles for p in (v.api_bind, v.gcs_bind)]
        assert len(set(ports)) == 40
        assert sorted(v.sysid for v in swarm.vehicles) == list(range(1, 21))
        # every vehicle also answers on its own GCS port
        for v in swarm.vehicles:
            c = mavutil.mavlink_connection(v.pymavlink_url, source_system=255)
            c.mav.heartbeat_send(6, 8, 0, 0, 0)
            hb = c.recv_match(type="HEARTBEAT", blocking=True, timeout=5)
            c.close()
            assert hb is not None and hb.get_srcSystem() == v.sysid
    print(f"20 vehicles heartbeating {started:.2f} s after start")
