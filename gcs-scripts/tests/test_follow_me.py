"""PX4's Follow Target as a MAVSDK-Python (`mavsdk-grpc` 4.0.5, asyncio) user sees it on
`x4 sitl`: `follow_me.set_config` sets the FLW_TGT_* parameters, `start()` switches to
PX4's AUTO.FOLLOW_TARGET (MAVSDK's FOLLOW_ME), and with a target walking north at 1 m/s sent
by `set_target_location` the vehicle keeps its configured 8 m on the target's right (follow
angle 90 deg) at 10 m above home; `stop()` returns to Hold.

The flight is `px4_flights.py follow` in a process group of its own (see test_px4_speeds);
times are the vehicle's, so the swarm runs at `--speed 4`.
"""

import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE / "tests"))

from test_px4_speeds import SPEED, _fly  # noqa: E402
from x4sitl import sitl  # noqa: E402


def test_follow_me_keeps_8_m_on_the_right_of_a_target_walking_at_1_m_s(tmp_path):
    with sitl(vehicles=1, speed=SPEED) as swarm:
        r = _fly("follow", swarm.vehicles[0].mavsdk_url, tmp_path, timeout=150)
    assert r.get("started"), r
    params = r["params"]
    for name, value in (("FLW_TGT_DST", 8.0), ("FLW_TGT_HT", 10.0), ("FLW_TGT_FA", 90.0),
                        ("FLW_TGT_MAX_VEL", 5.0), ("FLW_TGT_RS", 0.1), ("FLW_TGT_ALT_M", 0)):
        assert abs(params[name] - value) < 1e-6, r
    assert r["mode_in_follow"] == "FOLLOW_ME", r
    # 20 s of position samples after 25 s of settling (MAVSDK's 20 Hz is 5 Hz of vehicle time
    # at --speed 4)
    assert r["samples"] >= 90, r
    assert r["distance_max_error_m"] <= 1.0, r
    assert r["distance_rms_error_m"] <= 0.5, r
    # 1 m across at 8 m is 7 deg
    assert r["angle_max_error_deg"] <= 7.0, r
    assert 9.0 <= r["rel_alt_min_m"] and r["rel_alt_max_m"] <= 11.0, r
    assert abs(r["speed_median_m_s"] - 1.0) < 0.15, r
    assert r["mode_at_end"] == "FOLLOW_ME", r
    assert r["mode_after_stop"] == "HOLD", r
    assert r.get("landed"), r
