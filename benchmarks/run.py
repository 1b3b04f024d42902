"""Benchmarks: prints the figures of the performance acceptance criteria.

    python benchmarks/run.py            # truth, batch split, CKF/smoother, scaling 1-8 days
    python benchmarks/run.py --quick    # 1 and 2 days only

Times are wall-clock on this machine; ratios are from one run, so they hold
even when the machine is noisy. Peak resident memory is that of this process.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from slinav_opt import batch, ephemeris, kalman, odproblem, scenario, truth  # noqa: E402
from slinav_opt.config import load_run  # noqa: E402


def rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def extended_problem(problem, days: float):
    """The same problem with the arc stretched to `days` (for the scaling study)."""
    from datetime import datetime, timedelta

    start = datetime.fromisoformat(problem.arc.start_utc)
    end = (start + timedelta(days=days)).isoformat()
    return problem.model_copy(update={"arc": problem.arc.model_copy(update={"end_utc": end})})


def one(problem, run, label):
    t = time.perf_counter()
    sc = scenario.build(problem, run)
    t_truth = sc.truth.stats["propagation_s"]
    t_scen = time.perf_counter() - t
    t = time.perf_counter()
    op = odproblem.build(sc)
    t_od = time.perf_counter() - t
    b = batch.estimate(op, run.batch)
    t = time.perf_counter()
    f = kalman.estimate(op, smoother=False)
    t_ckf = time.perf_counter() - t
    s = kalman.estimate(op, smoother=True)
    t_sm = s.timings["smoother_s"]
    tm = b.timings
    print(f"{label}: {op.n_intervals} intervals | truth {t_truth:.1f} s (scenario {t_scen:.1f} s) | OD problem {t_od:.1f} s | "
          f"batch build {tm['build_s']:.1f} s + IPOPT {tm['ipopt_s']:.1f} s ({b.iterations} it) + covariance "
          f"{tm['covariance_s']:.2f} s = {tm['total_s']:.1f} s | CKF {t_ckf:.2f} s, smoother pass +{t_sm:.2f} s "
          f"| batch/CKF time ratio {tm['total_s'] / t_ckf:.1f} | peak RSS {rss_mb():.0f} MB", flush=True)
    return tm["total_s"], t_ckf, op.n_intervals, tm["ipopt_s"] / b.iterations


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    run, problem = load_run(ROOT / "configs" / "orbit_a_batch.yaml")
    run = run.model_copy(update={"batch": run.batch.model_copy(update={"estimate": ()})})
    rows = []
    for days in ((1, 2) if args.quick else (1, 2, 4, 8)):
        prob = extended_problem(problem, days)
        rows.append((days, *one(prob, run, f"Orbit A {days} d")))
    base = rows[0]
    print("scaling (batch total time per interval, relative to 1 day):",
          ", ".join(f"{d} d: {t / n / (base[1] / base[3]):.2f}" for d, t, _, n, _ in rows))
    print("IPOPT time per interval and iteration, relative to 1 day:",
          ", ".join(f"{d} d: {ip / n / (base[4] / base[3]):.2f}" for d, _, _, n, ip in rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
