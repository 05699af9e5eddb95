"""`x4 sim`'s summary.json accounts for the whole process's CPU, not only the simulation's."""

import json
import subprocess

import pytest


@pytest.mark.parametrize("threads", [1, 2])
def test_process_cpu_covers_the_simulation_and_its_output(x4_bin, tmp_path, threads):
    out_dir = tmp_path / f"t{threads}"
    # 10 vehicles, every step logged: the writer thread formats ~100,000 rows, CPU the
    # simulation's own figures leave out.
    subprocess.run([str(x4_bin), "sim", "formation", "--vehicles", "10", "--threads", str(threads),
                    "--no-figures", "--out", str(out_dir)],
                   capture_output=True, text=True, check=True, timeout=600)
    s = json.loads((out_dir / "summary.json").read_text())
    assert s["threads"] == threads
    assert s["cpu_time_s"] > 0
    # The process's user + system CPU includes the stepping thread (or, on two threads,
    # the process during the loop) and its output work, and the writer thread besides.
    assert s["process_cpu_time_s"] >= s["cpu_time_s"] + s["output_cpu_time_s"], s
