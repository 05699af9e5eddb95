#!/usr/bin/env python3
"""What the MAVLink side of `x4 sitl` costs: whole-process CPU, late steps and slips for 10,
100 and 249 vehicles at `--speed 1`, with no ground station and with one listening on the
GCS port (14550) and on every API port (14540-14549); then `--speed max` with 100 vehicles
and its real-time factor.

CPU is read from the process's own 5-second reports after the first (start-up excluded):
`cpu %` is the whole process in per cent of one core, `cpu s/sim s` the CPU seconds it spends
per simulated second (the figure that least depends on what else the machine runs). Late
steps and slips are the whole run's, from the exit line. The listeners read and count
every datagram (127.0.0.1 only, on a free --port-offset), so their receive rate shows that
telemetry flows.

    cargo build --release -p x4-cli
    gcs-scripts/.venv/bin/python gcs-scripts/bench/sitl_bench.py [--seconds 20] [--only 100]

A benchmark measures; it asserts nothing.
"""

import argparse
import os
import pathlib
import re
import selectors
import signal
import socket
import subprocess
import sys
import threading
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from x4sitl import binary, free_offset  # noqa: E402

RATE = re.compile(r"sim t = ([\d.]+) s, real-time factor ([\d.]+) .*process ([\d.]+) % of one core")
FINAL = re.compile(
    r"^physics: (\d+) steps, (\d+) late \(([\d.]+) %\), (\d+) slips, ([\d.]+) s simulated in "
    r"([\d.]+) s, CPU physics ([\d.]+) %, process ([\d.]+) % of one core")


def listen(ports, stop: threading.Event, counts: dict) -> None:
    """Reads every datagram arriving on `ports` until `stop`, counting datagrams and bytes."""
    sel = selectors.DefaultSelector()
    socks = []
    for p in ports:
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 21)
        s.bind(("127.0.0.1", p))
        s.setblocking(False)
        sel.register(s, selectors.EVENT_READ)
        socks.append(s)
    try:
        while not stop.is_set():
            for key, _ in sel.select(timeout=0.2):
                while True:
                    try:
                        data = key.fileobj.recv(65535)
                    except BlockingIOError:
                        break
                    counts["datagrams"] += 1
                    counts["bytes"] += len(data)
    finally:
        for s in socks:
            s.close()


def run(vehicles: int, speed: str, seconds: float, gcs: bool) -> dict:
    """One `x4 sitl` run; its figures."""
    offset = free_offset(vehicles)
    ports = [14550 + offset] + [14540 + offset + k for k in range(min(vehicles, 10))]
    stop, counts = threading.Event(), {"datagrams": 0, "bytes": 0}
    listener = None
    if gcs:
        listener = threading.Thread(target=listen, args=(ports, stop, counts), daemon=True)
        listener.start()
    cmd = [str(binary()), "sitl", "--vehicles", str(vehicles), "--speed", speed,
           "--port-offset", str(offset), "--no-leader"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)
    lines = []
    reader = threading.Thread(target=lambda: lines.extend(l.rstrip() for l in proc.stdout), daemon=True)
    reader.start()
    try:
        deadline = time.monotonic() + 60
        while not any(l.startswith("ready") for l in list(lines)) and time.monotonic() < deadline:
            if proc.poll() is not None:
                raise RuntimeError("x4 sitl stopped:\n" + "\n".join(lines))
            time.sleep(0.1)
        c0, t0 = dict(counts), time.monotonic()
        time.sleep(seconds)
        c1, t1 = dict(counts), time.monotonic()
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)
        reader.join(timeout=5)
        stop.set()
        if listener:
            listener.join(timeout=5)
    rates = [m for m in map(RATE.search, lines) if m][1:]
    final = next((m for m in map(FINAL.match, lines) if m), None)
    if not rates or not final:
        raise RuntimeError("no figures in:\n" + "\n".join(lines[-20:]))
    cpu = sum(float(m[3]) for m in rates) / len(rates)
    per_sim = sum(float(m[3]) / 100 / max(float(m[2]), 1e-9) for m in rates) / len(rates)
    rtf = sum(float(m[2]) for m in rates) / len(rates)
    return {
        "vehicles": vehicles, "speed": speed, "gcs": gcs, "cpu": cpu, "per_sim": per_sim,
        "rtf": rtf, "late": float(final[3]), "slips": int(final[4]),
        "rx": (c1["datagrams"] - c0["datagrams"]) / (t1 - t0),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=20.0, help="measured wall time per run")
    ap.add_argument("--only", type=int, action="append", help="vehicle counts (default 10 100 249)")
    ap.add_argument("--no-max", action="store_true", help="skip the --speed max run")
    args = ap.parse_args()
    load = os.getloadavg()[0]
    print(f"x4: {binary()}  load average at start {load:.2f} on {os.cpu_count()} cores")
    print(f"{'vehicles':>8} {'speed':>5} {'GCS':>4} {'cpu %':>7} {'cpu s/sim s':>11} "
          f"{'rtf':>6} {'late %':>7} {'slips':>5} {'rx dgram/s':>10}")
    runs = [(n, "1", g) for n in (args.only or [10, 100, 249]) for g in (False, True)]
    if not args.no_max:
        runs.append((100, "max", True))
    for n, speed, gcs in runs:
        r = run(n, speed, args.seconds, gcs)
        print(f"{r['vehicles']:>8} {r['speed']:>5} {'yes' if r['gcs'] else 'no':>4} "
              f"{r['cpu']:>7.1f} {r['per_sim']:>11.3f} {r['rtf']:>6.2f} {r['late']:>7.3f} "
              f"{r['slips']:>5} {r['rx']:>10.0f}", flush=True)
    print(f"load average at end {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
