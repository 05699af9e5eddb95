"""Soak: a swarm of `x4 sitl` with ground stations attached, for a long time, watching its
memory, its late steps and its slips.

    gcs-scripts/.venv/bin/python gcs-scripts/bench/soak.py                  # 100 vehicles, 30 min
    gcs-scripts/.venv/bin/python gcs-scripts/bench/soak.py --minutes 1 --every 5

Starts `x4 sitl --vehicles N` (the binary of X4_BIN, or target/release/x4) on free ports and
attaches what a ground-control workflow attaches: one ground station where every vehicle's
GCS link pushes (PX4's 14550), heartbeating to every vehicle at 1 Hz as QGroundControl does,
and a listener on every API port (14540 + i, 14549 from system id 10 on), each draining
everything the vehicles send. Every `--every` seconds it prints the process's resident memory
(VmRSS), the steps simulated so far, the late steps and the slips the simulation reports, and
the datagrams the ground stations took in; at the end, the memory's growth after the warm-up
(the first sample at or after `--warmup` seconds) as a table and, with `--json`, as a file.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import re
import socket
import sys
import threading
import time
from dataclasses import asdict, dataclass

HERE = pathlib.Path(__file__).resolve()
sys.path.insert(0, str(HERE.parents[1]))

from pymavlink.dialects.v20 import common as mavlink2  # noqa: E402
from x4sitl import sitl  # noqa: E402

RATE = re.compile(r"^sim t = ([\d.]+) s, real-time factor ([\d.]+) .*?, (\d+) slips, (\d+) late steps")
FINAL = re.compile(r"^physics: (\d+) steps, (\d+) late \(([\d.]+) %\), (\d+) slips")


@dataclass
class Sample:
    """One look at the running swarm."""

    wall_s: float
    rss_mb: float
    sim_s: float
    late_steps: int
    slips: int
    datagrams: int


class GroundStations:
    """Sockets bound where the vehicles push (GCS and API links), drained by one thread; the
    GCS socket heartbeats to every vehicle's GCS port once a second, as a ground station does."""

    def __init__(self, swarm):
        self.datagrams = 0
        self._stop = threading.Event()
        ports = {swarm.vehicles[0].gcs_push} | {v.api_push for v in swarm.vehicles}
        self._socks = []
        for port in sorted(ports):
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            s.bind(("127.0.0.1", port))
            s.settimeout(0.0)
            self._socks.append(s)
        self._gcs = self._socks[sorted(ports).index(swarm.vehicles[0].gcs_push)]
        self._targets = [("127.0.0.1", v.gcs_bind) for v in swarm.vehicles]
        self._mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        import selectors

        sel = selectors.DefaultSelector()
        for s in self._socks:
            sel.register(s, selectors.EVENT_READ)
        next_beat = 0.0
        while not self._stop.is_set():
            now = time.monotonic()
            if now >= next_beat:
                beat = self._mav.heartbeat_encode(6, 8, 0, 0, 4).pack(self._mav)  # GCS, invalid autopilot
                for t in self._targets:
                    self._gcs.sendto(beat, t)
                next_beat = now + 1.0
            for key, _ in sel.select(timeout=0.1):
                while True:
                    try:
                        key.fileobj.recv(2048)
                    except (BlockingIOError, InterruptedError):
                        break
                    self.datagrams += 1

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        for s in self._socks:
            s.close()


def rss_mb(pid: int) -> float:
    """The process's resident set (VmRSS), MB."""
    for line in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError(f"no VmRSS for process {pid}")


def last_rate(output) -> tuple[float, int, int]:
    """Simulated time, slips and late steps of the newest 5-second report."""
    for line in reversed(output):
        m = RATE.match(line)
        if m:
            return float(m[1]), int(m[4]), int(m[3])
    return 0.0, 0, 0


def soak(vehicles: int, seconds: float, every: float, warmup: float, echo=print) -> dict:
    """Runs the soak and returns its samples and summary."""
    samples: list[Sample] = []
    with sitl(vehicles=vehicles, timeout=60) as swarm:
        stations = GroundStations(swarm)
        try:
            t0 = time.monotonic()
            echo(f"{'wall s':>7} {'RSS MB':>8} {'sim s':>8} {'late steps':>11} {'slips':>6} {'datagrams':>10}")
            while True:
                next_at = t0 + every * (len(samples) + 1)
                time.sleep(max(0.0, next_at - time.monotonic()))
                sim, late, slips = last_rate(swarm.output)
                s = Sample(round(time.monotonic() - t0, 1), round(rss_mb(swarm.process.pid), 2),
                           sim, late, slips, stations.datagrams)
                samples.append(s)
                echo(f"{s.wall_s:7.1f} {s.rss_mb:8.2f} {s.sim_s:8.1f} {s.late_steps:11d} {s.slips:6d} {s.datagrams:10d}")
                if s.wall_s >= seconds:
                    break
        finally:
            stations.close()
    time.sleep(0.3)  # the output reader takes the last lines
    final = next((FINAL.match(l) for l in swarm.output if FINAL.match(l)), None)
    after = [s for s in samples if s.wall_s >= warmup] or samples[-1:]
    base = after[0]
    peak = max(s.rss_mb for s in after)
    summary = {
        "vehicles": vehicles,
        "seconds": samples[-1].wall_s,
        "rss_after_warmup_mb": base.rss_mb,
        "rss_end_mb": samples[-1].rss_mb,
        "rss_peak_after_warmup_mb": peak,
        "rss_growth_mb": round(samples[-1].rss_mb - base.rss_mb, 2),
        "steps": int(final[1]) if final else None,
        "late_steps": int(final[2]) if final else samples[-1].late_steps,
        "late_percent": float(final[3]) if final else None,
        "slips": int(final[4]) if final else samples[-1].slips,
        "datagrams_per_s": round(samples[-1].datagrams / max(samples[-1].wall_s, 1e-9)),
    }
    echo(json.dumps(summary))
    return {"samples": [asdict(s) for s in samples], "summary": summary}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--vehicles", type=int, default=100)
    ap.add_argument("--minutes", type=float, default=30.0)
    ap.add_argument("--every", type=float, default=60.0, help="seconds between samples")
    ap.add_argument("--warmup", type=float, default=None,
                    help="seconds before the memory baseline (default: one sample period)")
    ap.add_argument("--json", type=pathlib.Path, help="write samples and summary here")
    a = ap.parse_args()
    result = soak(a.vehicles, a.minutes * 60.0, a.every, a.every if a.warmup is None else a.warmup)
    if a.json:
        a.json.write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
