"""Subcommands of ``slinav-opt`` beyond ``env``: models, simulate, run, compare.

Each command loads its inputs through config.py, does its work through the
library modules, and writes every file through report.py.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from . import report


def progress(msg: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def _arc(problem, duration_h=None):
    from . import ephemeris

    et0 = ephemeris.et_from_utc(problem.arc.start_utc)
    et1 = ephemeris.et_from_utc(problem.arc.end_utc)
    if duration_h is not None:
        et1 = min(et1, et0 + duration_h * 3600.0)
    return et0, et1


# ---------------------------------------------------------------- models --
def _args_models(p):
    p.add_argument("problem", help="problem file, e.g. problems/orex_orbit_a.yaml")
    p.add_argument("--out", default="out/models", help="output folder")
    p.add_argument("--hours", type=float, default=None, help="only the first HOURS of the arc")


def _cmd_models(args) -> int:
    from . import metrics, truth
    from .config import load_problem

    problem = load_problem(args.problem)
    et0, et1 = _arc(problem, args.hours)
    tr = truth.simulate(problem, et0, et1, progress=progress)
    progress(f"truth done in {tr.stats['propagation_s']:.1f} s; evaluating the filter models along it")
    table = metrics.acceleration_table(problem, tr)
    out = Path(args.out)
    report.write_json(out / "summary.json", table["summary"])
    report.plot_accelerations(out / "accelerations.png", table, tr)
    report.plot_ng_mismodel(out / "ng_mismodel.png", table, tr)
    print(report.format_acceleration_table(table["summary"]))
    print(f"wrote {out}/summary.json, accelerations.png, ng_mismodel.png")
    return 0


COMMANDS = {
    "models": ("evaluate every acceleration along the truth; figures of magnitudes and non-gravitational mismodelling",
               _args_models, _cmd_models),
}
