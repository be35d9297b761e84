"""The Ray sweep (python -m drillsim.sweep) against the CLI's: on a small
grid with a local Ray instance, the same file byte for byte, failed points
included; cut short, it resumes with the points already written."""

import subprocess
import sys
from pathlib import Path

import drillsim

ROOT = Path(__file__).resolve().parents[2]
CLI = ROOT / "target" / "release" / "drillstring_sim"

# Two axes of two values; a surface torque past the rating fails its points
# (refused when the point's parameters are read), and the sweep goes on.
ARGS = ["--params", "params/default.yaml", "--grid", "top.surface_torque=2000:70000:2",
        "--grid", "bit.cg_offset=0:0.01:2", "--duration", "0.05"]


def ray_sweep(output, timeout=300):
    return subprocess.run([sys.executable, "-m", "drillsim.sweep", *ARGS, "--output", str(output), "--num-cpus", "2"],
                          cwd=ROOT, capture_output=True, text=True, timeout=timeout)


def test_the_ray_sweep_writes_the_clis_file_and_resumes(tmp_path):
    cli = tmp_path / "cli.csv"
    subprocess.run([str(CLI), "sweep", *ARGS, "--output", str(cli), "--jobs", "2"],
                   cwd=ROOT, check=True, capture_output=True, timeout=300)
    ray = tmp_path / "ray.csv"
    p = ray_sweep(ray)
    assert p.returncode == 0, p.stderr[-3000:]
    assert "4 points: 4 run (2 failed), 0 already done" in p.stdout, p.stdout
    text = cli.read_text()
    assert ray.read_text() == text
    lines = text.splitlines()
    assert len(lines) == 5 and sum(",failed," in line for line in lines) == 2, text
    # Cut short: the header, two points and a torn line.
    ray.write_text("\n".join(lines[:3]) + "\n" + lines[3][:10])
    p = ray_sweep(ray)
    assert p.returncode == 0, p.stderr[-3000:]
    assert "4 points: 2 run" in p.stdout and "2 already done" in p.stdout, p.stdout
    assert ray.read_text() == text
    # A Parquet table: the same bytes as the CLI's from the same rows.
    subprocess.run([str(CLI), "sweep", *ARGS, "--output", str(tmp_path / "cli.parquet")],
                   cwd=ROOT, check=True, capture_output=True, timeout=300)
    p = ray_sweep(tmp_path / "ray.parquet")
    assert p.returncode == 0, p.stderr[-3000:]
    assert (tmp_path / "ray.parquet.csv").read_text() == text
    assert (tmp_path / "ray.parquet").read_bytes() == (tmp_path / "cli.parquet").read_bytes()


def test_a_sweep_the_cli_refuses_is_refused_the_same_way(tmp_path):
    p = subprocess.run([sys.executable, "-m", "drillsim.sweep", "--grid", "string.segmnts=2:4:2", "--duration", "1",
                        "--output", str(tmp_path / "x.csv")], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "string.segmnts" in p.stderr, p.stderr
    s = drillsim.Sweep(str(ROOT / "params/default.yaml"), ["top.surface_torque=0:1000:3"], 0.01)
    assert s.points() == [[0.0], [500.0], [1000.0]]
    assert s.header().startswith("index,top.surface_torque,status,")
