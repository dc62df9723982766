"""`python -m brakecorner sweep DESIGN --out RESULTS.csv [--scheduler tcp://HOST:8786]`: a sweep
on a Dask cluster, its results file that of `brake-corner sweep DESIGN --out RESULTS.csv`."""

from __future__ import annotations

import argparse
import sys
import time
from typing import List, Optional

from ._sweep import STOP_TIME, check, run_checked


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m brakecorner", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser(
        "sweep",
        help="run every stop of a design on a Dask cluster into one results CSV",
        description="Every stop of DESIGN (a CSV or TOML design of `brake-corner sweep`) on a Dask "
        "cluster; the parts' rows are written in design order as they finish.",
    )
    run.add_argument("design", metavar="DESIGN", help="the design (.csv or .toml)")
    run.add_argument("--out", required=True, metavar="RESULTS.csv", help="the results CSV")
    run.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a running scheduler, e.g. tcp://HOST:8786 (default: a LocalCluster on this machine)",
    )
    run.add_argument("--stop-time", type=float, default=STOP_TIME, metavar="S", help="a stop's cap [s] (default 60)")
    run.add_argument("--part-size", type=int, metavar="N", help="stops per task (default: about four tasks per thread)")
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    args = _parser().parse_args(argv)
    try:
        checked = check(args.design, args.stop_time)
    except (OSError, ValueError) as error:
        print(f"python -m brakecorner sweep: {error}", file=sys.stderr)
        return 1
    client = None
    if args.scheduler:
        from distributed import Client

        client = Client(args.scheduler)
    started = time.monotonic()
    with open(args.out, "w", newline="") as out:
        out.write(",".join(checked.header) + "\n")
        out.flush()

        def write(lines: List[str]) -> None:
            out.write("".join(lines))
            out.flush()

        try:
            results = run_checked(checked, client, part_size=args.part_size, on_part=write)
        finally:
            if client is not None:
                client.close()
    seconds = time.monotonic() - started
    failed = int((results["error"] != "").sum())
    print(
        f"{len(results)} stops in {seconds:.2f} s ({len(results) / max(seconds, 1e-9):.1f} stops/s), "
        f"{failed} with an error; results in {args.out}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
