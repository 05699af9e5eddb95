#!/usr/bin/env python3
"""SHA-256 of every CSV log `x4 sim` writes for the built-in scenarios a refactoring must not
change: hover, step, paper, paper-nofault, reconfigure and formation with 30 vehicles, each on
its defaults (seed 0, SMDO, every step logged).

    python3 scripts/csv_digests.py                      # print the digests
    python3 scripts/csv_digests.py --check tests/csv-digests.txt
    python3 scripts/csv_digests.py --write tests/csv-digests.txt

`--check` exits 1 and names every log whose bytes differ from the file's (a change of
behaviour, or of the CSV format); `--write` records the current ones, for a change that is
meant to alter what a user sees. The binary is $X4_BIN, else this checkout's release build.
Run it on two commits (or two binaries) to show that they write the same bytes.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENARIOS = [
    ("hover", []),
    ("step", []),
    ("paper", []),
    ("paper-nofault", []),
    ("reconfigure", []),
    ("formation", ["--vehicles", "30"]),
]


def digests(binary: pathlib.Path) -> dict[str, str]:
    """`scenario/vehicle-i.csv` -> SHA-256 hex digest, for every scenario of SCENARIOS."""
    out: dict[str, str] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, extra in SCENARIOS:
            folder = pathlib.Path(tmp) / name
            subprocess.run(
                [str(binary), "sim", name, *extra, "--no-figures", "--out", str(folder)],
                check=True,
                stdout=subprocess.DEVNULL,
            )
            logs = sorted(folder.glob("vehicle-*.csv"), key=lambda p: int(p.stem.split("-")[1]))
            if not logs:
                raise RuntimeError(f"x4 sim {name} wrote no CSV log")
            for log in logs:
                out[f"{name}/{log.name}"] = hashlib.sha256(log.read_bytes()).hexdigest()
    return out


def read(path: pathlib.Path) -> dict[str, str]:
    """A digest file: one `<sha256>  <scenario>/<log>` line per log (sha256sum's format)."""
    entries = {}
    for line in path.read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            digest, name = line.split()
            entries[name] = digest
    return entries


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = ap.add_mutually_exclusive_group()
    group.add_argument("--check", type=pathlib.Path, help="compare with this digest file")
    group.add_argument("--write", type=pathlib.Path, help="write the digests to this file")
    a = ap.parse_args()
    binary = pathlib.Path(os.environ.get("X4_BIN", ROOT / "target" / "release" / "x4"))
    got = digests(binary)
    lines = [f"{d}  {n}" for n, d in got.items()]
    if a.write:
        header = "# x4 sim's CSV logs on their defaults: python3 scripts/csv_digests.py --check this\n"
        a.write.write_text(header + "\n".join(lines) + "\n")
        print(f"{len(got)} digests written to {a.write}")
        return 0
    if not a.check:
        print("\n".join(lines))
        return 0
    want = read(a.check)
    differ = sorted(n for n in set(got) | set(want) if got.get(n) != want.get(n))
    for n in differ:
        print(f"differs: {n} (file {want.get(n, 'absent')}, now {got.get(n, 'absent')})")
    print(f"{len(got) - len([n for n in differ if n in got])} of {len(got)} logs byte-identical")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
