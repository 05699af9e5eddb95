#!/usr/bin/env python3
"""Side by side with a peer: RotorPy and `x4 sim` fly one vehicle for 10 s at 1 kHz in a
steady wind, measured in one run on the same machine.

RotorPy (PyPI `rotorpy`, a research multirotor simulator in Python) flies its Hummingbird
model with its SE3 geometric controller, hovering at 2 m in a constant 1 m/s wind, its
simulation rate set to 1 kHz. `x4 sim` flies `hover_wind.toml` beside this file: take-off to
2 m and hold for 10 s in the same wind, the full X-4 model with the SMDO cascade at 1 kHz.
Both rates are simulated vehicle-seconds per CPU-second: RotorPy's from the process CPU time
around `Environment.run`, x4's from its summary.json (`vehicle_seconds_per_cpu_second`,
simulation only, no output). The ratio x4 / RotorPy is printed last.

    pip install -r gcs-scripts/bench/requirements.txt
    cargo build --release -p x4-cli
    python gcs-scripts/bench/peer_rotorpy.py [--x4 target/release/x4] [--repeat 3]
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
DURATION = 10.0
RATE_HZ = 1000
WIND = (1.0, 0.0, 0.0)  # 1 m/s along x, as x4's steady 1 m/s (RotorPy: z up)


def rotorpy_rate() -> float:
    """Vehicle-seconds per CPU-second of one 10 s RotorPy flight at 1 kHz."""
    import numpy as np
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.environments import Environment
    from rotorpy.trajectories.hover_traj import HoverTraj
    from rotorpy.vehicles.hummingbird_params import quad_params
    from rotorpy.vehicles.multirotor import Multirotor
    from rotorpy.wind.default_winds import ConstantWind

    hover = np.array([0.0, 0.0, 2.0])
    start = {
        "x": hover.copy(),
        "v": np.zeros(3),
        "q": np.array([0, 0, 0, 1]),
        "w": np.zeros(3),
        "wind": np.array(WIND),
        "rotor_speeds": np.full(4, 1788.53),
    }
    env = Environment(
        vehicle=Multirotor(quad_params, initial_state=start),
        controller=SE3Control(quad_params),
        trajectory=HoverTraj(x0=hover),
        wind_profile=ConstantWind(*WIND),
        sim_rate=RATE_HZ,
    )
    t0 = time.process_time()
    env.run(t_final=DURATION, plot=False, animate_bool=False, verbose=False)
    return DURATION / (time.process_time() - t0)


def x4_rate(x4: Path) -> float:
    """Vehicle-seconds per CPU-second of `x4 sim` on the comparable scenario."""
    with tempfile.TemporaryDirectory() as out:
        subprocess.run(
            [str(x4), "sim", str(HERE / "hover_wind.toml"), "--no-figures",
             "--log-every", "1000", "--out", out],
            check=True, stdout=subprocess.DEVNULL,
        )
        s = json.loads((Path(out) / "summary.json").read_text())
    assert s["dt"] == 1.0 / RATE_HZ and s["duration"] == DURATION and s["vehicles"] == 1
    return s["vehicle_seconds_per_cpu_second"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--x4", type=Path, default=ROOT / "target" / "release" / "x4")
    ap.add_argument("--repeat", type=int, default=3, help="runs of each; the best is kept")
    a = ap.parse_args()
    if not a.x4.exists():
        print(f"{a.x4} not found: cargo build --release -p x4-cli", file=sys.stderr)
        return 2
    peer = max(rotorpy_rate() for _ in range(a.repeat))
    ours = max(x4_rate(a.x4) for _ in range(a.repeat))
    print(f"RotorPy (SE3 control, constant wind, 1 kHz): {peer:10.1f} vehicle-s per CPU-s")
    print(f"x4 sim  (SMDO, full model, steady wind, 1 kHz): {ours:8.1f} vehicle-s per CPU-s")
    print(f"ratio x4 / RotorPy: {ours / peer:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
