"""Watch a formation from the ground-station port: every vehicle's mode and position, and
the pairwise separations, once a second.

    cargo run --release -- sitl --vehicles 3 --scenario paper &
    gcs-scripts/.venv/bin/python gcs-scripts/watch_formation.py --plot flight.png

It only listens (pymavlink on udpin 14550, where every vehicle pushes its GCS link), so it
can run beside QGroundControl or the formation leader. Positions are NED metres from the
first home heard (altitude above it); with more than six vehicles only each vehicle's nearest neighbour is
printed. `--plot FILE.png` saves the tracks (north-east) and the separations over time.
"""

from __future__ import annotations

import argparse
import math
import os
import socket
import time
from typing import Dict, List, Optional, Tuple

os.environ.setdefault("MAVLINK20", "1")

from pymavlink import mavutil  # noqa: E402

from formation_telemetry import LEADER_SYSTEM, Ned, ned_of_global, separations  # noqa: E402


def _line(t: float, modes: Dict[int, str], fixes: Dict[int, Ned]) -> str:
    parts = [f"t = {t:6.1f} s"]
    for sysid in sorted(fixes):
        n, e, d = fixes[sysid]
        parts.append(f"[{sysid} {modes.get(sysid, '?'):>8} N {n:7.2f} E {e:7.2f} alt {-d:5.2f}]")
    seps = separations(fixes)
    if len(fixes) <= 6:
        parts += [f"{a}-{b} {s:.2f} m" for (a, b), s in seps.items()]
    else:
        for v in sorted(fixes):
            near = min((s, b if a == v else a) for (a, b), s in seps.items() if v in (a, b))
            parts.append(f"{v}~{near[1]} {near[0]:.2f} m")
    return "  ".join(parts)


def watch(url: str = "udpin:0.0.0.0:14550", duration: Optional[float] = None,
          plot: Optional[str] = None, log=print) -> List[Tuple[float, Dict[int, Ned]]]:
    """Prints the formation once a second for `duration` s (until Ctrl-C if None); returns
    the samples (time since start, sysid -> NED), and draws them into `plot` if given."""
    conn = mavutil.mavlink_connection(url, source_system=255, source_component=191)
    if hasattr(conn, "port"):
        conn.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
    origin = None
    modes: Dict[int, str] = {}
    fixes: Dict[int, Ned] = {}
    history: List[Tuple[float, Dict[int, Ned]]] = []
    start = time.monotonic()
    last = -1.0
    try:
        while duration is None or time.monotonic() - start < duration:
            m = conn.recv_match(type=["HEARTBEAT", "HOME_POSITION", "GLOBAL_POSITION_INT"],
                                blocking=True, timeout=0.5)
            now = time.monotonic() - start
            if m is not None:
                sysid = m.get_srcSystem()
                kind = m.get_type()
                if kind == "HEARTBEAT" and sysid != LEADER_SYSTEM and m.get_srcComponent() == 1:
                    modes[sysid] = mavutil.mode_string_v10(m)
                elif kind == "HOME_POSITION" and origin is None:
                    origin = (m.latitude * 1e-7, m.longitude * 1e-7, m.altitude * 1e-3)
                elif kind == "GLOBAL_POSITION_INT" and origin is not None:
                    n, e, d = ned_of_global(origin[0], origin[1], m)
                    fixes[sysid] = (n, e, d + origin[2])  # down from home's altitude
            if now - last >= 1.0 and fixes:
                last = now
                history.append((now, dict(fixes)))
                log(_line(now, modes, fixes))
    except KeyboardInterrupt:
        pass
    finally:
        conn.close()
    if plot:
        draw(history, plot)
        log(f"plot: {plot}")
    return history


def draw(history: List[Tuple[float, Dict[int, Ned]]], path: str) -> None:
    """Tracks (north-east) and separations over time, into the PNG `path`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (xy, sep) = plt.subplots(1, 2, figsize=(11, 4.5))
    ids = sorted({k for _, f in history for k in f})
    for v in ids:
        pts = [f[v] for _, f in history if v in f]
        xy.plot([p[1] for p in pts], [p[0] for p in pts], marker=".", label=f"vehicle {v}")
    xy.set_xlabel("east, m")
    xy.set_ylabel("north, m")
    xy.set_aspect("equal", adjustable="datalim")
    xy.legend(fontsize="small")
    xy.set_title("tracks")
    pairs = sorted({p for _, f in history for p in separations(f)})
    for a, b in pairs[:15]:
        ts = [(t, separations(f).get((a, b))) for t, f in history]
        ts = [(t, s) for t, s in ts if s is not None and not math.isnan(s)]
        sep.plot([t for t, _ in ts], [s for _, s in ts], label=f"{a}-{b}")
    sep.set_xlabel("time, s")
    sep.set_ylabel("separation, m")
    sep.legend(fontsize="small")
    sep.set_title("pairwise separations")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--url", default="udpin:0.0.0.0:14550", help="pymavlink connection string")
    ap.add_argument("--duration", type=float, default=None, help="seconds (default: until Ctrl-C)")
    ap.add_argument("--plot", default=None, metavar="FILE.png", help="save a plot of the flight")
    a = ap.parse_args()
    watch(a.url, a.duration, a.plot)


if __name__ == "__main__":
    main()
