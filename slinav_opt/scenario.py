"""One scenario: ephemeris, truth and observations for a problem and a run configuration."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import cache, ephemeris, tracking, truth
from .constants import SPEED_OF_LIGHT_MPS
from .attitude import AttitudeSchedule


@dataclass
class Scenario:
    problem: object
    run: object
    et_start_s: float
    et_end_s: float
    eph: ephemeris.ArcEphemeris
    truth: truth.Truth
    observations: tracking.Observations  # the full simulated set
    used: tracking.Observations  # what the run's estimator processes
    dropped: dict = field(default_factory=dict)  # observations read but outside the arc, per type

    @property
    def passes(self):
        return self.observations.passes


def arc_bounds(problem, run=None) -> tuple[float, float]:
    et0 = ephemeris.et_from_utc(problem.arc.start_utc)
    et1 = ephemeris.et_from_utc(problem.arc.end_utc)
    if run is not None and run.arc_duration_h is not None:
        et1 = min(et1, et0 + run.arc_duration_h * 3600.0)
    return et0, et1


def _planned_passes(problem, eph, sched):
    return tracking.plan_passes(eph, sched.earth_windows, [s.name for s in problem.stations], problem.tracking.elevation_mask_deg)


def simulated_world(problem, et0: float, et1: float, progress=None) -> truth.Truth:
    """The simulated truth of an arc with its noise-free observables, propagated once and cached (cache.py)."""
    say = progress or (lambda msg: None)

    def build_world():
        say("sampling ephemerides")
        eph = ephemeris.build_arc_ephemeris(problem, et0, et1)
        world = truth.simulate(problem, et0, et1, eph, progress=say)
        say(f"truth propagated in {world.stats['propagation_s']:.1f} s; computing the noise-free observables")
        tracking.memo_clean_observables(problem, eph, world, _planned_passes(problem, eph, world.schedule),
                                        ephemeris.utc_second_grid)
        return world

    key = cache.truth_key(problem, et0, et1)
    return cache.cached(key, build_world)


class DataError(ValueError):
    """The observations cannot support the run as configured (one-line message; bad input)."""


def precheck(problem, run):
    """Everything about the observations that can be checked before any truth is propagated.

    A TDM is read, trimmed to the arc and returned as (observations, dropped
    counts); for simulated data the planned passes are checked. Either way a
    measurement type the run lists but the data lack is a DataError.
    """
    et0, et1 = arc_bounds(problem, run)
    eph = ephemeris.build_arc_ephemeris(problem, et0, et1)
    if run.observations_tdm is not None:
        from . import tdm

        trk = problem.tracking
        read = tdm.read_tdm(run.resolve(run.observations_tdm), [s.name for s in problem.stations], trk.range_sigma_m,
                            trk.doppler_sigma_mps, run.accelerometer_sigma_mps2)
        obs, dropped = _inside_arc(read, eph, et0, et1)
        _check_types(run, obs.select(run.measurements, _dropped_passes(problem, run)), et0, et1)
        return obs, dropped
    if run.truth_kernels is None:
        passes = _planned_passes(problem, eph, AttitudeSchedule.from_config(problem.attitude, et0, et1))
        if not [p for p in passes if p.number not in _dropped_passes(problem, run)]:
            for m in ("range", "doppler"):
                if m in run.measurements:
                    raise _missing(run, m, et0, et1)
    return None


def _dropped_passes(problem, run):
    return problem.tracking.reduced_drop_passes if run.dsn == "reduced" else ()


def _missing(run, m, et0, et1) -> DataError:
    where = run.observations_tdm or "the simulated schedule"
    return DataError(f"the run lists {m} measurements but {where} has none inside the arc "
                     f"({ephemeris.utc_from_et(et0, 0)} .. {ephemeris.utc_from_et(et1, 0)}, {run.dsn} DSN)")


def _check_types(run, used, et0, et1):
    counts = used.counts()
    for m in run.measurements:
        if (counts[m] if m == "accelerometer" else sum(counts[m].values())) == 0:
            raise _missing(run, m, et0, et1)


def build(problem, run, progress=None, truth_world: truth.Truth | None = None, checked=None) -> Scenario:
    """Simulate (or reuse) the truth and the observations of one Monte Carlo profile (run.seed).

    checked: what precheck() returned, if the caller ran it (the commands do, before any work); a TDM is
    read and checked here otherwise, still before any truth is propagated.
    """
    say = progress or (lambda msg: None)
    et0, et1 = arc_bounds(problem, run)
    if checked is None and run.observations_tdm is not None:  # simulated data are checked after simulation below
        checked = precheck(problem, run)
    if truth_world is None:
        if run.truth_kernels is not None:
            k = run.truth_kernels
            say("sampling ephemerides")
            eph = ephemeris.build_arc_ephemeris(problem, et0, et1)
            say("reading the truth from SPK + CK")
            truth_world = truth.read_kernels(problem, run.resolve(k.spk), run.resolve(k.ck), run.resolve(k.sclk), et0, et1, eph)
        else:
            truth_world = simulated_world(problem, et0, et1, say)
    eph = truth_world.eph
    dropped = {}
    if run.observations_tdm is not None:
        obs, dropped = checked
        say(f"read {len(obs.kind)} DSN points and {len(obs.dv_et_s)} accelerometer samples from {run.observations_tdm}")
        if any(dropped.values()):
            say("dropped observations outside the arc: " + ", ".join(f"{k} {v}" for k, v in dropped.items() if v))
    else:
        sched = truth_world.schedule or AttitudeSchedule.from_config(problem.attitude, et0, et1)
        passes = _planned_passes(problem, eph, sched)
        say(f"simulating {len(passes)} DSN passes and the accelerometer (seed {run.seed})")
        obs = tracking.simulate(problem, run, eph, truth_world, passes, run.seed, ephemeris.utc_second_grid)
    used = obs.select(run.measurements, _dropped_passes(problem, run))
    _check_types(run, used, et0, et1)
    return Scenario(problem, run, et0, et1, eph, truth_world, obs, used, dropped)


def _inside_arc(obs, eph, et0: float, et1: float):
    """Observations whose whole light-time path (and delta-V sample) lies inside the arc, and the counts dropped."""
    lt = np.linalg.norm(eph.earth_from_bennu(obs.et_s), axis=1) / SPEED_OF_LIGHT_MPS if len(obs.et_s) else np.zeros(0)
    keep = (obs.et_s - 2.0 * lt - obs.doppler_count_s >= et0) & (obs.et_s <= et1)
    keep_dv = (obs.dv_et_s >= et0) & (obs.dv_et_s + obs.dv_sample_s <= et1 + 1e-6)
    dropped = {"range": int(np.sum(~keep & (obs.kind == tracking.RANGE))),
               "doppler": int(np.sum(~keep & (obs.kind == tracking.DOPPLER))), "accelerometer": int(np.sum(~keep_dv))}
    kept = tracking.Observations(obs.kind[keep], obs.station[keep], obs.et_s[keep], obs.value[keep], obs.sigma[keep],
                                 obs.pass_number[keep], obs.dv_et_s[keep_dv], obs.dv_sc_mps[keep_dv],
                                 obs.dv_sigma_mps if keep_dv.any() else None, obs.doppler_count_s, obs.dv_sample_s,
                                 [p for p in obs.passes if np.any(keep & (obs.pass_number == p.number))])
    return kept, dropped
