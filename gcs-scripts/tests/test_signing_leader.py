"""A signed formation: with `x4 sitl --signing-key FILE --scenario paper` the formation
leader (system 250) signs everything it sends with the swarm's key and reads only signed
frames, so the vehicles accept its setpoints and it their telemetry. A pymavlink ground
station with `setup_signing(key)` (which rejects anything unsigned or badly signed) sees
the leader's signed heartbeat and the three vehicles flying their slots: from 8 to 12 s of
scenario time the pairwise separations' RMS error is at most 0.08 m for d = 3 m and none is
off by more than 0.25 m. Measured: RMS 0.015-0.023 m, max 0.040-0.056 m in 30 runs in a row
(the other core busy or not); 0.053 m, max 0.21 m once in 15 with both cores saturated by
compilers, when signing every frame makes datagrams wait longest."""

import math
import pathlib
import socket
import sys
import time

HERE = pathlib.Path(__file__).resolve()
sys.path.insert(0, str(HERE.parents[1]))
sys.path.insert(0, str(HERE.parent))

from pymavlink import mavutil  # noqa: E402
from formation_telemetry import instant, scenario_zero  # noqa: E402
from test_formation_leader import D, _home_ned, _ned, _neighbours  # noqa: E402
from x4sitl import sitl  # noqa: E402

KEY = bytes(range(32))
N = 3


def _separation_errors(samples, pairs):
    """Each pair's distance minus d at every instant all N vehicles reported."""
    at = {}
    for slot, sysid, ned in samples:
        at.setdefault(slot, {})[sysid] = ned
    return [math.dist(f[a], f[b]) - D for f in at.values() if len(f) == N for a, b in pairs]


def test_a_signed_swarm_flies_its_formation(tmp_path):
    key_file = tmp_path / "swarm.key"
    key_file.write_text(KEY.hex() + "\n")
    args = ("--signing-key", key_file, "--scenario", "paper")
    with sitl(vehicles=N, speed=1.0, args=args) as swarm:
        gcs = mavutil.mavlink_connection(swarm.gcs_url, source_system=255, source_component=190)
        gcs.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
        gcs.setup_signing(KEY, sign_outgoing=True)
        try:
            t0 = scenario_zero(swarm.output, 15.0)
            homes, leader_beat = {}, None
            deadline = time.monotonic() + 8.0
            while (len(homes) < N or leader_beat is None) and time.monotonic() < deadline:
                m = gcs.recv_match(type=["HOME_POSITION", "HEARTBEAT"], blocking=True, timeout=1.0)
                if m is None:
                    continue
                if m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 250:
                    leader_beat = m
                elif m.get_type() == "HOME_POSITION" and 1 <= m.get_srcSystem() <= N:
                    homes[m.get_srcSystem()] = m
            assert leader_beat is not None and leader_beat._signed, "no signed leader heartbeat"
            assert len(homes) == N, f"HOME_POSITION from {sorted(homes)} only"
            lat0, lon0 = homes[1].latitude * 1e-7, homes[1].longitude * 1e-7
            pairs = _neighbours({k: _home_ned(lat0, lon0, h) for k, h in homes.items()}, N)
            assert len(pairs) == 3, pairs
            samples = []  # (50 ms slot, sysid, NED) from 8 to 12 s of scenario time
            deadline = time.monotonic() + 25.0
            while time.monotonic() < deadline:
                m = gcs.recv_match(type="GLOBAL_POSITION_INT", blocking=True, timeout=1.0)
                if m is None or not 1 <= m.get_srcSystem() <= N:
                    continue
                assert m._signed
                t = m.time_boot_ms * 1e-3 - t0
                if t > 12.0:
                    break
                if t >= 8.0:
                    samples.append((instant(m.time_boot_ms), m.get_srcSystem(), _ned(lat0, lon0, m)))
        finally:
            gcs.close()
    errors = _separation_errors(samples, pairs)
    assert len(errors) >= len(pairs) * 30, f"only {len(errors)} separation samples after 8 s"
    worst = max(abs(e) for e in errors)
    rms = math.sqrt(sum(e * e for e in errors) / len(errors))
    print(f"signed swarm, paper, {N} vehicles: separation error 8-12 s: RMS {rms:.3f} m, "
          f"max {worst:.3f} m over {len(errors)} samples")
    assert rms <= 0.08, f"separation RMS error {rms:.3f} m > 0.08 m"
    assert worst <= 0.25, f"separation error {worst:.3f} m > 0.25 m"
