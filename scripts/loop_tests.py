#!/usr/bin/env python3
"""Runs end-to-end tests N times in a row and tallies every test's outcomes: how a flaky
real-time test is found before CI finds it.

    gcs-scripts/.venv/bin/python scripts/loop_tests.py --runs 30 gcs-scripts/tests/test_formation_leader.py
    gcs-scripts/.venv/bin/python scripts/loop_tests.py --runs 10 --sitl      # every SITL test file
    gcs-scripts/.venv/bin/python scripts/loop_tests.py --runs 5 --sitl --load  # the other core kept busy

Each run is one `pytest` of the files given (or, with `--sitl`, of every test file that
starts `x4 sitl`), with a JUnit XML report read back for each test's outcome and time. The
table at the end gives, per test, passes / runs, its slowest time and the first failure's
message; the exit code is 1 if any test failed in any run. `--load` keeps one core busy
with a CPU-bound process for the whole loop (the condition the real-time tests must stand).
`--json FILE` keeps every outcome.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import pathlib
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

ROOT = pathlib.Path(__file__).resolve().parents[1]
TESTS = ROOT / "gcs-scripts" / "tests"


def sitl_test_files() -> list[pathlib.Path]:
    """Every test file that flies `x4 sitl` (it uses the x4sitl harness)."""
    return sorted(p for p in TESTS.glob("test_*.py")
                  if "x4sitl" in p.read_text() or "soak" in p.read_text())


def spin(stop) -> None:
    """Keeps one core busy until `stop` is set."""
    x = 0
    while not stop.is_set():
        for _ in range(100_000):
            x = (x * 1103515245 + 12345) & 0xFFFFFFFF


def one_run(files, python: str, extra) -> dict:
    """Runs pytest once; {test id: (outcome, seconds, message)}."""
    with tempfile.TemporaryDirectory() as tmp:
        report = pathlib.Path(tmp) / "junit.xml"
        subprocess.run([python, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                        f"--junitxml={report}", *map(str, files), *extra],
                       cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        if not report.exists():
            return {"<pytest>": ("error", 0.0, "pytest wrote no report")}
        out = {}
        for case in ET.parse(report).getroot().iter("testcase"):
            name = f"{pathlib.Path(case.get('file') or case.get('classname', '').replace('.', '/')).stem}::{case.get('name')}"
            outcome, message = "passed", ""
            for kind in ("failure", "error"):
                e = case.find(kind)
                if e is not None:
                    outcome, message = "failed", (e.get("message") or "").splitlines()[0][:160]
            if case.find("skipped") is not None:
                outcome = "skipped"
            out[name] = (outcome, float(case.get("time", 0.0)), message)
        return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="*", type=pathlib.Path)
    ap.add_argument("--runs", type=int, default=30)
    ap.add_argument("--sitl", action="store_true", help="every test file that starts x4 sitl")
    ap.add_argument("--load", action="store_true", help="keep one core busy meanwhile")
    ap.add_argument("--json", type=pathlib.Path)
    ap.add_argument("-k", dest="keyword", help="pytest -k expression")
    a = ap.parse_args()
    files = list(a.files) + (sitl_test_files() if a.sitl else [])
    if not files:
        ap.error("no test files: name some, or --sitl")
    extra = ["-k", a.keyword] if a.keyword else []
    stop = multiprocessing.Event()
    loader = multiprocessing.Process(target=spin, args=(stop,), daemon=True) if a.load else None
    if loader:
        loader.start()
    tally: dict[str, list] = {}
    try:
        for run in range(1, a.runs + 1):
            t0 = time.monotonic()
            outcomes = one_run(files, sys.executable, extra)
            for name, o in outcomes.items():
                tally.setdefault(name, []).append(o)
            failed = [n for n, o in outcomes.items() if o[0] == "failed"]
            load = os.getloadavg()[0]
            print(f"run {run}/{a.runs}: {len(outcomes)} tests, {len(failed)} failed, "
                  f"{time.monotonic() - t0:.0f} s, load {load:.1f}" + (f": {', '.join(failed)}" if failed else ""),
                  flush=True)
    finally:
        if loader:
            stop.set()
            loader.join(timeout=5)
    print(f"\n{'test':<90} {'passed':>9} {'slowest s':>9}  first failure")
    bad = 0
    for name, os_ in sorted(tally.items()):
        passed = sum(o[0] == "passed" for o in os_)
        ran = sum(o[0] != "skipped" for o in os_)
        bad += ran - passed
        first = next((o[2] for o in os_ if o[0] == "failed"), "")
        print(f"{name:<90} {passed:>4}/{ran:<4} {max(o[1] for o in os_):9.1f}  {first}")
    if a.json:
        a.json.write_text(json.dumps(tally, indent=1))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
