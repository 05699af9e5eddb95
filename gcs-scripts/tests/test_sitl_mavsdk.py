"""MAVSDK 4.1.0 flies three `x4 sitl` vehicles at once, each on its own API port."""

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

import mavsdk_demo  # noqa: E402
from x4sitl import sitl  # noqa: E402


def test_mavsdk_flies_three_vehicles_at_once():
    with sitl(vehicles=3) as swarm:
        urls = [v.mavsdk_url for v in swarm.vehicles]
        assert len(set(urls)) == 3
        results = mavsdk_demo.fly_all(urls)
    for url, r in zip(urls, results):
        print(url, r)
        assert r["discovered_s"] < 5.0, r
        assert r["health_ok_s"] < 10.0, r
        assert r["mode_on_ground"] == "HOLD", r
        assert abs(r["takeoff_altitude"] - r["takeoff_altitude_param"]) < 0.3, r
        assert r["offboard_hold_max_error"] < 0.2, r
        assert r["disarmed"], r
