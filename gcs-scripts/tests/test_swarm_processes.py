"""One swarm across two `x4 sitl` processes, one formation across them.

`x4 sitl --vehicles 3 --no-leader --first-sysid 4` hosts systems 4-6 on PX4's ports for
them (GCS 18573-18575 + offset); `x4 sitl --vehicles 3 --scenario formation --connect ...`
hosts 1-3 and its formation leader flies the `formation` scenario with all six, reaching
4-6 on their GCS ports. A pymavlink ground station on 14550 (+ offset), where both
processes push, hears all six.

Separations are measured as test_formation_leader.py measures them (GLOBAL_POSITION_INT,
WGS-84, nearest-neighbour pairs from the homes, 8-12 s of scenario time) and held to the
same limits as its `formation` test: RMS 0.08 m, max 0.40 m. Vehicle time is paired across
processes: each process has its own boot clock, so the other process's `time_boot_ms` is
mapped onto the first's by TIMESYNC round trips (as the leader maps it, PX4's way) and every
vehicle's track is interpolated at the leader vehicle's sample instants.
"""

import bisect
import itertools
import math
import pathlib
import signal
import socket
import statistics
import subprocess
import sys
import threading
import time

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from pymavlink import mavutil  # noqa: E402
from formation_telemetry import ned, ned_of_global, scenario_zero  # noqa: E402
from x4sitl import binary, free_offset, interrupt, sitl  # noqa: E402

D = 3.0
HERE, THERE = (1, 2, 3), (4, 5, 6)
ALL = HERE + THERE
# (RMS, max) separation error from 8 to 12 s, m: test_formation_leader.py's `formation`
RMS_LIMIT, MAX_LIMIT = 0.08, 0.40


class ClockMap:
    """Process B's boot clock minus process A's, ms, from TIMESYNC round trips to one
    vehicle of each, repeated in the background while the formation flies: each round trip
    gives tc1 (the vehicle's boot time) against the midpoint of our send and receive."""

    def __init__(self, port_a: int, port_b: int):
        self.conns = [mavutil.mavlink_connection(f"udpout:127.0.0.1:{p}", source_system=253,
                                                 source_component=190) for p in (port_a, port_b)]
        self.samples = []  # (round trip ms, B minus A ms)
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)

    def _offset(self, conn, sysid):
        """Vehicle time minus our monotonic time, ms, and the round trip, ms."""
        sent = time.monotonic_ns()
        conn.mav.timesync_send(0, sent)
        deadline = time.monotonic() + 0.2
        while time.monotonic() < deadline:
            m = conn.recv_match(type="TIMESYNC", blocking=True, timeout=0.05)
            if m is not None and m.ts1 == sent and m.tc1 > 0:
                back = time.monotonic_ns()
                return (m.tc1 - (sent + back) / 2) * 1e-6, (back - sent) * 1e-6
        return None

    def _run(self):
        while not self.stop.is_set():
            a = self._offset(self.conns[0], HERE[0])
            b = self._offset(self.conns[1], THERE[0])
            if a and b:
                self.samples.append((max(a[1], b[1]), b[0] - a[0]))
            time.sleep(0.1)

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.stop.set()
        self.thread.join(timeout=2)
        for c in self.conns:
            c.close()

    def b_minus_a(self) -> float:
        """The median offset of the quickest half of the round trips, ms."""
        quick = sorted(self.samples)[: max(len(self.samples) // 2, 1)]
        assert quick, "no TIMESYNC answer from the vehicles"
        return statistics.median(o for _, o in quick)


def _neighbours(homes):
    """Nearest-neighbour pairs of the lattice from where the vehicles stand on the ground."""
    return [(a, b) for a, b in itertools.combinations(sorted(homes), 2)
            if math.dist(homes[a][:2], homes[b][:2]) < 1.25 * D]


def _at(track, t):
    """Position of `track` (sorted (t, ned)) at time t, linear between samples at most
    0.25 s apart (at 10 Hz, 2 mm from the true path at 2 m/s on the sinusoid)."""
    times = [s[0] for s in track]
    k = bisect.bisect_left(times, t)
    if k == 0 or k == len(track):
        return None
    (t0, p0), (t1, p1) = track[k - 1], track[k]
    if t1 - t0 > 0.25:
        return None
    w = (t - t0) / (t1 - t0)
    return tuple(a + w * (b - a) for a, b in zip(p0, p1))


def _fly_and_measure(gcs_port, leader, clocks):
    """Separation errors (m) of the neighbour pairs from 8 to 12 s of scenario time."""
    gcs = mavutil.mavlink_connection(f"udpin:127.0.0.1:{gcs_port}", source_system=255,
                                     source_component=190)
    gcs.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
    try:
        t0 = scenario_zero(leader.output, 20.0)
        homes = {}
        while len(homes) < len(ALL):
            m = gcs.recv_match(type="HOME_POSITION", blocking=True, timeout=5.0)
            assert m is not None, f"no HOME_POSITION from every vehicle: {sorted(homes)}"
            if m.get_srcSystem() in ALL:
                homes[m.get_srcSystem()] = m
        lat0, lon0 = homes[1].latitude * 1e-7, homes[1].longitude * 1e-7
        pairs = _neighbours({k: ned(lat0, lon0, h.latitude * 1e-7, h.longitude * 1e-7, 0.0)
                             for k, h in homes.items()})
        assert len(pairs) == 9, pairs
        tracks = {s: [] for s in ALL}  # sysid -> [(its own time_boot_ms, NED)]
        deadline = time.monotonic() + 40.0
        while time.monotonic() < deadline:
            m = gcs.recv_match(type="GLOBAL_POSITION_INT", blocking=True, timeout=1.0)
            if m is None or m.get_srcSystem() not in ALL:
                continue
            sysid = m.get_srcSystem()
            # every sample kept: the other process's clock is mapped onto this one's after
            tracks[sysid].append((m.time_boot_ms, ned_of_global(lat0, lon0, m)))
            if sysid in HERE and m.time_boot_ms * 1e-3 - t0 > 12.3:
                break
    finally:
        gcs.close()
    shift = clocks.b_minus_a() if clocks else 0.0
    errors = []
    for tb, _ in tracks[1]:
        t = tb * 1e-3
        if not 8.0 <= t - t0 <= 12.0:
            continue
        fixes = {}
        for s in ALL:
            own = [((ms - (shift if s in THERE else 0.0)) * 1e-3, p) for ms, p in tracks[s]]
            fixes[s] = _at(sorted(own), t)
        if all(f is not None for f in fixes.values()):
            errors += [math.dist(fixes[a], fixes[b]) - D for a, b in pairs]
    offsets = [o for _, o in clocks.samples] if clocks else [0.0]
    return errors, pairs, shift, max(offsets) - min(offsets)


def _report(what, errors, pairs):
    """RMS and worst separation error, printed with each pair's."""
    assert len(errors) >= len(pairs) * 30, f"only {len(errors)} separation samples after 8 s"
    rms = math.sqrt(sum(e * e for e in errors) / len(errors))
    worst = max(abs(e) for e in errors)
    each = []
    for k, (a, b) in enumerate(pairs):
        mine = errors[k::len(pairs)]
        each.append(f"{a}-{b} {math.sqrt(sum(e * e for e in mine) / len(mine)):.3f}/{max(abs(e) for e in mine):.3f}")
    print(f"{what}: separation error 8-12 s: RMS {rms:.3f} m, max {worst:.3f} m over {len(errors)} samples; "
          f"per pair RMS/max m: {', '.join(each)}")
    return rms, worst


def test_the_same_six_in_one_process_for_comparison():
    """The reference: the six vehicles in one `x4 sitl`, measured the same way."""
    with sitl(vehicles=6, args=("--scenario", "formation")) as one:
        errors, pairs, _, _ = _fly_and_measure(one.vehicles[0].gcs_push, one, None)
    rms, worst = _report("one process, 6 vehicles", errors, pairs)
    assert rms <= RMS_LIMIT, f"separation RMS error {rms:.3f} m > {RMS_LIMIT} m"
    assert worst <= MAX_LIMIT, f"separation error {worst:.3f} m > {MAX_LIMIT} m"


def fly_across_two_processes(route, connect_to, start_router=None):
    """The `formation` scenario across two processes, the leader reaching systems 4-6 at
    `connect_to(offset, there)`'s URLs (after `start_router(offset)`, whose process is
    stopped at the end); (RMS, max) separation error, asserted within the limits."""
    offset = free_offset(len(ALL), extra=1)
    router = None
    with sitl(vehicles=3, first_sysid=4, offset=offset, args=("--no-leader",)) as there:
        assert [v.sysid for v in there.vehicles] == list(THERE)
        assert [v.gcs_bind for v in there.vehicles] == [18573 + offset + k for k in range(3)]
        try:
            if start_router is not None:
                router = start_router(offset)
            args = ("--scenario", "formation", "--connect", *connect_to(offset, there))
            with sitl(vehicles=3, offset=offset, args=args) as here:
                with ClockMap(here.vehicles[0].gcs_bind, there.vehicles[0].gcs_bind) as clocks:
                    errors, pairs, shift, spread = _fly_and_measure(here.vehicles[0].gcs_push, here, clocks)
                out = "\n".join(here.output)
        finally:
            if router is not None:
                router.terminate()
                try:
                    router.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    router.kill()
                    router.wait(timeout=10)
    assert "formation: 3 vehicles here, 3 of other processes" in out, out
    rms, worst = _report(f"{route}, two processes (clock B-A {shift:.1f} ms, TIMESYNC spread {spread:.1f} ms)",
                         errors, pairs)
    assert rms <= RMS_LIMIT, f"separation RMS error {rms:.3f} m > {RMS_LIMIT} m"
    assert worst <= MAX_LIMIT, f"separation error {worst:.3f} m > {MAX_LIMIT} m"
    return rms, worst


def test_one_formation_across_two_processes_keeps_its_separations():
    """The leader reaches systems 4-6 on their own GCS ports."""
    fly_across_two_processes(
        "direct", lambda offset, there: [f"udpout:127.0.0.1:{v.gcs_bind}" for v in there.vehicles])


def _errors_at(tracks, pairs, shift, since_ms):
    """Worst neighbour-separation error (m) at each of vehicle 1's instants after
    `since_ms` (its clock), the other process's tracks mapped by `shift` ms."""
    mapped = {s: sorted(((ms - (shift if s in THERE else 0.0)) * 1e-3, p) for ms, p in tr)
              for s, tr in tracks.items()}
    worst = []
    for t, _ in mapped[1]:
        if t * 1e3 < since_ms:
            continue
        fixes = {s: _at(mapped[s], t) for s in ALL}
        if all(f is not None for f in fixes.values()):
            worst.append(max(abs(math.dist(fixes[a], fixes[b]) - D) for a, b in pairs))
    return worst


def test_x4_formation_with_a_moved_leader_id_flies_two_processes():
    """`x4 formation --leader-sysid 200` engages six vehicles of two `x4 sitl --no-leader
    --leader-sysid 200` processes: it is system 200 to a ground station, learns 1-6 from
    their heartbeats, and the followers take their slots 3 m apart (within 0.2 m, as the
    one-process test_x4_formation.py holds them). When it stops, every vehicle of both
    processes reports the formation leader lost after FMN_LDR_LOSS_T: they knew system 200's
    heartbeats as the leader's."""
    offset = free_offset(len(ALL))
    moved = ("--no-leader", "--leader-sysid", "200")
    with sitl(vehicles=3, first_sysid=4, offset=offset, args=moved) as there, \
            sitl(vehicles=3, offset=offset, args=moved) as here:
        assert "the vehicles follow system 200" in "\n".join(here.output)
        gcs = mavutil.mavlink_connection(here.gcs_url, source_system=255, source_component=190)
        gcs.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
        urls = [f"127.0.0.1:{v.gcs_bind}" for v in here.vehicles + there.vehicles]
        cmd = [str(binary()), "formation", "--engage", "--leader-sysid", "200",
               "--port", str(14530 + offset), "--gcs", f"127.0.0.1:{here.vehicles[0].gcs_push}",
               "--connect", *urls]
        leader = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        settled = None
        try:
            with ClockMap(here.vehicles[0].gcs_bind, there.vehicles[0].gcs_bind) as clocks:
                homes, tracks, alt, beat = {}, {s: [] for s in ALL}, {}, None
                deadline = time.monotonic() + 60.0
                next_look = time.monotonic() + 5.0
                while time.monotonic() < deadline and settled is None:
                    m = gcs.recv_match(type=["HOME_POSITION", "GLOBAL_POSITION_INT", "HEARTBEAT"],
                                       blocking=True, timeout=1.0)
                    if m is None:
                        continue
                    src = (m.get_srcSystem(), m.get_srcComponent())
                    if m.get_type() == "HEARTBEAT" and src[1] == 191:
                        beat = src
                    elif m.get_type() == "HOME_POSITION" and src[0] in ALL:
                        homes[src[0]] = m
                    elif m.get_type() == "GLOBAL_POSITION_INT" and src[0] in ALL and 1 in homes:
                        lat0, lon0 = homes[1].latitude * 1e-7, homes[1].longitude * 1e-7
                        tracks[src[0]].append((m.time_boot_ms, ned_of_global(lat0, lon0, m)))
                        alt[src[0]] = m.relative_alt * 1e-3
                    if time.monotonic() > next_look and len(homes) == len(ALL) and len(alt) == len(ALL):
                        next_look = time.monotonic() + 1.0
                        if min(alt.values()) < 1.5 or len(clocks.samples) < 4:
                            continue
                        lat0, lon0 = homes[1].latitude * 1e-7, homes[1].longitude * 1e-7
                        pairs = _neighbours({k: ned(lat0, lon0, h.latitude * 1e-7, h.longitude * 1e-7, 0.0)
                                             for k, h in homes.items()})
                        last = tracks[1][-1][0]
                        worst = _errors_at(tracks, pairs, clocks.b_minus_a(), last - 2000)
                        if len(worst) >= 15 and max(worst) <= 0.2:
                            settled = max(worst)
            leader.send_signal(signal.SIGINT)
            lost = set()
            deadline = time.monotonic() + 10.0
            while settled is not None and time.monotonic() < deadline and lost != set(ALL):
                m = gcs.recv_match(type="STATUSTEXT", blocking=True, timeout=1.0)
                if m is not None and "Formation leader lost" in m.text:
                    lost.add(m.get_srcSystem())
        finally:
            gcs.close()
            out = interrupt(leader)
    print(out)
    assert "x4 formation: leader sysid 200" in out, out
    for s in ALL:
        assert f"is system {s}" in out, out
    assert beat == (200, 191), f"the leader's heartbeat came from {beat}"
    assert settled is not None, "the followers never held their slots within 0.2 m for 2 s"
    assert lost == set(ALL), f"only systems {sorted(lost)} reported the leader lost"
    print(f"x4 formation, leader 200, two processes: every separation within {settled:.3f} m of 3 m over 2 s")


@pytest.mark.parametrize("args, says", [
    (("--vehicles", "3", "--first-sysid", "248"),
     "--first-sysid 248 with 3 vehicles numbers them 248-250: vehicle system ids end at 249"),
    (("--vehicles", "3", "--leader-sysid", "2"),
     "--leader-sysid 2 is one of the vehicles' system ids (1-3)"),
    (("--vehicles", "3", "--connect", "2@127.0.0.1:18571"),
     "system id 2 is in the formation already"),
    (("--vehicles", "3", "--leader-sysid", "9", "--connect", "9@127.0.0.1:18578"),
     "system id 9 is the formation leader's own"),
    (("--vehicles", "3", "--connect", "127.0.0.1:14600", "127.0.0.1:14600"),
     "several vehicles at 127.0.0.1:14600 (a MAVLink router's port?) need their system ids"),
])
def test_a_swarm_that_cannot_be_numbered_is_refused_with_the_reason(args, says):
    r = subprocess.run([str(binary()), "sitl", *args], capture_output=True, text=True, timeout=20)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert says in r.stderr, r.stderr
