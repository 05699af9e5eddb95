"""The x4 binary answers as a command-line tool should."""

import subprocess


def test_version_names_the_binary(x4_bin):
    out = subprocess.run([str(x4_bin), "--version"], capture_output=True, text=True, check=True)
    assert out.stdout.startswith("x4 ")
