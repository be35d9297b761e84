"""Sweeps on a Ray cluster, the same as ``drillstring_sim sweep``.

    python -m drillsim.sweep --params params/default.yaml \\
        --grid top.surface_torque=1000:5000:5 --grid bit.cg_offset=0:0.02:3 \\
        --duration 2 --output sweep.csv [--ray ADDRESS]

Every point is a Ray task that runs the point with the same Rust code as
the CLI (``drillsim.Sweep.row``). So the grid, the rows and the file are
the CLI's:

- rows are appended as points finish;
- a re-run with the same output skips the points already written (a sweep
  cut short resumes);
- at the end the file is rewritten in point order.

With no ``--ray`` address, a local Ray instance is started (``--num-cpus``
workers); with one, the cluster's nodes need this package installed. To
draw the map, run ``drillstring_sim sweep`` with the same arguments and
``--map``: it finds every point done and only draws.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import Optional, Sequence

from . import _core


def _row(args: tuple, index: int) -> tuple[int, str]:
    """One point (a Ray task): its index and CSV row."""
    return index, _core.Sweep(*args).row(index)


def run(
    params: str,
    grid: Sequence[str],
    duration: float,
    output: str,
    metrics: Sequence[str] = (),
    overrides: Sequence[str] = (),
    address: Optional[str] = None,
    num_cpus: Optional[int] = None,
) -> dict:
    """Runs the sweep on Ray (a local instance if `address` is None) and
    writes `output` as the CLI does (FILE.csv, or FILE.parquet with the CSV
    it resumes from beside it as FILE.parquet.csv); returns the counts of
    points, run, skipped and failed. Raises ParamsError for a sweep the CLI
    refuses."""
    try:
        import ray
    except ImportError as e:  # pragma: no cover - ray is installed by setup
        raise RuntimeError("the Ray sweep needs Ray: pip install 'ray[default]'") from e
    # Workers may start in another directory.
    args = (os.path.abspath(params), list(grid), duration, list(metrics), list(overrides))
    sweep = _core.Sweep(*args)
    parquet, output = (output, output + ".csv") if output.endswith(".parquet") else (None, output)
    header, points = sweep.header(), sweep.points()
    status_field = len(grid) + 1
    done = sweep.done(output)
    todo = [i for i in range(len(points)) if i not in done]
    with open(output, "w") as f:
        f.write(header + "\n")
        for i in sorted(done):
            f.write(done[i] + "\n")
    if not ray.is_initialized():
        ray.init(address=address, num_cpus=num_cpus if address is None else None,
                 include_dashboard=False, log_to_driver=False)
    task = ray.remote(_row)
    pending = [task.remote(args, i) for i in todo]
    failed = 0
    with open(output, "a") as f:
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            _, row = ray.get(ready[0])
            failed += row.split(",")[status_field] == "failed"
            f.write(row + "\n")
            f.flush()
    sweep.write_sorted(output)
    if parquet:
        sweep.write_parquet(output, parquet)
    return {"points": len(points), "run": len(todo), "skipped": len(done), "failed": failed}


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="python -m drillsim.sweep", description=__doc__.split("\n")[0])
    p.add_argument("--params", default="params/default.yaml")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--grid", action="append", required=True, metavar="KEY=START:STOP:COUNT")
    p.add_argument("--duration", type=float, required=True, help="sim time per point (s)")
    p.add_argument("--metric", action="append", default=[], help="metrics to write (default: all)")
    p.add_argument("--output", required=True, help="the table to write (or resume): FILE.csv or FILE.parquet")
    p.add_argument("--ray", default=None, metavar="ADDRESS",
                   help="a Ray cluster's address (default: start a local instance)")
    p.add_argument("--num-cpus", type=int, default=None, help="workers of a local instance")
    a = p.parse_args(argv)
    started = time.monotonic()
    try:
        s = run(a.params, a.grid, a.duration, a.output, a.metric, a.set, a.ray, a.num_cpus)
    except _core.ParamsError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    wall = time.monotonic() - started
    print(f"{s['points']} points: {s['run']} run ({s['failed']} failed), {s['skipped']} already done; "
          f"{wall:.2f} s on Ray; wrote {a.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
