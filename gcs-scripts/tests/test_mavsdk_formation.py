"""mavsdk_formation.py against `x4 sitl --vehicles 3`: MAVSDK flies the leader
vehicle through a 4-waypoint mission; the followers, streamed by the formation leader
around its measured position, keep every separation within 0.3 m RMS of d = 3 m.
This test holds them to 0.05 m: the formation leader feeds the leader vehicle's own
trajectory-setpoint acceleration (its POSITION_TARGET_LOCAL_NED) forward to the followers;
without it they lagged its starts and stops by half a metre (0.21 m RMS)."""

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from formation_telemetry import rms  # noqa: E402
from mavsdk_formation import fly  # noqa: E402
from x4sitl import sitl  # noqa: E402


def test_followers_keep_their_slots_while_mavsdk_flies_the_leaders_mission():
    with sitl(vehicles=3, speed=1.0) as swarm:
        m = fly(3, swarm.port_offset, log=print)
    assert m["finished"], "the leader vehicle's mission did not finish"
    errors = m["errors"]
    assert len(errors) >= 3 * 50, f"only {len(errors)} separation samples"
    e = rms(errors)
    print(f"mission {m['duration_s']:.1f} s: separation RMS error {e:.3f} m, "
          f"max {max(abs(x) for x in errors):.3f} m")
    assert e <= 0.05, f"separation RMS error {e:.3f} m > 0.05 m while the leader flew its mission"
