"""MAVLink FTP as a MAVSDK-Python (`mavsdk-grpc` 4.0.5, asyncio) user sees it on `x4 sitl`:
upload, listing, burst and plain downloads, CRC32 comparison, removal, the component
metadata under /etc/extras, and every attempt to leave the vehicle's sandbox refused with
a file left beside the sandbox untouched.

`ftp_session.py` runs in a process group of its own (`flight_runner.py`), killed with its
mavsdk_server if it overruns; its result is read from a JSON file.
"""

import os
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(HERE))

from flight_runner import fly  # noqa: E402
from x4sitl import sitl  # noqa: E402

# the System's own mavsdk_server gRPC port, away from MAVSDK's default and the flights'
GRPC_BASE = 55000


def test_mavsdk_ftp_lists_downloads_uploads_removes_and_stays_in_its_sandbox(tmp_path):
    root = tmp_path / "ftp"
    root.mkdir()
    secret = root / "secret.txt"
    secret.write_bytes(b"beside the sandbox")
    with sitl(vehicles=1, args=["--ftp-root", str(root)]) as swarm:
        grpc = GRPC_BASE + os.getpid() % 900
        r = fly("ftp_session.py", "session", swarm.vehicles[0].mavsdk_url, tmp_path, 90, grpc)
        sysid = swarm.vehicles[0].sysid
    assert r.get("done"), r
    for step in ("create_directory", "upload", "list_flights", "list_root", "download_burst",
                 "download_plain", "identical", "download_metadata", "remove_file",
                 "remove_directory", "list_root_after"):
        assert r[step] == "ok", (step, r)
    assert r["flights_entries"] == [["payload.bin", "FILE", 10_000]], r
    assert ["flights", "DIRECTORY"] in r["root_entries"] and ["etc", "DIRECTORY"] in r["root_entries"], r
    assert r["download_burst_identical"] and r["download_plain_identical"], r
    assert r["identical_crc"] is True, r
    assert r["metadata_types"] == [1], r
    # every escape refused with FTP's "protected" error, nothing written or removed outside
    for step in ("escape_download", "escape_upload", "escape_remove", "escape_list"):
        assert r[step] == "FILE_PROTECTED", (step, r)
    assert not r["escape_download_wrote"], r
    assert r["missing_download"] == "FILE_DOES_NOT_EXIST", r
    assert secret.read_bytes() == b"beside the sandbox"
    assert sorted(p.name for p in root.iterdir()) == sorted(["secret.txt", f"vehicle-{sysid}"])
    assert list((root / f"vehicle-{sysid}").iterdir()) == [], "removed inside the sandbox"
    # a 10 kB burst download is well under a second on a quiet link
    print("burst download", r["download_burst_s"], "s; plain", r["download_plain_s"], "s")
