"""Runs one MAVSDK-Python flight script (`px4_flights.py`, `manual_flights.py`) the way the
end-to-end tests need it: in a process group of its own, killed with that group (and the
mavsdk_server it started) when it overruns or ends, its result read from the JSON file it
writes as it goes, so a flight that fails halfway still says how far it got."""

from __future__ import annotations

import json
import os
import pathlib
import signal
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent


def fly(script: str, kind: str, url: str, tmp_path: pathlib.Path, timeout: float,
        grpc_port: int) -> dict:
    """`script kind url out.json grpc_port`, at most `timeout` s of wall time; its JSON."""
    out = tmp_path / f"{kind}.json"
    log = tmp_path / f"{kind}.log"
    with open(log, "w") as f:
        p = subprocess.Popen([sys.executable, str(HERE / script), kind, url, str(out), str(grpc_port)],
                             stdout=f, stderr=subprocess.STDOUT, start_new_session=True)
        try:
            p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            pass
        finally:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(timeout=10)
            else:
                # mavsdk_server may outlive the script in its group
                try:
                    os.killpg(p.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
    r = json.loads(out.read_text()) if out.exists() else {}
    print(kind, json.dumps(r, indent=1))
    print(log.read_text()[-3000:])
    return r
