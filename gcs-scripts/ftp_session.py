"""MAVLink FTP with MAVSDK-Python's asyncio API (`mavsdk-grpc`, imported as `mavsdk_grpc`),
as a PX4 SITL user would use it on `x4 sitl`:

    x4 sitl --vehicles 1 --ftp-root /tmp/x4-ftp &
    gcs-scripts/.venv/bin/python gcs-scripts/ftp_session.py session udpin://127.0.0.1:14540 out.json

Uploads a 10 kB file into a new folder, lists the folder and the root, downloads the file
back with burst reads and with plain reads (and the metadata served under /etc/extras),
compares it by CRC32 (`are_files_identical`), removes it and its folder, and then tries to
leave the sandbox: a download of `../`, an upload into `/../`, a removal through `..` and a
listing of `..`. Each step's result, time and the refusals' error names go to the JSON file.
"""

from __future__ import annotations

import asyncio
import json
import pathlib
import sys
import time

from mavsdk_grpc import System
from mavsdk_grpc.ftp import FtpError


def _name(e: FtpError) -> str:
    return e._result.result.name


async def run(url: str, out: pathlib.Path, grpc_port: int, work: pathlib.Path) -> None:
    r: dict = {}

    def save():
        out.write_text(json.dumps(r, indent=1))

    drone = System(port=grpc_port)
    await drone.connect(system_address=url)
    async for s in drone.core.connection_state():
        if s.is_connected:
            break
    work.mkdir(parents=True, exist_ok=True)
    payload = bytes((i * 7 + i // 251) % 256 for i in range(10_000))
    local = work / "payload.bin"
    local.write_bytes(payload)

    async def timed(key, coro):
        t0 = time.monotonic()
        try:
            v = await coro
            r[key] = "ok"
            return v
        except FtpError as e:
            r[key] = _name(e)
            return None
        finally:
            r[key + "_s"] = round(time.monotonic() - t0, 3)
            save()

    async def drain(gen):
        async for _ in gen:
            pass

    await timed("create_directory", drone.ftp.create_directory("/flights"))
    await timed("upload", drain(drone.ftp.upload(str(local), "/flights")))
    listing = await timed("list_flights", drone.ftp.list_directory("/flights"))
    if listing is not None:
        r["flights_entries"] = [[e.name, e.entry_type.name, e.size_bytes] for e in listing.entries]
    listing = await timed("list_root", drone.ftp.list_directory("/"))
    if listing is not None:
        r["root_entries"] = [[e.name, e.entry_type.name] for e in listing.entries]
    for burst in (True, False):
        d = work / ("burst" if burst else "plain")
        key = "download_burst" if burst else "download_plain"
        d.mkdir()  # MAVSDK's burst download does not create its local folder
        await timed(key, drain(drone.ftp.download("/flights/payload.bin", str(d), burst)))
        f = d / "payload.bin"
        r[key + "_identical"] = f.exists() and f.read_bytes() == payload
    same = await timed("identical", drone.ftp.are_files_identical(str(local), "/flights/payload.bin"))
    r["identical_crc"] = same
    meta = work / "meta"
    meta.mkdir()
    await timed("download_metadata",
                drain(drone.ftp.download("/etc/extras/component_general.json", str(meta), True)))
    g = meta / "component_general.json"
    r["metadata_types"] = [t["type"] for t in json.loads(g.read_text())["metadataTypes"]] if g.exists() else None
    # leaving the sandbox
    (work / "esc").mkdir()
    await timed("escape_download", drain(drone.ftp.download("/../secret.txt", str(work / "esc"), True)))
    r["escape_download_wrote"] = (work / "esc" / "secret.txt").exists() and \
        (work / "esc" / "secret.txt").stat().st_size > 0
    await timed("escape_upload", drain(drone.ftp.upload(str(local), "/../")))
    await timed("escape_remove", drone.ftp.remove_file("/flights/../../secret.txt"))
    await timed("escape_list", drone.ftp.list_directory("/.."))
    await timed("missing_download", drain(drone.ftp.download("/nope.bin", str(work / "nope"), False)))
    # and clean up inside
    await timed("remove_file", drone.ftp.remove_file("/flights/payload.bin"))
    await timed("remove_directory", drone.ftp.remove_directory("/flights"))
    listing = await timed("list_root_after", drone.ftp.list_directory("/"))
    if listing is not None:
        r["root_after"] = [e.name for e in listing.entries]
    r["done"] = True
    save()


if __name__ == "__main__":
    # `session URL OUT [GRPC]`: the same arguments as the flight scripts' (flight_runner.py)
    url, out = sys.argv[2], pathlib.Path(sys.argv[3])
    grpc = int(sys.argv[4]) if len(sys.argv) > 4 else 50051
    asyncio.run(run(url, out, grpc, out.parent / "ftp-work"))
