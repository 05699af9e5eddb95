"""Fly every vehicle of `x4 sitl` with MAVSDK 4.x (the native `mavsdk` package).

    cargo run --release -- sitl &            # three vehicles, API links pushing to 14540..14542
    gcs-scripts/.venv/bin/python gcs-scripts/mavsdk_demo.py --vehicles 3

Each vehicle gets its own Mavsdk instance listening on its own API port (PX4's 14540+i), in
its own thread: arm, take off to MIS_TAKEOFF_ALT, fly 3 m north in OFFBOARD and hold, land,
and wait for the auto-disarm. `fly()` returns what it measured, so tests can assert on it.
"""

from __future__ import annotations

import argparse
import math
import threading
import time

from mavsdk import ComponentType, Configuration, Mavsdk
from mavsdk.plugins.action import Action
from mavsdk.plugins.offboard import Offboard, PositionNedYaw
from mavsdk.plugins.telemetry import FlightMode, LandedState, Telemetry


def wait_for(predicate, timeout: float, what: str, period: float = 0.05):
    """Polls `predicate` until true; raises TimeoutError naming `what`."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(period)
    raise TimeoutError(f"timed out after {timeout} s waiting for {what}")


def fly(url: str, north: float = 3.0, hold_s: float = 2.0, log=print) -> dict:
    """Connects to the vehicle pushing to `url` and flies the demo; returns measurements."""
    m: dict = {}
    mavsdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    try:
        t0 = time.monotonic()
        mavsdk.add_any_connection(url)
        system = mavsdk.first_autopilot(10.0)
        if system is None:
            raise TimeoutError(f"no autopilot on {url}")
        m["discovered_s"] = time.monotonic() - t0
        telemetry, action, offboard = Telemetry(system), Action(system), Offboard(system)
        wait_for(lambda: telemetry.health_all_ok(), 10.0, "health all OK (home position set)")
        m["health_ok_s"] = time.monotonic() - t0
        wait_for(lambda: telemetry.flight_mode() == FlightMode.HOLD, 5.0, "HOLD on the ground")
        m["mode_on_ground"] = telemetry.flight_mode().name
        target_alt = action.get_takeoff_altitude()
        m["takeoff_altitude_param"] = target_alt
        action.arm()
        wait_for(lambda: telemetry.armed(), 3.0, "armed")
        action.takeoff()
        log(f"{url}: taking off to {target_alt} m")
        wait_for(lambda: telemetry.landed_state() == LandedState.IN_AIR
                 and telemetry.flight_mode() == FlightMode.HOLD, 30.0, "take-off complete")
        time.sleep(1.0)
        m["takeoff_altitude"] = telemetry.position().relative_altitude_m
        start = telemetry.position_velocity_ned().position
        target = (start.north_m + north, start.east_m, -target_alt)
        offboard.set_position_ned(PositionNedYaw(target[0], target[1], target[2], 0.0))
        offboard.start()
        wait_for(lambda: telemetry.flight_mode() == FlightMode.OFFBOARD, 3.0, "OFFBOARD")

        def error():
            p = telemetry.position_velocity_ned().position
            return math.dist((p.north_m, p.east_m, p.down_m), target)

        wait_for(lambda: error() < 0.2, 40.0, f"the offboard target {north} m north")
        m["offboard_reached_s"] = time.monotonic() - t0
        worst = 0.0
        end = time.monotonic() + hold_s
        while time.monotonic() < end:
            worst = max(worst, error())
            time.sleep(0.05)
        m["offboard_hold_max_error"] = worst
        offboard.stop()
        action.land()
        log(f"{url}: landing")
        wait_for(lambda: telemetry.landed_state() == LandedState.ON_GROUND, 40.0, "touchdown")
        wait_for(lambda: not telemetry.armed(), 10.0, "auto-disarm")
        m["disarmed"] = True
        m["total_s"] = time.monotonic() - t0
        return m
    finally:
        mavsdk.destroy()


def fly_all(urls, log=print) -> list:
    """Flies every vehicle at once, one thread each; returns their measurements in order."""
    results: list = [None] * len(urls)
    errors: list = [None] * len(urls)

    def run(i, url):
        try:
            results[i] = fly(url, log=log)
        except Exception as e:  # reported below, per vehicle
            errors[i] = e

    threads = [threading.Thread(target=run, args=(i, u)) for i, u in enumerate(urls)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for i, e in enumerate(errors):
        if e is not None:
            raise RuntimeError(f"vehicle on {urls[i]}: {e}") from e
    return results


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--vehicles", type=int, default=3)
    ap.add_argument("--port-offset", type=int, default=0, help="the --port-offset x4 sitl was started with")
    a = ap.parse_args()
    if a.vehicles > 10:
        # from system id 10 on every API link pushes to 14549: one port, one Mavsdk for them all
        ap.error("--vehicles above 10: systems 10 and up share 14549, so one Mavsdk per vehicle cannot listen")
    urls = [f"udpin://0.0.0.0:{14540 + a.port_offset + i}" for i in range(a.vehicles)]
    for url, r in zip(urls, fly_all(urls)):
        print(url, r)


if __name__ == "__main__":
    main()
