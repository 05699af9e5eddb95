"""`x4 formation --connect URL...`: the formation leader alone, against vehicles
of another process. `x4 sitl --vehicles 3` runs with no scenario (its own leader idle);
`x4 formation` reaches the vehicles on their GCS ports, learns their system ids from their
heartbeats, arms and takes them off, and the followers take their slots 3 m apart."""

import pathlib
import socket
import subprocess
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from pymavlink import mavutil  # noqa: E402
from formation_telemetry import wait_for_slots  # noqa: E402
from x4sitl import binary, interrupt, sitl  # noqa: E402


def _free_udp_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def test_x4_formation_flies_the_vehicles_of_another_process():
    with sitl(vehicles=3, speed=1.0) as swarm:
        gcs = mavutil.mavlink_connection(swarm.gcs_url, source_system=255, source_component=190)
        gcs.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
        cmd = [str(binary()), "formation", "--engage", "--port", str(_free_udp_port()),
               "--gcs", f"127.0.0.1:{swarm.vehicles[0].gcs_push}", "--connect",
               *[f"udpout:127.0.0.1:{v.gcs_bind}" for v in swarm.vehicles]]
        leader = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            worst = wait_for_slots(gcs, [1, 2, 3], 3.0, 45.0)
        finally:
            gcs.close()
            out = interrupt(leader)
    print(out)
    assert "is system 1" in out and "is system 3" in out, out
    tail = worst[-20:]
    print(f"x4 formation: every separation within {max(tail):.3f} m of 3 m over the last {len(tail)} samples")
    assert max(tail) <= 0.2
