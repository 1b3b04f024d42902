"""One run, as every command and study executes it: scenario -> OD problem -> estimate -> score."""

from __future__ import annotations

import numpy as np

from . import batch, kalman, metrics, odproblem, scenario


def solve(prob, run, estimator: str, progress=None):
    """Run one estimator (batch, ckf or ckf+smoother) on an OD problem."""
    if estimator == "batch":
        return batch.estimate(prob, run.batch, progress)
    return kalman.estimate(prob, smoother=estimator == "ckf+smoother", edit_sigma=run.ckf.edit_sigma,
                           extended=run.ckf.extended, progress=progress)


def prepare(problem, run, progress=None):
    """The scenario (truth + this profile's observations) and its OD problem."""
    sc = scenario.build(problem, run, progress)
    return sc, odproblem.build(sc, progress)


def summarize(est, sc) -> tuple[dict, dict]:
    """Scores against the truth over the study's window, and the estimator's own figures.

    The scoring window starts at the planned pass ``score_from_pass`` of the
    full schedule, so full and reduced DSN are scored over the same span.
    """
    s = metrics.score(est, sc.truth, sc.observations.passes, sc.problem.tracking.score_from_pass)
    return {
        "estimator": est.estimator, "converged": bool(est.converged), "iterations": int(est.iterations),
        "solve_time_s": float(est.solve_time_s), "timings": est.timings, "message": est.message,
        "rms_rtn_m": s["rms_rtn_m"], "nees_mean": s["nees_mean"], "within_3sigma_fraction": s["within_3sigma_fraction"],
        "residual_rms_sigma": est.residual_rms_sigma(), "params": est.params,
    }, s


def series(est, sc, score, stride: int = 10) -> dict:
    """Decimated error and 1-sigma histories (hours from arc start, RTN metres) for study figures."""
    k = np.arange(0, len(est.et_s), stride)
    return {"t_h": (est.et_s[k] - sc.et_start_s) / 3600.0, "err_rtn_m": score["err_rtn_m"][k],
            "sigma_rtn_m": score["sigma_rtn_m"][k], "nees": score["nees"][k]}
