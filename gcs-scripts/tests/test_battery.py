"""The flight pack as a MAVSDK-Python (`mavsdk-grpc` 4.0.5) user of PX4 SITL sees it: a full
pack read by `telemetry.battery()`, drained fast with SIM_BAT_DRAIN, and the low-battery
failsafe COM_LOW_BAT_ACT 3 returning at BAT_CRIT_THR and landing at BAT_EMERGEN_THR, with
PX4's warnings on the way down.

The flight is `px4_battery.py` run by `flight_runner.fly`. Times are the
vehicle's, so the swarm runs at `--speed 4`.
"""

import os
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(HERE))

from flight_runner import fly  # noqa: E402
from x4sitl import sitl  # noqa: E402

SPEED = 4
# its mavsdk_server's own gRPC port, away from the other flight tests'
GRPC_PORT = 53000 + (os.getpid() % 300)


def test_a_low_battery_returns_at_the_critical_level_and_lands_at_the_emergency_one(tmp_path):
    with sitl(vehicles=1, speed=SPEED) as swarm:
        r = fly("px4_battery.py", "low-battery", swarm.vehicles[0].mavsdk_url, tmp_path, 180, GRPC_PORT)
    # a full 6S pack: 25.2 V at rest, 100 %
    assert r["start_pct"] > 99.0, r
    assert abs(r["start_v"] - 25.2) < 0.2, r
    # PX4's warning levels
    for name, level in {"BAT_LOW_THR": 0.15, "BAT_CRIT_THR": 0.07, "BAT_EMERGEN_THR": 0.05}.items():
        assert abs(r["thresholds"][name] - level) < 1e-6, r
    # the charge only fell, and the voltage sagged with it
    samples = r["battery"]  # (vehicle time, %, V, mode), at 10 Hz of wall time: 0.4 s apart
    pcts = [s[1] for s in samples]
    assert all(b <= a + 0.5 for a, b in zip(pcts, pcts[1:])), pcts
    assert samples[-1][2] < samples[0][2] - 1.5, (samples[0], samples[-1])

    def first_in(mode):
        return next(s for s in samples if s[3] == mode)

    # the return came as the charge crossed 7 %, the landing as it crossed 5 % (1 % is
    # 1.2 s of this drain, three samples)
    print("RTL at", first_in("RETURN_TO_LAUNCH"), "LAND at", first_in("LAND"))
    assert 6.0 <= first_in("RETURN_TO_LAUNCH")[1] <= 7.0, first_in("RETURN_TO_LAUNCH")
    assert r["end_mode"] == "LAND", r
    assert 4.0 <= first_in("LAND")[1] <= 5.0, first_in("LAND")
    # and disarmed on the ground
    assert r.get("disarmed"), r
    texts = r["texts"]
    assert any(t.startswith("Low battery level") and "return advised" in t for t in texts), texts
    assert any(t.startswith("Critical battery level") and "returning to launch" in t for t in texts), texts
    assert any(t.startswith("Emergency battery level") and "landing" in t for t in texts), texts
