"""The CSV logs of the built-in scenarios a user compares against (hover, step, paper,
paper-nofault, reconfigure, formation with 30 vehicles) are the same bytes as recorded in
tests/csv-digests.txt: a refactoring changes none of them. A change meant to alter them
records the new digests with `python3 scripts/csv_digests.py --write tests/csv-digests.txt`
and says why in its commit."""

import os
import subprocess
import sys

from conftest import ROOT


def test_every_recorded_log_is_byte_identical(x4_bin):
    r = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "csv_digests.py"), "--check",
         str(ROOT / "tests" / "csv-digests.txt")],
        capture_output=True, text=True, timeout=600, env={**os.environ, "X4_BIN": str(x4_bin)},
    )
    assert r.returncode == 0, r.stdout + r.stderr
    assert "41 of 41 logs byte-identical" in r.stdout, r.stdout
