"""A minute of the soak (`gcs-scripts/bench/soak.py`): 100 vehicles with ground stations
attached on the GCS and API ports, the process's memory sampled every 5 s. After the
warm-up the resident memory must stay flat: a per-message leak at the ≈ 30,000 datagrams a
second this swarm sends would grow it by megabytes a minute.
"""

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "bench"))

from soak import soak  # noqa: E402

VEHICLES = 100
# Noise: the allocator's and the kernel's page accounting move RSS by tens of kB; 1 MB is
# ~5 % of the process and ~30 bytes per second per vehicle over the 40 s watched.
GROWTH_MB = 1.0


def test_a_100_vehicle_swarm_with_ground_stations_does_not_grow_in_memory():
    result = soak(VEHICLES, seconds=60.0, every=5.0, warmup=20.0)
    s = result["summary"]
    watched = [x for x in result["samples"] if x["wall_s"] >= 20.0]
    assert len(watched) >= 8, result["samples"]
    # the ground stations were attached: at the least every vehicle's 1 Hz HEARTBEAT on both links
    assert s["datagrams_per_s"] >= 2 * VEHICLES, s
    assert s["rss_peak_after_warmup_mb"] - s["rss_after_warmup_mb"] <= GROWTH_MB, result["samples"]
    assert s["rss_growth_mb"] <= GROWTH_MB, result["samples"]
