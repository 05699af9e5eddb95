"""`x4 sim` as a user runs it: files, columns, summary, figures, and clear errors."""

import csv
import json
import subprocess

from PIL import Image

CONTRACT = "t,x,y,z,vx,vy,vz,qw,qx,qy,qz,p,q,r,w1,w2,w3,w4,tau1,tau2,tau3,tau4,x_c,y_c,z_c".split(",")


def sim(x4_bin, *args, check=True):
    return subprocess.run([str(x4_bin), "sim", *args], capture_output=True, text=True, check=check, timeout=600)


def test_list_names_every_builtin(x4_bin):
    out = sim(x4_bin, "--list").stdout
    for name in ["hover", "step", "paper", "paper-nofault", "formation"]:
        assert name in out


def test_hover_writes_the_csv_contract_summary_and_figures(x4_bin, tmp_path):
    out_dir = tmp_path / "hover"
    sim(x4_bin, "hover", "--out", str(out_dir))
    with open(out_dir / "vehicle-0.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0][: len(CONTRACT)] == CONTRACT
    # one row per 1 ms step from t = 0 to 15 s inclusive
    assert len(rows) - 1 == 15001
    t = [float(r[0]) for r in rows[1:]]
    assert t[0] == 0.0 and abs(t[-1] - 15.0) < 1e-9
    # the vehicle started on the ground and ends near 2 m altitude (z = -2 in NED)
    z_end = float(rows[-1][3])
    assert abs(z_end + 2.0) < 0.05, z_end
    summary = json.loads((out_dir / "summary.json").read_text())
    for key in ["scenario", "controller", "seed", "dt", "duration", "wall_time_s", "cpu_time_s",
                "vehicle_seconds_per_cpu_second", "per_vehicle", "separations"]:
        assert key in summary, key
    assert summary["scenario"] == "hover" and summary["controller"] == "smdo"
    assert summary["log"] == {"format": "csv", "every": 1}
    assert summary["vehicle_seconds_per_cpu_second"] > 0
    png = (out_dir / "figures" / "vehicle-0-position.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out_dir / "figures" / "formation-3d.svg").read_text().lstrip().startswith("<svg")
    # the top-down GIF is drawn for more than ten vehicles, or when asked for
    assert not (out_dir / "figures" / "formation.gif").exists()


def test_gif_draws_the_top_down_flight_for_a_few_vehicles(x4_bin, tmp_path):
    out_dir = tmp_path / "hover"
    sim(x4_bin, "hover", "--log-every", "10", "--gif", "--out", str(out_dir))
    # a frame every 0.1 s of the 15 s flight
    with Image.open(out_dir / "figures" / "formation.gif") as gif:
        assert gif.format == "GIF" and gif.n_frames == 151, gif.n_frames


def test_log_every_decimates(x4_bin, tmp_path):
    out_dir = tmp_path / "dec"
    sim(x4_bin, "hover", "--out", str(out_dir), "--log-every", "10", "--no-figures")
    with open(out_dir / "vehicle-0.csv") as f:
        lines = f.read().splitlines()
    assert len(lines) - 1 == 1501
    assert not (out_dir / "figures").exists()
    assert json.loads((out_dir / "summary.json").read_text())["log"] == {"format": "csv", "every": 10}


def test_seeds_record_that_they_wrote_no_logs(x4_bin, tmp_path):
    out_dir = tmp_path / "seeds"
    sim(x4_bin, "hover", "--seeds", "2", "--log-every", "10", "--out", str(out_dir))
    assert sorted(p.name for p in out_dir.iterdir()) == ["figures", "monte-carlo.json", "shard.json"]
    # one vehicle, no pair: its tracking error's distribution only
    assert sorted(p.name for p in (out_dir / "figures").iterdir()) == ["tracking-ecdf.png", "tracking-ecdf.svg"]
    runs = json.loads((out_dir / "monte-carlo.json").read_text())
    assert len(runs) == 2
    assert all(r["log"]["format"] is None for r in runs), [r["log"] for r in runs]


def test_a_bad_scenario_file_names_file_line_and_field_and_exits_2(x4_bin, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "bad"\nduration = 5.0\nvehicles = 1\nwindd = 3\n'
                   '[commands]\nkind = "formation"\n'
                   'path = { kind = "hover", origin = [0.0, 0.0, 0.0], altitude = 2.0, climb_time = 2.0 }\n')
    r = sim(x4_bin, str(bad), "--out", str(tmp_path / "o"), check=False)
    assert r.returncode == 2
    assert "bad.toml" in r.stderr and "line 4" in r.stderr and "windd" in r.stderr, r.stderr
    bad.write_text(bad.read_text().replace("windd = 3\n", "").replace("duration = 5.0", "duration = -1"))
    r = sim(x4_bin, str(bad), "--out", str(tmp_path / "o"), check=False)
    assert r.returncode == 2
    assert "bad.toml" in r.stderr and "line 2" in r.stderr and "duration" in r.stderr, r.stderr


def test_an_unknown_scenario_name_is_a_usage_error(x4_bin, tmp_path):
    r = sim(x4_bin, "no-such-scenario", check=False)
    assert r.returncode == 2 and "unknown scenario" in r.stderr
