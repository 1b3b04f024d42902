"""Studies: one base run crossed with axes, variants and Monte Carlo profiles, through one runner.

A study file (config.Study) expands into cells (every combination of the
axes, per variant) and profiles (seeds 1..N). Each run is identified by a
hash of its resolved configuration and seed, so a killed study resumes where
it stopped and a finished run is never repeated. Runs that differ only in the
estimator share one scenario and one OD problem (a *group*, the unit of work
handed to an executor); the truth world of each problem is propagated once
and cached on disk (cache.py), before any group starts.

Executors: in-process (``workers=1``), a local Dask cluster of
single-threaded worker processes, or an existing Dask scheduler. Workers
return records; the caller stores them (report.py is the only writer), so a
remote cluster needs no shared file system.

This module composes runs: it holds no physics and no estimator code.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import __version__, cache, config, interrupt

RUN_COLUMNS = ("status", "converged", "rms_r_m", "rms_t_m", "rms_n_m", "nees_mean", "within_3sigma_fraction",
               "nis_dsn", "nis_accelerometer", "solve_time_s")


ESTIMATOR_SIDE = ("estimator", "weights", "process_noise_sigma_mps2")  # what one OD problem can serve without a rebuild
GROUP_SIZE_MAX = 16  # runs per unit of work: what a crash can lose, against one scenario build per unit


@dataclass(frozen=True)
class RunSpec:
    run_id: str
    group_id: str  # runs of one group differ only in the estimator, the weights and the process noise
    labels: dict  # variant, axis values, seed
    run: config.Run
    problem: config.Problem


def _identity(run: config.Run, problem: config.Problem, with_estimator: bool = True) -> dict:
    r = run.model_dump(mode="json")
    for k in ("source_dir", "problem"):
        r.pop(k)
    r["weights"] = {k: v for k, v in r["weights"].items() if k in run.measurements}  # an unused type's weight is no change
    if not with_estimator:
        for k in ESTIMATOR_SIDE:
            r.pop(k)
    p = problem.model_dump(mode="json")
    p.pop("source_dir")
    files = [cache.file_digest(problem.resolve(problem.bennu.gravity_file))]
    if run.observations_tdm:
        files.append(cache.file_digest(run.resolve(run.observations_tdm)))
    return {"run": r, "problem": p, "files": files, "version": __version__}


def expand(study_path, profiles: int | None = None, hours: float | None = None):
    """(study, [RunSpec]) in a fixed order: variant, axes (as written), seed."""
    study, cells = config.load_study(study_path)
    n = profiles if profiles is not None else study.profiles
    specs = []
    for labels, run, problem in cells:
        if hours is not None:
            run = run.model_copy(update={"arc_duration_h": hours})
        for seed in range(1, n + 1):
            r = run.model_copy(update={"seed": seed})
            specs.append(RunSpec(cache.digest(_identity(r, problem)), cache.digest(_identity(r, problem, False)),
                                 {**labels, "seed": seed}, r, problem))
    _check_every_axis_matters(study_path, study, specs)
    return study, specs


def _check_every_axis_matters(study_path, study, specs: list[RunSpec]) -> None:
    """Cells may share a run where an axis does not apply (an accelerometer weight in a DSN-only cell: the run
    is made once, both cells report it); an axis or variant that changes no cell at all is a mistake in the file."""
    names = (["variant"] if study.variants else []) + list(study.axes)
    labels = [tuple(str(v) for v in s.labels.values()) for s in specs]
    if len(set(labels)) != len(labels):
        raise config.ConfigError(f"{study_path}: two cells resolve to the same run (an axis repeats a value)")
    for name in names:
        by_rest: dict = {}
        for s in specs:
            rest = tuple(str(v) for k, v in s.labels.items() if k != name)
            by_rest.setdefault(rest, set()).add(s.run_id)
        if len(set(s.labels[name] for s in specs)) > 1 and all(len(ids) == 1 for ids in by_rest.values()):
            what = "the variants change" if name == "variant" else f"axis {name!r} changes"
            raise config.ConfigError(f"{study_path}: {what} nothing: every cell resolves to the same run as another")


def groups(specs: list[RunSpec], size: int = GROUP_SIZE_MAX) -> list[list[RunSpec]]:
    """Runs sharing a scenario and OD problem, in units of at most `size` runs."""
    out: dict[str, list[RunSpec]] = {}
    for s in specs:
        out.setdefault(s.group_id, []).append(s)
    return [g[i:i + size] for g in out.values() for i in range(0, len(g), size)]


# ----------------------------------------------------------- execution --
def prepare_truth(spec: RunSpec, cache_dir: str | None) -> str:
    """Propagate (or find) the truth world of a run's problem; returns its cache key."""
    from . import scenario

    if cache_dir:
        os.environ["SLINAV_CACHE"] = cache_dir
    et0, et1 = scenario.arc_bounds(spec.problem, spec.run)
    if spec.run.truth_kernels is None:
        scenario.simulated_world(spec.problem, et0, et1)
    return cache.truth_key(spec.problem, et0, et1)


def run_group(specs: list[RunSpec], cache_dir: str | None = None) -> list[tuple[dict, dict]]:
    """Execute a group (one scenario and OD problem; estimators, weights, process noise vary): a (record, series) per run.

    Never raises for a failing run: the record says status 'failed' and why.
    """
    from . import odproblem, runner

    if cache_dir:
        os.environ["SLINAV_CACHE"] = cache_dir
    out = []
    t0 = time.perf_counter()
    try:
        sc, prob = runner.prepare(specs[0].problem, specs[0].run)
    except Exception as exc:  # noqa: BLE001 - recorded, never stops the study
        reason = _reason(exc)
        return [(_record(s, "failed", reason, None, time.perf_counter() - t0), {}) for s in specs]
    prep_s = time.perf_counter() - t0
    base = specs[0].run
    for s in specs:
        t = time.perf_counter()
        try:
            est = runner.solve(odproblem.reweighted(prob, base, s.run), s.run, s.run.estimator)
            summary, score = runner.summarize(est, sc)
            rec = _record(s, summary["status"], summary["reason"], summary, time.perf_counter() - t, prep_s)
            out.append((rec, runner.series(est, sc, score)))
        except Exception as exc:  # noqa: BLE001
            out.append((_record(s, "failed", _reason(exc), None, time.perf_counter() - t, prep_s), {}))
    return out


def _reason(exc: BaseException) -> str:
    tb = traceback.extract_tb(exc.__traceback__)
    where = f" ({Path(tb[-1].filename).name}:{tb[-1].lineno})" if tb else ""
    return f"{type(exc).__name__}: {exc}{where}"


def _record(spec: RunSpec, status: str, reason: str, summary: dict | None, wall_s: float, prep_s: float = 0.0) -> dict:
    rec = {"run_id": spec.run_id, "labels": spec.labels, "problem_name": spec.problem.name, "status": status,
           "reason": reason, "wall_s": wall_s, "prepare_s": prep_s}
    if summary is not None:
        rms = summary["rms_rtn_m"]
        rec.update({"converged": summary["converged"], "rms_r_m": rms[0], "rms_t_m": rms[1], "rms_n_m": rms[2],
                    "nees_mean": summary["nees_mean"], "within_3sigma_fraction": summary["within_3sigma_fraction"],
                    "nis_dsn": summary.get("nis_dsn"), "nis_accelerometer": summary.get("nis_accelerometer"),
                    "solve_time_s": summary["solve_time_s"], "iterations": summary["iterations"],
                    "params": summary["params"], "residual_rms_sigma": summary["residual_rms_sigma"],
                    "edited": summary["edited"], "message": summary["message"]})
    else:
        rec["converged"] = False
    return rec


def load_records(runs_dir: Path, specs: list[RunSpec], retry_failed: bool = False) -> dict[str, dict]:
    """Finished runs already stored under runs_dir (run_id -> record)."""
    done = {}
    for s in specs:
        path = runs_dir / f"{s.run_id}.json"
        try:
            rec = json.loads(path.read_text())
        except (FileNotFoundError, json.JSONDecodeError):
            continue
        if retry_failed and rec.get("status") != "ok":
            continue
        done[s.run_id] = rec
    return done


class Progress:
    """Runs done / total, failures, elapsed and ETA: a live bar on a terminal, log lines otherwise."""

    def __init__(self, total: int, done: int = 0, stream=None):
        self.stream = stream or sys.stderr
        self.total, self.done, self.failed = total, done, 0
        self.start = time.perf_counter()
        self._base = done
        self._last_log = 0.0
        self.bar = None
        if self.stream.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=done, unit="run", file=self.stream, dynamic_ncols=True)

    def update(self, n: int, failed: int) -> None:
        self.done += n
        self.failed += failed
        if self.bar is not None:
            self.bar.set_postfix(failed=self.failed)
            self.bar.update(n)
            return
        now = time.perf_counter()
        if now - self._last_log >= 10.0 or self.done == self.total:
            self._last_log = now
            el = now - self.start
            rate = (self.done - self._base) / el if el > 0 else 0.0
            eta = (self.total - self.done) / rate if rate > 0 else math.nan
            print(f"[{time.strftime('%H:%M:%S')}] {self.done}/{self.total} runs done, {self.failed} failed, "
                  f"elapsed {_hms(el)}, ETA {_hms(eta)}", file=self.stream, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _hms(s: float) -> str:
    if not math.isfinite(s):
        return "--:--"
    s = int(round(s))
    return f"{s // 3600:d}:{s % 3600 // 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60:d}:{s % 60:02d}"


def execute(specs: list[RunSpec], store, done: dict[str, dict], workers: int | None = None, scheduler: str | None = None,
            cache_dir: str | None = None, say=None) -> dict[str, dict]:
    """Run every spec not in done; store(record, series) is called as each run finishes. Returns all records."""
    say = say or (lambda m: None)
    records = dict(done)
    distinct: dict[str, RunSpec] = {}
    for s in specs:  # cells that share a run (an axis that does not apply there) make it once
        distinct.setdefault(s.run_id, s)
    specs = list(distinct.values())
    todo = groups([s for s in specs if s.run_id not in done])
    n_todo = sum(len(g) for g in todo)
    say(f"{len(specs)} runs, {len(done)} already done, {n_todo} to run in {len(todo)} groups")
    if not todo:
        return records
    progress = Progress(len(specs), len(done))

    def finish(results):
        failed = 0
        for rec, ser in results:
            store(rec, ser)
            records[rec["run_id"]] = rec
            failed += rec["status"] != "ok"
        progress.update(len(results), failed)
        interrupt.check()

    try:
        parallel = scheduler is not None or ((workers or os.cpu_count() or 1) > 1 and n_todo > 1)
        if not parallel:
            for spec in _distinct_truths(todo):
                prepare_truth(spec, cache_dir)
            for g in todo:
                finish(run_group(g, cache_dir))
        else:
            _execute_dask(todo, finish, workers, scheduler, cache_dir, say)
    finally:
        progress.close()
    return records


def _distinct_truths(todo):
    from . import scenario

    seen, out = set(), []
    for g in todo:
        s = g[0]
        et0, et1 = scenario.arc_bounds(s.problem, s.run)
        key = cache.truth_key(s.problem, et0, et1) if s.run.truth_kernels is None else None
        if key and key not in seen:
            seen.add(key)
            out.append(s)
    return out


def _execute_dask(todo, finish, workers, scheduler, cache_dir, say):
    import logging
    import warnings

    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        n = workers or os.cpu_count() or 1
        say(f"starting a local Dask cluster: {n} single-threaded worker processes")
        with warnings.catch_warnings():  # "port 8787 in use, using another": expected beside another cluster
            warnings.filterwarnings("ignore", message="Port .* is already in use")
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                                   dashboard_address=None, silence_logs=logging.ERROR)
        client = Client(cluster)
    else:
        say(f"connecting to the Dask scheduler at {scheduler}")
        client = Client(scheduler, timeout="20s")
    try:
        truths = [client.submit(prepare_truth, s, cache_dir, pure=False) for s in _distinct_truths(todo)]
        if truths:
            say(f"propagating {len(truths)} truth world(s) (or reading them from the cache)")
            client.gather(truths)
        futures = [client.submit(run_group, g, cache_dir, pure=False) for g in todo]
        for fut in as_completed(futures):
            finish(fut.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


# -------------------------------------------------------------- tables --
def _cell_value(key: str, value, problem_name: str):
    if key == "problem":
        return problem_name
    if value is None:
        return ""
    if isinstance(value, (list, tuple)):
        return "+".join(str(v) for v in value) or "none"
    if isinstance(value, dict):
        return json.dumps(value, sort_keys=True)
    return value


def label_columns(study) -> list[str]:
    return (["variant"] if study.variants else []) + list(study.axes)


def run_rows(study, specs: list[RunSpec], records: dict[str, dict]) -> list[dict]:
    """A row per run (in the study's order) with the axis values, variant, seed and scores."""
    cols = label_columns(study)
    rows = []
    for s in specs:
        rec = records.get(s.run_id)
        if rec is None:
            continue
        row = {c: _cell_value(c, s.labels[c], s.problem.name) for c in cols}
        row["seed"] = s.labels["seed"]
        for c in RUN_COLUMNS:
            v = rec.get(c, "")
            row[c] = "" if v is None else v
        row["reason"] = rec.get("reason", "")
        row["run_id"] = s.run_id
        rows.append(row)
    return rows


def cell_rows(study, rows: list[dict]) -> list[dict]:
    """A row per cell: mean over profiles of the per-axis RMS, NEES mean, 3-sigma fraction, counts."""
    cols = label_columns(study)
    cells: dict[tuple, list[dict]] = {}
    for r in rows:
        cells.setdefault(tuple(r[c] for c in cols), []).append(r)
    out = []
    for key, rs in cells.items():
        ok = [r for r in rs if r["status"] == "ok"]
        row = dict(zip(cols, key))
        for c in ("rms_r_m", "rms_t_m", "rms_n_m", "nees_mean", "within_3sigma_fraction"):
            row[c] = float(np.mean([r[c] for r in ok])) if ok else ""
        for c in ("nis_dsn", "nis_accelerometer"):  # a filter's innovations (the batch has none)
            vals = [float(r[c]) for r in ok if r[c] != ""]
            row[c] = float(np.mean(vals)) if vals else ""
        row["n_runs"] = len(rs)
        row["n_failed"] = len(rs) - len(ok)
        row["mean_solve_time_s"] = float(np.mean([r["solve_time_s"] for r in ok])) if ok else ""
        out.append(row)
    return out


def summary(study, specs, records, wall_s: float) -> dict:
    failed = [r for r in records.values() if r["status"] != "ok"]
    return {
        "runs": len({s.run_id for s in specs}), "cell_runs": len(specs), "finished": len(records), "failed": len(failed),
        "failures": [{"run_id": r["run_id"], "labels": r["labels"], "reason": r["reason"]} for r in failed],
        "profiles": max((s.labels["seed"] for s in specs), default=0),
        "wall_s": wall_s,
        "run_time_s_total": float(sum(r.get("wall_s", 0.0) for r in records.values())),
    }
