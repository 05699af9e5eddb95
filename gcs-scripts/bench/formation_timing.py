"""Flies the chapter's `paper` formation over MAVLink N times and prints the distribution of
its separation errors, to see how much the MAVLink path's timing costs the formation.

    gcs-scripts/.venv/bin/python gcs-scripts/bench/formation_timing.py --runs 30
    gcs-scripts/.venv/bin/python gcs-scripts/bench/formation_timing.py --runs 30 --signed --load

Each run starts `x4 sitl --vehicles 3 --scenario paper --speed 1` (the binary of X4_BIN, or
target/release/x4), listens where ground stations do (14550 + offset) for LOCAL_POSITION_NED
(the formation leader asks 100 Hz of every vehicle's GCS link) and HOME_POSITION, puts every
vehicle in the shared world frame (home's geodetic place less home's local coordinates),
interpolates each vehicle's track at the same vehicle times (every 10 ms, by `time_boot_ms`,
so the instant a datagram arrives plays no part), and takes every pairwise distance's error
against d = 3 m from 8 s of scenario time to --until (12 s by default: the last 2 s of the
flight and the first 2 s of the hold after it). `--load` keeps the other core busy with a
CPU-bound process for the whole run; `--signed` flies a swarm signed with a fresh key.
"""

from __future__ import annotations

import argparse
import bisect
import math
import multiprocessing
import pathlib
import secrets
import socket
import statistics
import sys
import tempfile
import time

HERE = pathlib.Path(__file__).resolve()
sys.path.insert(0, str(HERE.parents[1]))

from pymavlink import mavutil  # noqa: E402
from formation_telemetry import ned, scenario_zero  # noqa: E402
from x4sitl import sitl  # noqa: E402

D = 3.0
N = 3
STEP = 0.01


def _spin(stop) -> None:
    """Keeps one core busy until `stop` is set."""
    x = 0
    while not stop.is_set():
        for _ in range(100_000):
            x = (x * 1103515245 + 12345) & 0xFFFFFFFF


def _at(track, t):
    """The track's position at vehicle time `t` (s), linearly interpolated; None outside."""
    times = track[0]
    k = bisect.bisect_left(times, t)
    if k == 0 or k >= len(times):
        return None
    t0, t1 = times[k - 1], times[k]
    if t1 - t0 > 0.05:
        return None
    w = (t - t0) / (t1 - t0)
    p0, p1 = track[1][k - 1], track[1][k]
    return tuple(a + w * (b - a) for a, b in zip(p0, p1))


def fly_once(signed: bool, start: float, until: float) -> dict:
    """One `paper` flight over MAVLink: its separation errors from `start` to `until` s."""
    args = ["--scenario", "paper"]
    key = None
    with tempfile.TemporaryDirectory() as tmp:
        if signed:
            key = secrets.token_bytes(32)
            path = pathlib.Path(tmp) / "swarm.key"
            path.write_text(key.hex() + "\n")
            args += ["--signing-key", str(path)]
        with sitl(vehicles=N, speed=1.0, args=args) as swarm:
            gcs = mavutil.mavlink_connection(swarm.gcs_url, source_system=255, source_component=190)
            gcs.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
            if key:
                gcs.setup_signing(key, sign_outgoing=True)
            try:
                t0 = scenario_zero(swarm.output, 20.0)
                homes, tracks = {}, {s: ([], []) for s in range(1, N + 1)}
                deadline = time.monotonic() + 40.0
                while time.monotonic() < deadline:
                    m = gcs.recv_match(type=["LOCAL_POSITION_NED", "HOME_POSITION"],
                                       blocking=True, timeout=1.0)
                    if m is None or not 1 <= m.get_srcSystem() <= N:
                        continue
                    s = m.get_srcSystem()
                    if m.get_type() == "HOME_POSITION":
                        homes[s] = m
                        continue
                    t = m.time_boot_ms * 1e-3 - t0
                    if t > until + 0.1:
                        break
                    times, points = tracks[s]
                    if t >= start - 0.1 and (not times or t > times[-1]):
                        times.append(t)
                        points.append((m.x, m.y, m.z))
            finally:
                gcs.close()
    if len(homes) < N:
        raise RuntimeError(f"HOME_POSITION from {sorted(homes)} only")
    lat0, lon0 = homes[1].latitude * 1e-7, homes[1].longitude * 1e-7
    origin = {}
    for s, h in homes.items():
        n, e, d = ned(lat0, lon0, h.latitude * 1e-7, h.longitude * 1e-7, h.altitude * 1e-3)
        origin[s] = (n - h.x, e - h.y, d - h.z)
    pairs = [(1, 2), (1, 3), (2, 3)]
    errors = {p: [] for p in pairs}
    k = 0
    while start + k * STEP <= until:
        t = start + k * STEP
        k += 1
        at = {s: _at(tracks[s], t) for s in tracks}
        if any(p is None for p in at.values()):
            continue
        world = {s: tuple(o + p for o, p in zip(origin[s], at[s])) for s in at}
        for a, b in pairs:
            errors[(a, b)].append(math.dist(world[a], world[b]) - D)
    every = [e for p in pairs for e in errors[p]]
    if len(every) < len(pairs) * 100:
        raise RuntimeError(f"only {len(every)} separation samples")
    return {
        "rms": math.sqrt(sum(e * e for e in every) / len(every)),
        "max": max(abs(e) for e in every),
        "pairs_rms": [math.sqrt(sum(e * e for e in errors[p]) / len(errors[p])) for p in pairs],
        "samples": len(every),
    }


def _describe(xs) -> str:
    xs = sorted(xs)
    return (f"min {xs[0]:.3f}  median {statistics.median(xs):.3f}  "
            f"p90 {xs[int(0.9 * (len(xs) - 1))]:.3f}  max {xs[-1]:.3f} m")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--signed", action="store_true", help="a signed swarm")
    ap.add_argument("--load", action="store_true", help="keep the other core busy")
    ap.add_argument("--start", type=float, default=8.0, help="scenario time the window opens, s")
    ap.add_argument("--until", type=float, default=12.0, help="scenario time it closes, s")
    ap.add_argument("--rms-limit", type=float, default=0.05)
    ap.add_argument("--max-limit", type=float, default=0.15)
    a = ap.parse_args()
    stop = multiprocessing.Event()
    spinner = None
    if a.load:
        spinner = multiprocessing.Process(target=_spin, args=(stop,), daemon=True)
        spinner.start()
    results = []
    try:
        for i in range(a.runs):
            r = fly_once(a.signed, a.start, a.until)
            results.append(r)
            pr = " / ".join(f"{x:.3f}" for x in r["pairs_rms"])
            print(f"run {i + 1:>3}: RMS {r['rms']:.3f} m (pairs {pr}), max {r['max']:.3f} m",
                  flush=True)
    finally:
        stop.set()
        if spinner:
            spinner.join(5)
    kind = ("signed" if a.signed else "unsigned") + (", other core busy" if a.load else "")
    print(f"paper over MAVLink, {kind}, {len(results)} runs, separation error "
          f"{a.start:g}-{a.until:g} s:")
    print("  RMS: " + _describe([r["rms"] for r in results]))
    print("  max: " + _describe([r["max"] for r in results]))
    bad = [i + 1 for i, r in enumerate(results)
           if r["rms"] > a.rms_limit or r["max"] > a.max_limit]
    print(f"  runs over RMS {a.rms_limit} m or max {a.max_limit} m: {bad or 'none'}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
