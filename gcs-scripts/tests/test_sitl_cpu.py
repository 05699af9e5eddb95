"""`x4 sitl` reports its CPU use: the physics thread's and the whole process's, every 5 s and at exit."""

import os
import pathlib
import re
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from x4sitl import sitl  # noqa: E402

CPU = re.compile(r"CPU physics (\d+\.\d) %, process (\d+\.\d) % of one core$")


def _cpu(line: str):
    m = CPU.search(line)
    assert m, f"no CPU figure in: {line!r}"
    return float(m[1]), float(m[2])


def test_sitl_prints_the_cpu_use_of_its_physics_thread_and_of_the_whole_process():
    cores = os.cpu_count() or 1
    with sitl(vehicles=10) as swarm:
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline and not any("real-time factor" in l for l in swarm.output):
            time.sleep(0.2)
        rate = next(l for l in swarm.output if "real-time factor" in l)
        proc = swarm.process
    proc.wait(timeout=10)
    time.sleep(0.3)  # the output reader takes the last lines
    final = next(l for l in swarm.output if l.startswith("physics:"))
    for line in (rate, final):
        physics, process = _cpu(line)
        # Ten vehicles at 1 kHz keep the physics thread busy a few per cent of a core; the
        # process (physics, link runtime, formation leader) uses at least that, and no
        # process can use more than every core.
        assert 0 < physics <= 100, line
        assert physics <= process + 0.1 <= 100 * cores + 0.1, line
