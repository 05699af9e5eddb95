"""watch_formation.py beside `x4 sitl --vehicles 3 --scenario paper`: once a
second it prints every vehicle's mode and position and the three separations, and its
--plot PNG is written."""

import pathlib
import re
import subprocess
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from x4sitl import sitl  # noqa: E402

SCRIPT = pathlib.Path(__file__).resolve().parents[1] / "watch_formation.py"
SEP = re.compile(r"(\d)-(\d) ([0-9.]+) m")


def test_watch_prints_modes_positions_and_separations_and_plots(tmp_path):
    png = tmp_path / "flight.png"
    with sitl(vehicles=3, speed=1.0, args=("--scenario", "paper")) as swarm:
        out = subprocess.run(
            [sys.executable, str(SCRIPT), "--url", swarm.gcs_url, "--duration", "9",
             "--plot", str(png)],
            capture_output=True, text=True, timeout=60, check=True).stdout
    lines = [line for line in out.splitlines() if line.startswith("t = ")]
    print("\n".join(lines[-3:]))
    assert len(lines) >= 6, out
    last = lines[-1]
    assert last.count("OFFBOARD") == 3, last
    seps = {(a, b): float(d) for a, b, d in SEP.findall(last)}
    assert set(seps) == {("1", "2"), ("1", "3"), ("2", "3")}, last
    # by then the paper formation flies d = 3 m apart
    assert all(abs(d - 3.0) < 0.5 for d in seps.values()), last
    assert png.stat().st_size > 10_000
