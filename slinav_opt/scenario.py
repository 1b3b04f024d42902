"""One scenario: ephemeris, truth and observations for a problem and a run configuration."""

from __future__ import annotations

from dataclasses import dataclass

from . import cache, ephemeris, tracking, truth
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
        passes = _planned_passes(problem, eph, world.schedule)
        key = ("clean_observables", tracking.clean_key(problem), tuple(passes))
        world.memo[key] = tracking.clean_observables(problem, eph, world, passes, ephemeris.utc_second_grid)
        return world

    key = cache.truth_key(problem, et0, et1)
    return cache.cached(key, build_world)


def build(problem, run, progress=None, truth_world: truth.Truth | None = None) -> Scenario:
    """Simulate (or reuse) the truth and the observations of one Monte Carlo profile (run.seed)."""
    say = progress or (lambda msg: None)
    et0, et1 = arc_bounds(problem, run)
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
    if run.observations_tdm is not None:
        from . import tdm

        say(f"reading observations from {run.observations_tdm}")
        trk = problem.tracking
        obs = tdm.read_tdm(run.resolve(run.observations_tdm), [s.name for s in problem.stations], trk.range_sigma_m,
                           trk.doppler_sigma_mps, run.accelerometer_sigma_mps2)
    else:
        sched = truth_world.schedule or AttitudeSchedule.from_config(problem.attitude, et0, et1)
        passes = _planned_passes(problem, eph, sched)
        say(f"simulating {len(passes)} DSN passes and the accelerometer (seed {run.seed})")
        obs = tracking.simulate(problem, run, eph, truth_world, passes, run.seed, ephemeris.utc_second_grid)
    drop = problem.tracking.reduced_drop_passes if run.dsn == "reduced" else ()
    used = obs.select(run.measurements, drop)
    return Scenario(problem, run, et0, et1, eph, truth_world, obs, used)
