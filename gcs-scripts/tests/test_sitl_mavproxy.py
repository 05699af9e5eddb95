"""MAVProxy (from PyPI) connects non-interactively to the GCS port and reports the mode."""

import pathlib
import subprocess
import sys
import threading
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from x4sitl import sitl  # noqa: E402


def test_mavproxy_reports_the_vehicle_mode(tmp_path):
    exe = pathlib.Path(sys.executable).with_name("mavproxy.py")
    with sitl(vehicles=1) as swarm:
        port = swarm.vehicles[0].gcs_push
        proc = subprocess.Popen(
            [sys.executable, str(exe), f"--master=udpin:127.0.0.1:{port}", "--non-interactive", "--daemon",
             f"--state-basedir={tmp_path}"],
            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=tmp_path)
        lines = []
        threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True).start()
        try:
            deadline = time.monotonic() + 20
            while time.monotonic() < deadline and not any("Mode LOITER" in ln for ln in lines):
                time.sleep(0.2)
        finally:
            proc.terminate()
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=10)
    out = "".join(lines)
    assert "Detected vehicle 1:1" in out, out
    assert "Mode LOITER" in out, out
