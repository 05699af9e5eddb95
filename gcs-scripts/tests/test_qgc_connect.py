"""QGroundControl's initial-connect sequence (`qgc_connect.py`, pymavlink) against 10 and
against 100 vehicles of one `x4 sitl` at once, as QGroundControl connects to a swarm: every step
answered by every vehicle (AUTOPILOT_VERSION with FTP, PROTOCOL_VERSION 2.0, the standard
modes, COMPONENT_METADATA and the files it names with matching CRC32s, the whole parameter
list with a description for each parameter, and the mission, geofence and rally downloads),
and how long the connect took per vehicle. Then the legacy MAV_CMD_REQUEST_PROTOCOL_VERSION
and MAV_CMD_DO_SET_STANDARD_MODE on one vehicle.
"""

import pathlib
import sys
import threading

import pytest

HERE = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(HERE))

from qgc_connect import Connect  # noqa: E402
from x4sitl import sitl  # noqa: E402


@pytest.mark.parametrize("vehicles", [10, 100])
def test_qgc_connect_sequence_is_answered_by_every_vehicle(tmp_path, vehicles):
    with sitl(vehicles=vehicles, args=["--ftp-root", str(tmp_path / "ftp")], timeout=60) as swarm:
        reports, errors = {}, {}

        def connect(v):
            c = Connect(f"127.0.0.1:{v.gcs_bind}", v.sysid)
            try:
                reports[v.sysid] = c.run()
            except Exception as e:  # noqa: BLE001 - reported per vehicle below
                errors[v.sysid] = repr(e)
            finally:
                c.close()

        threads = [threading.Thread(target=connect, args=(v,)) for v in swarm.vehicles]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=120)
    assert not errors, errors
    assert sorted(reports) == [v.sysid for v in swarm.vehicles]
    times = []
    for sysid, r in sorted(reports.items()):
        steps = r["steps"]
        print(f"vehicle {sysid}: connected in {r['connect_s']:.2f} s: "
              + ", ".join(f"{k} {s['s']:.2f} s" for k, s in steps.items()))
        times.append(r["connect_s"])
        assert steps["protocol_version"]["version"] == 200
        assert steps["standard_modes"]["modes"] >= 5
        assert steps["component_metadata"]["types"] == [1]
        # the parameter editor has a description, a range and a default for every parameter
        meta = r["parameter_metadata"]
        assert set(meta) == set(r["parameters"]), set(meta) ^ set(r["parameters"])
        for name, p in meta.items():
            assert p.get("shortDesc"), name
            assert p["min"] <= p["default"] <= p["max"], p
        assert meta["MPC_XY_CRUISE"]["units"] == "m/s"
        assert meta["MAV_SYS_ID"]["default"] == sysid
        for kind in ("mission", "geofence", "rally"):
            assert steps[kind]["count"] == 0
    times.sort()
    print(f"connect per vehicle: median {times[len(times) // 2]:.2f} s, max {times[-1]:.2f} s "
          f"({vehicles} vehicles at once)")
    # every vehicle of a swarm ready in QGroundControl within half a minute, however many
    assert times[-1] < 30.0


def test_legacy_protocol_version_and_standard_mode_commands():
    with sitl(vehicles=1) as swarm:
        v = swarm.vehicles[0]
        c = Connect(f"127.0.0.1:{v.gcs_bind}", v.sysid)
        try:
            c.heartbeat()
            # MAV_CMD_REQUEST_PROTOCOL_VERSION (519): ACK and PROTOCOL_VERSION
            assert c.command(519, 1) == 0
            m = c.recv("UNKNOWN_300")
            assert m is not None
            # DO_SET_STANDARD_MODE: a standard mode this vehicle does not fly is FAILED with
            # a reason; one it flies is answered as DO_SET_MODE of the same PX4 mode is
            assert c.command(262, 3) == 4  # MAV_STANDARD_MODE_CRUISE: fixed-wing only
            t = c.recv("STATUSTEXT", cond=lambda s: "standard mode" in s.text)
            assert t is not None and "not flown" in t.text, t
            land_std = c.command(262, 7)  # MAV_STANDARD_MODE_LAND
            land_px4 = c.command(176, 1, 4, 6)  # DO_SET_MODE AUTO.LAND
            assert land_std == land_px4, (land_std, land_px4)
            assert c.command(262, float("nan")) == 4
        finally:
            c.close()
