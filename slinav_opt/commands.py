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


# -------------------------------------------------------------- simulate --
def _args_simulate(p):
    p.add_argument("problem", help="problem file")
    p.add_argument("--run", default=None, help="run configuration (measurement types, accelerometer sigma, DSN schedule)")
    p.add_argument("--seed", type=int, default=None, help="Monte Carlo profile seed (overrides the run's)")
    p.add_argument("--hours", type=float, default=None, help="only the first HOURS of the arc")
    p.add_argument("--out", default="out/simulate", help="output folder")


def _load_problem_and_run(problem_path, run_path, seed=None, hours=None):
    from .config import Run, load_problem, load_run

    if run_path:
        run, problem = load_run(run_path)
        if problem_path and load_problem(problem_path).name != problem.name:
            from .cli import InputError

            raise InputError(f"{run_path} names problem {problem.name}, not {problem_path}")
    else:
        problem = load_problem(problem_path)
        run = Run(problem=str(problem_path))
    update = {}
    if seed is not None:
        update["seed"] = seed
    if hours is not None:
        update["arc_duration_h"] = hours
    return (run.model_copy(update=update) if update else run), problem


def write_scenario_files(out: Path, sc) -> None:
    """observations.tdm, truth kernels, a measurement plot: everything needed to re-check a run."""
    from . import tdm, truth

    report.write_text(out / "observations.tdm", tdm.format_tdm(sc.used))
    tmp = out / ".kernels"
    truth.write_kernels(sc.truth, tmp / "truth.bsp", tmp / "truth.bc", tmp / "truth.tsc")
    for name in ("truth.bsp", "truth.bc", "truth.tsc"):
        report.write_bytes(out / name, (tmp / name).read_bytes())
        (tmp / name).unlink()
    tmp.rmdir()
    report.plot_measurements(out / "measurements.png", sc)


def _cmd_simulate(args) -> int:
    from . import ephemeris, scenario

    run, problem = _load_problem_and_run(args.problem, args.run, args.seed, args.hours)
    sc = scenario.build(problem, run, progress)
    out = Path(args.out)
    write_scenario_files(out, sc)
    summary = {
        "problem": problem.name, "seed": run.seed, "dsn": run.dsn, "counts": sc.used.counts(),
        "passes": [{"number": p.number, "station": p.station, "start_utc": ephemeris.utc_from_et(p.start_s, 0),
                    "end_utc": ephemeris.utc_from_et(p.end_s, 0)} for p in sc.used.passes],
        "accelerometer_sigma_mps2": sc.used.dv_sigma_mps,
        "accelerometer_asd_mps2_per_rthz": None if sc.used.dv_sigma_mps is None else sc.used.dv_sigma_mps * problem.accelerometer.sample_s ** 0.5,
    }
    report.write_json(out / "summary.json", summary)
    c = summary["counts"]
    print(f"{problem.name}: {len(summary['passes'])} passes, range {sum(c['range'].values())}, "
          f"Doppler {sum(c['doppler'].values())}, delta-V {c['accelerometer']}")
    for p in summary["passes"]:
        print(f"  pass {p['number']}: {p['station']} {p['start_utc']} .. {p['end_utc']}")
    print(f"wrote {out}/observations.tdm, truth.bsp, truth.bc, truth.tsc, measurements.png, summary.json")
    return 0


COMMANDS["simulate"] = ("simulate DSN range/Doppler and accelerometer delta-V along the truth; TDM + truth kernels",
                        _args_simulate, _cmd_simulate)


# ------------------------------------------------------------------- run --
def _args_run(p):
    p.add_argument("config", help="run configuration, e.g. configs/orbit_a_batch.yaml")
    p.add_argument("--out", default="out/run", help="output folder")
    p.add_argument("--hours", type=float, default=None, help="only the first HOURS of the arc")
    p.add_argument("--seed", type=int, default=None, help="Monte Carlo profile seed (overrides the config's)")


def _prepare(args):
    """Run config (with --seed/--hours applied), its scenario and its OD problem."""
    from . import runner

    run, problem = _load_problem_and_run(None, args.config, args.seed, args.hours)
    sc, prob = runner.prepare(problem, run, progress)
    return run, problem, sc, prob


def _cmd_run(args) -> int:
    from .runner import solve, summarize

    run, problem, sc, prob = _prepare(args)
    est = solve(prob, run, run.estimator, progress)
    out = Path(args.out)
    summary, score = summarize(est, sc)
    summary.update({"problem": problem.name, "config": str(args.config), "seed": run.seed, "dsn": run.dsn,
                    "measurements": list(run.measurements), "counts": sc.used.counts()})
    write_scenario_files(out, sc)
    report.write_npz(out / "estimate.npz", et_s=est.et_s, x=est.x, cov_x=est.cov_x, w_sc_mps2=est.w_sc_mps2,
                     err_rtn_m=score["err_rtn_m"], sigma_rtn_m=score["sigma_rtn_m"])
    report.plot_residuals(out / "residuals.png", est, sc.et_start_s)
    report.plot_errors_rtn(out / "errors_rtn.png", [(est.estimator, est, score)], sc)
    report.write_json(out / "summary.json", summary)
    print(report.format_run_summary(summary))
    print(f"wrote {out}/summary.json, estimate.npz, residuals.png, errors_rtn.png, observations.tdm, truth kernels")
    return 0 if est.converged else 1


COMMANDS["run"] = ("simulate observations and estimate the arc with the configured estimator", _args_run, _cmd_run)


# --------------------------------------------------------------- compare --
def _cmd_compare(args) -> int:
    from .runner import solve, summarize

    run, problem, sc, prob = _prepare(args)
    results, rows = {}, []
    for name in ("batch", "ckf", "ckf+smoother"):
        est = solve(prob, run, name, progress)
        summary, score = summarize(est, sc)
        results[name] = summary
        rows.append((name, est, score))
    out = Path(args.out)
    report.write_json(out / "summary.json", {**results, "problem": problem.name, "seed": run.seed, "dsn": run.dsn})
    report.write_text(out / "compare.md", report.format_compare(results))
    report.plot_errors_rtn(out / "errors_rtn.png", rows, sc)
    print(report.format_compare(results))
    return 0 if all(r["converged"] for r in results.values()) else 1


COMMANDS["compare"] = ("batch, CKF and CKF+smoother on identical observations: table and overlay plot", _args_run, _cmd_compare)


# ----------------------------------------------------------------- study --
def _args_study(p):
    p.add_argument("study", help="study file, e.g. configs/table6.yaml")
    p.add_argument("--out", required=True, help="output folder (runs/ inside it makes the study resumable)")
    p.add_argument("--workers", type=int, default=None, help="Dask worker processes (default: one per core; 1 = in-process)")
    p.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--profiles", type=int, default=None, help="Monte Carlo profiles (seeds 1..N), overrides the study's")
    p.add_argument("--hours", type=float, default=None, help="only the first HOURS of every arc (quick looks)")
    p.add_argument("--cache", default=None, help="truth-world cache folder (default $SLINAV_CACHE or ~/.cache/slinav_opt)")
    p.add_argument("--retry-failed", action="store_true", help="run again the runs recorded as failed")


def _cmd_study(args) -> int:
    import math

    from . import study
    from .cli import InputError

    if args.workers is not None and args.workers < 1:
        raise InputError(f"--workers: must be at least 1; got {args.workers}")
    if args.workers is not None and args.scheduler:
        raise InputError("--workers and --scheduler: give one or the other")
    if args.profiles is not None and args.profiles < 1:
        raise InputError(f"--profiles: must be at least 1; got {args.profiles}")
    if args.hours is not None and not (math.isfinite(args.hours) and args.hours > 0):
        raise InputError(f"--hours: must be a positive number of hours; got {args.hours}")
    t0 = time.perf_counter()
    st, specs = study.expand(args.study, args.profiles, args.hours)
    out = Path(args.out)
    runs_dir = out / "runs"
    done = study.load_records(runs_dir, specs, args.retry_failed)
    cache_dir = str(Path(args.cache).resolve()) if args.cache else None
    records = study.execute(specs, lambda rec, ser: report.write_run_record(runs_dir, rec, ser), done,
                            args.workers, args.scheduler, cache_dir, progress)
    rows = study.run_rows(st, specs, records)
    cells = study.cell_rows(st, rows)
    summary = study.summary(st, specs, records, time.perf_counter() - t0)
    summary["cells"] = len(cells)
    report.write_csv(out / "runs.csv", rows)
    report.write_csv(out / "cells.csv", cells)
    report.write_json(out / "summary.json", summary)
    report.write_study_extras(out, st, specs, records, cells)
    print(report.format_cells(cells))
    print(f"{summary['finished']} runs ({summary['failed']} failed) in {summary['cells']} cells; wrote {out}/runs.csv, cells.csv, summary.json")
    for f in summary["failures"][:10]:
        print(f"  failed: {f['labels']}: {f['reason']}", file=sys.stderr)
    return 0 if summary["failed"] == 0 else 3


COMMANDS["study"] = ("run a study file: cells x variants x Monte Carlo profiles, resumable, in-process or on Dask",
                     _args_study, _cmd_study)
