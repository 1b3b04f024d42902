"""Measurements: DSN passes, two-way range and Doppler with light time, accelerometer delta-V.

One definition of each measurement serves simulation and estimation:

* ``two_way_range_m`` gives the one-way-equivalent two-way range from the
  spacecraft position about Bennu at the bounce time and the two light-time
  geometry vectors; simulation solves the light time to convergence, the
  estimators hold it at the reference solution (its state dependence,
  ~1e-4 of a position change, is far below the noise);
* Doppler is the difference of two such ranges over the count interval;
* delta-V is the integral of the spacecraft-frame non-gravitational
  acceleration over a sample, through the sensor error model of the study's
  Eq. (3): dV = sum (I + Sigma + Lambda + Omega)(a_ng + b + v) dt.

The per-shot sigma is the standard deviation of the sample-mean
acceleration over one sample of ``sample_s``; the amplitude spectral
density of the same white noise is ASD = sigma * sqrt(sample_s)
(e.g. 1e-9 m/s^2 over 60 s is 7.75e-9 m/s^2/sqrt(Hz)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import algebra as al
from . import media
from .constants import GM_SHAPIRO_M3PS2, SPEED_OF_LIGHT_MPS

RANGE, DOPPLER = 0, 1
STREAMS = {"range": 11, "doppler": 12, "accelerometer": 13, "initial": 14, "parameters": 15}


def noise_generator(seed: int, stream: str) -> np.random.Generator:
    """Independent, reproducible stream per (profile seed, measurement type)."""
    return np.random.default_rng([seed, STREAMS[stream]])


XBAND_UPLINK_HZ = 7188.65e6  # OSIRIS-REx X-band uplink (FACTS.md), the default of tracking.uplink_hz; downlink = 880/749 of it


def doppler_hz_from_mps(range_rate_mps, uplink_hz: float = XBAND_UPLINK_HZ):
    """Two-way Doppler shift (Hz, positive for a receding spacecraft as a range rate) of a one-way-equivalent range rate.

    df = 2 (dr/dt) / c * f_down with f_down = M2 f_up, M2 the band's turnaround ratio (880/749 at X band,
    240/221 at S band): 0.1 mm/s is 5.63 mHz at X band.
    """
    return 2.0 * np.asarray(range_rate_mps) / SPEED_OF_LIGHT_MPS * uplink_hz * media.turnaround_ratio(uplink_hz)


def asd_from_sigma(sigma_mps2: float, sample_s: float) -> float:
    """Amplitude spectral density (m/s^2/sqrt(Hz)) of white noise with per-sample sigma."""
    return sigma_mps2 * math.sqrt(sample_s)


# ------------------------------------------------------------ models --
def two_way_range_m(r_sc_m, d_down_m, d_up_m):
    """(|r + d_down| + |r + d_up|) / 2, with d = R_bennu(t_bounce) - R_station(t_receive / t_transmit).

    Works on CasADi vectors and on numpy rows (N, 3) alike.
    """
    return 0.5 * (al.norm(r_sc_m + d_down_m) + al.norm(r_sc_m + d_up_m))


def _norm_difference(a_end, delta):
    """|a_end| - |a_end - delta| without cancellation: delta.(2 a_end - delta) / (|a_end| + |a_end - delta|)."""
    return al.dot(delta, 2.0 * a_end - delta) / (al.norm(a_end) + al.norm(a_end - delta))


def range_difference_m(r_end_m, r_start_m, d_down_end_m, d_up_end_m, dd_down_m, dd_up_m):
    """Two-way range at the end of a count minus at its start, free of the cancellation of two 1e11 m ranges.

    dd_* = d_*(end) - d_*(start), the change of the light-time geometry vectors
    over the count (formed once, in double, from the two solutions). Differencing
    two ranges of 1e11 m directly leaves 1.5e-5 m of rounding, 2.5e-7 m/s over
    60 s, which moves with the state and stalls an optimizer.
    """
    dr = r_end_m - r_start_m
    return 0.5 * (_norm_difference(r_end_m + d_down_end_m, dr + dd_down_m) + _norm_difference(r_end_m + d_up_end_m, dr + dd_up_m))


def taylor_position(r_m, v_mps, a_mps2, dt_s):
    """Position dt_s after a node from its state and acceleration (|dt| <= half a node step)."""
    return r_m + dt_s * v_mps + 0.5 * dt_s * dt_s * a_mps2


@dataclass(frozen=True)
class LightTimeModel:
    """How light time is computed: one setting shared by the simulation and both estimators.

    newtonian: straight-line light time in the barycentric frame. relativistic
    (Moyer 2003, ch. 8, as deep-space navigation computes it): each leg's light
    time adds the Shapiro delay (1 + gamma) GM / c^3 ln((r1 + r2 + r12) / (r1 + r2 - r12))
    of the named bodies, and the round trip measured by the station clock is
    the TDB round trip less the change of TDB - TAI between transmission and
    reception (the station keeps atomic time; TDB - TT is SPICE's
    periodic term).
    """

    relativistic: bool = False
    bodies: tuple = ("sun", "earth", "jupiter")
    station_time_scale: bool = True
    gamma: float = 1.0


NEWTONIAN = LightTimeModel()


def light_time_model(problem) -> LightTimeModel:
    trk = problem.tracking
    if trk.light_time == "newtonian":
        return NEWTONIAN
    return LightTimeModel(True, tuple(trk.shapiro_bodies), trk.station_time_scale)


def shapiro_delay_s(a_m, b_m, body_m, gm_m3ps2: float, gamma: float = 1.0):
    """Shapiro delay (s) of light between positions a and b (N, 3) passing a mass at body_m (N, 3)."""
    r1 = np.linalg.norm(a_m - body_m, axis=-1)
    r2 = np.linalg.norm(b_m - body_m, axis=-1)
    r12 = np.linalg.norm(a_m - b_m, axis=-1)
    return (1.0 + gamma) * gm_m3ps2 / SPEED_OF_LIGHT_MPS**3 * np.log((r1 + r2 + r12) / (r1 + r2 - r12))


def tdb_minus_tai_s(et_s):
    """TDB - TAI (s) at TDB epochs: 32.184 s + SPICE's periodic term K sin(E), E = M + EB sin M (from the LSK)."""
    import spiceypy as sp

    from . import ephemeris

    ephemeris.load_kernels()
    k = sp.gdpool("DELTET/K", 0, 1)[0]
    eb = sp.gdpool("DELTET/EB", 0, 1)[0]
    m0, m1 = sp.gdpool("DELTET/M", 0, 2)
    m = m0 + m1 * np.asarray(et_s, dtype=float)
    return sp.gdpool("DELTET/DELTA_T_A", 0, 1)[0] + k * np.sin(m + eb * np.sin(m))


@dataclass(frozen=True)
class LightTime:
    """Solved two-way light-time geometry for measurements received at et_receive_s.

    Bounce and transmit times are kept as offsets from the ephemeris reference
    epoch (``x_*_s``), which carry 1e-10 s where absolute epochs carry 1e-7 s.
    range_m = geometric range (two_way_range_m of the geometry vectors) +
    relativistic_m (Shapiro delays and the station clock's time scale, one-way
    equivalent; zero for Newtonian light time).
    """

    et_receive_s: np.ndarray
    x_receive_s: np.ndarray
    x_bounce_s: np.ndarray
    x_transmit_s: np.ndarray
    d_down_m: np.ndarray  # (N, 3)
    d_up_m: np.ndarray  # (N, 3)
    range_m: np.ndarray
    relativistic_m: np.ndarray

    @property
    def downlink_s(self):
        return self.x_receive_s - self.x_bounce_s

    @property
    def uplink_s(self):
        return self.x_bounce_s - self.x_transmit_s


def _delay(eph, model: LightTimeModel, a_m, b_m, x_s):
    """Sum of the model's Shapiro delays for the leg a -> b, bodies taken at offsets x_s."""
    if not model.relativistic:
        return 0.0
    total = 0.0
    for body in model.bodies:
        total = total + shapiro_delay_s(a_m, b_m, eph.body_ssb_rel(body, x_s), GM_SHAPIRO_M3PS2[body], model.gamma)
    return total


def solve_light_time(eph, station: str, et_receive_s, sc_position_rel, model: LightTimeModel = NEWTONIAN,
                     tol_s: float = 1e-12, max_iter: int = 12) -> LightTime:
    """Iterate the downlink then the uplink leg in the barycentric frame (TDB), Newtonian or relativistic.

    sc_position_rel(x) -> spacecraft about Bennu (N, 3) at offsets x from eph.t_ref
    (see Truth.position_rel_for). Each leg converges by a factor v/c ~ 1e-4 per
    iteration; iteration stops at tol_s or at rounding.
    """
    c = SPEED_OF_LIGHT_MPS
    t_r = np.atleast_1d(np.asarray(et_receive_s, dtype=float))
    x_r = t_r - eph.t_ref
    st_r = eph.station_ssb_rel(station, x_r)

    x_b = x_r - np.linalg.norm(eph.bennu.pos_rel(x_r) - st_r, axis=1) / c
    for _ in range(max_iter):
        sc_b = sc_position_rel(x_b) + eph.bennu.pos_rel(x_b)
        new = x_r - np.linalg.norm(sc_b - st_r, axis=1) / c - _delay(eph, model, sc_b, st_r, x_b)
        change = np.max(np.abs(new - x_b))
        x_b = new
        if change < tol_s:
            break
    bennu_b = eph.bennu.pos_rel(x_b)
    r_b = sc_position_rel(x_b)
    sc_b = r_b + bennu_b
    x_t = x_b - np.linalg.norm(sc_b - eph.station_ssb_rel(station, x_b), axis=1) / c
    for _ in range(max_iter):
        st_t = eph.station_ssb_rel(station, x_t)
        new = x_b - np.linalg.norm(sc_b - st_t, axis=1) / c - _delay(eph, model, st_t, sc_b, x_b)
        change = np.max(np.abs(new - x_t))
        x_t = new
        if change < tol_s:
            break
    d_down = bennu_b - st_r
    d_up = bennu_b - eph.station_ssb_rel(station, x_t)
    geometric = two_way_range_m(r_b, d_down, d_up)
    rel = np.zeros_like(geometric)
    if model.relativistic:
        st_t = eph.station_ssb_rel(station, x_t)
        rel = 0.5 * c * (_delay(eph, model, sc_b, st_r, x_b) + _delay(eph, model, st_t, sc_b, x_b))
        if model.station_time_scale:
            # the station clock (atomic time) measures the round trip less the change of TDB - TAI over it
            rel = rel - 0.5 * c * (tdb_minus_tai_s(t_r) - tdb_minus_tai_s(x_t + eph.t_ref))
    return LightTime(t_r, x_r, x_b, x_t, d_down, d_up, geometric + rel, rel)


def doppler_from_light_times(lt_end: LightTime, lt_start: LightTime, sc_position_rel, count_s: float):
    """Noise-free Doppler (m/s) from the two light-time solutions of a count (relativistic terms included)."""
    r_e, r_s = sc_position_rel(lt_end.x_bounce_s), sc_position_rel(lt_start.x_bounce_s)
    diff = range_difference_m(r_e, r_s, lt_end.d_down_m, lt_end.d_up_m,
                              lt_end.d_down_m - lt_start.d_down_m, lt_end.d_up_m - lt_start.d_up_m)
    return (diff + (lt_end.relativistic_m - lt_start.relativistic_m)) / count_s


def sensor_matrix(acc_cfg) -> np.ndarray:
    """I + Sigma (scale) + Lambda (misalignment, skew) + Omega (non-orthogonality, symmetric)."""
    sx, sy, sz = acc_cfg.scale_factor
    mx, my, mz = acc_cfg.misalignment_rad
    ox, oy, oz = acc_cfg.nonorthogonality_rad  # yz, xz, xy couplings
    lam = np.array([[0.0, -mz, my], [mz, 0.0, -mx], [-my, mx, 0.0]])
    omg = np.array([[0.0, oz, oy], [oz, 0.0, ox], [oy, ox, 0.0]])
    return np.eye(3) + np.diag([sx, sy, sz]) + lam + omg


# ------------------------------------------------------------ schedule --
@dataclass(frozen=True)
class Pass:
    number: int  # 1-based, in time order
    station: str
    start_s: float
    end_s: float


def plan_passes(eph, earth_windows, stations, mask_deg: float) -> list[Pass]:
    """One pass per HGA Earth-pointing window, from the station with the highest mean elevation."""
    mask = math.radians(mask_deg)
    passes = []
    for w in earth_windows:
        t = np.linspace(w.start_s, w.end_s, 61)
        best = max(stations, key=lambda s: float(np.mean(eph.elevation_rad(s, t))))
        up = eph.elevation_rad(best, t) > mask
        if not up.any():
            continue
        passes.append(Pass(len(passes) + 1, best, w.start_s, w.end_s))
    return passes


# -------------------------------------------------------- observations --
@dataclass
class Observations:
    """Time-tagged observations: DSN records and accelerometer samples (SI units, TDB seconds)."""

    kind: np.ndarray  # RANGE or DOPPLER
    station: np.ndarray  # station names (object array)
    et_s: np.ndarray  # receive time; for Doppler the end of the count interval
    value: np.ndarray  # range m (one-way equivalent) or range rate m/s
    sigma: np.ndarray
    pass_number: np.ndarray
    dv_et_s: np.ndarray  # start of each accelerometer sample
    dv_sc_mps: np.ndarray  # (M, 3)
    dv_sigma_mps: float | None
    doppler_count_s: float = 60.0
    dv_sample_s: float = 60.0
    passes: list[Pass] = field(default_factory=list)
    ignored: dict = field(default_factory=dict)  # records read but not used, per TDM keyword

    def select(self, types=("range", "doppler", "accelerometer"), drop_passes=()) -> "Observations":
        keep = np.zeros(len(self.kind), dtype=bool)
        if "range" in types:
            keep |= self.kind == RANGE
        if "doppler" in types:
            keep |= self.kind == DOPPLER
        keep &= ~np.isin(self.pass_number, list(drop_passes))
        acc = "accelerometer" in types and self.dv_sigma_mps is not None
        return Observations(self.kind[keep], self.station[keep], self.et_s[keep], self.value[keep], self.sigma[keep],
                            self.pass_number[keep], self.dv_et_s if acc else self.dv_et_s[:0],
                            self.dv_sc_mps if acc else self.dv_sc_mps[:0], self.dv_sigma_mps if acc else None,
                            self.doppler_count_s, self.dv_sample_s, [p for p in self.passes if p.number not in drop_passes])

    def counts(self) -> dict:
        out = {"range": {}, "doppler": {}, "accelerometer": int(len(self.dv_et_s))}
        for k, name in ((RANGE, "range"), (DOPPLER, "doppler")):
            sel = self.kind == k
            for st in sorted(set(self.station[sel])):
                out[name][st] = int(np.sum(self.station[sel] == st))
        return out


@dataclass(frozen=True)
class CleanObservables:
    """Noise-free observables along a truth: what every Monte Carlo profile shares.

    Computing them (light time for every DSN point, the true non-gravitational
    acceleration at every accelerometer quadrature point) is the expensive part
    of a simulation; the noise of a profile is added by :func:`add_noise`.
    """

    passes: tuple
    kind: np.ndarray
    station: np.ndarray
    et_s: np.ndarray
    value: np.ndarray  # noise-free range (m) or range rate (m/s)
    pass_number: np.ndarray
    counts_per_pass: tuple  # points per pass (range and Doppler each), in pass order
    dv_et_s: np.ndarray
    ng_sum_sc_mps2: np.ndarray  # (M, 3) sum over the quadrature points of the true NG acceleration


def clean_observables(problem, eph, truth, passes: list[Pass], et_grid) -> CleanObservables:
    """Noise-free range, Doppler and accelerometer inputs for the planned passes (see simulate)."""
    trk = problem.tracking
    kinds, stations, ets, values, pnums, counts = [], [], [], [], [], []
    sc_position_rel = truth.position_rel_for(eph)
    model = light_time_model(problem)
    med = media.media_model(problem)
    for p in passes:
        t = et_grid(p.start_s + trk.doppler_count_s, p.end_s, trk.cadence_s)
        t = t[eph.elevation_rad(p.station, t) > math.radians(trk.elevation_mask_deg)]
        lt_end = solve_light_time(eph, p.station, t, sc_position_rel, model)
        lt_start = solve_light_time(eph, p.station, t - trk.doppler_count_s, sc_position_rel, model)
        n = len(t)
        kinds += [np.full(n, RANGE), np.full(n, DOPPLER)]
        stations += [np.full(n, p.station, dtype=object)] * 2
        ets += [t, t]
        values += [lt_end.range_m + media.range_correction_m(med, eph, p.station, lt_end),
                   doppler_from_light_times(lt_end, lt_start, sc_position_rel, trk.doppler_count_s)
                   + media.doppler_correction_mps(med, eph, p.station, lt_end, lt_start, trk.doppler_count_s)]
        pnums += [np.full(n, p.number)] * 2
        counts.append(n)
    acc = problem.accelerometer
    t0, t1 = truth.et_s[0], truth.et_s[-1]
    dv_t = et_grid(t0, t1 - acc.sample_s, acc.sample_s)
    cat = (lambda xs, dt=float: np.concatenate(xs) if xs else np.array([], dtype=dt))
    return CleanObservables(tuple(passes), cat(kinds, int), cat(stations, object), cat(ets), cat(values), cat(pnums, int),
                            tuple(counts), dv_t, _true_ng_at_quadrature(truth, dv_t, acc).sum(axis=1))


def clean_key(problem) -> str:
    """What the noise-free observables depend on beyond the truth itself (the cache key of a truth's memo)."""
    trk, acc = problem.tracking, problem.accelerometer
    return repr((trk.elevation_mask_deg, trk.cadence_s, trk.doppler_count_s, acc.sample_s, acc.substeps,
                 light_time_model(problem), media.media_model(problem)))


def simulate(problem, run, eph, truth, passes: list[Pass], seed: int, et_grid) -> Observations:
    """Noise-bearing DSN and accelerometer observations along a truth.

    et_grid(start, end, step) gives measurement epochs that are whole UTC
    seconds (so TDM files reproduce them exactly). Noise is drawn for the full
    schedule from per-type streams of ``seed``: dropping passes or changing a
    sigma leaves every other realization unchanged. The noise-free part is
    computed once per truth and kept in ``truth.memo``.
    """
    return add_noise(problem, run, memo_clean_observables(problem, eph, truth, passes, et_grid), seed)


def memo_clean_observables(problem, eph, truth, passes: list[Pass], et_grid) -> CleanObservables:
    """The noise-free observables of these passes, computed once per truth and kept in ``truth.memo``."""
    key = ("clean_observables", clean_key(problem), tuple(passes))
    clean = truth.memo.get(key)
    if clean is None:
        clean = truth.memo[key] = clean_observables(problem, eph, truth, passes, et_grid)
    return clean


def add_noise(problem, run, clean: CleanObservables, seed: int) -> Observations:
    """One Monte Carlo profile: the seed's range, Doppler and accelerometer noise on the clean observables."""
    trk, acc = problem.tracking, problem.accelerometer
    g_rng, g_dop = noise_generator(seed, "range"), noise_generator(seed, "doppler")
    gain = 0.0 if run.noise_free else 1.0
    noise = np.empty(len(clean.kind))
    sigma = np.where(clean.kind == RANGE, trk.range_sigma_m, trk.doppler_sigma_mps)
    off = 0
    for n in clean.counts_per_pass:  # the draw order of the streams: pass by pass
        noise[off : off + n] = trk.range_sigma_m * g_rng.standard_normal(n)
        noise[off + n : off + 2 * n] = trk.doppler_sigma_mps * g_dop.standard_normal(n)
        off += 2 * n
    values = clean.value + gain * noise
    order = np.lexsort((clean.kind, clean.et_s)) if len(clean.kind) else np.array([], dtype=int)
    dv = delta_v_from_sums(clean.ng_sum_sc_mps2, acc, None if gain == 0 else run.accelerometer_sigma_mps2,
                           noise_generator(seed, "accelerometer"))
    return Observations(clean.kind[order], clean.station[order], clean.et_s[order], values[order], sigma[order],
                        clean.pass_number[order], clean.dv_et_s, dv, run.accelerometer_sigma_mps2, trk.doppler_count_s,
                        acc.sample_s, list(clean.passes))


def quadrature_epochs(sample_start_s, sample_s: float, substeps: int) -> np.ndarray:
    """(M, substeps) midpoint epochs of each delta-V sample: one definition for truth and filter."""
    return np.asarray(sample_start_s)[:, None] + (np.arange(substeps)[None, :] + 0.5) * (sample_s / substeps)


def _true_ng_at_quadrature(truth, dv_et_s, acc_cfg) -> np.ndarray:
    """True non-gravitational acceleration (spacecraft frame) at every quadrature point, (M, substeps, 3)."""
    t_sub = quadrature_epochs(dv_et_s, acc_cfg.sample_s, acc_cfg.substeps).ravel()
    return sum(truth.ng_sc(t_sub, body_light_stride=acc_cfg.substeps).values()).reshape(len(dv_et_s), acc_cfg.substeps, 3)


def delta_v_from_sums(ng_sum_sc_mps2, acc_cfg, sigma_mps2, gen: np.random.Generator) -> np.ndarray:
    """Eq. (3) from the quadrature sum of the true NG acceleration: M (sum a_ng + n b + sum v) dt.

    The sensor model is linear, so the sum over substeps can be taken first.
    Noise is drawn as standard normals even when sigma is None, so that the
    stream stays aligned across configurations with and without the sensor.
    """
    n_sub = acc_cfg.substeps
    z = gen.standard_normal((len(ng_sum_sc_mps2), n_sub, 3)).sum(axis=1)
    sigma_sub = (sigma_mps2 or 0.0) * math.sqrt(n_sub)  # per-substep sigma whose sample mean has sigma
    meas = ng_sum_sc_mps2 + n_sub * np.asarray(acc_cfg.bias_mps2) + sigma_sub * z
    return meas @ sensor_matrix(acc_cfg).T * (acc_cfg.sample_s / n_sub)


def noise_free_delta_v(truth, dv_et_s, acc_cfg) -> np.ndarray:
    """The ideal sensor's delta-V over each sample (same quadrature, no errors)."""
    return _true_ng_at_quadrature(truth, dv_et_s, acc_cfg).sum(axis=1) * (acc_cfg.sample_s / acc_cfg.substeps)


# ------------------------------------------- computed measurements (CasADi) --
def _node_position(x, gravity, gm, w_rad, sun, a_ng, tau):
    """Third-order Taylor step from a node; the jerk is the point-mass gravity gradient times the velocity.

    The SH and NG parts of the jerk are < 1 % of it at Bennu (< 1e-9 m over 60 s).
    """
    a_gm, a_sh, a_sun = gravity(x[:3], w_rad, sun, gm)
    r, v = x[:3], x[3:6]
    rn = al.norm(r)
    jerk = -gm / rn**3 * (v - 3.0 * al.dot(r, v) / (rn * rn) * r)
    return taylor_position(r, v, a_gm + a_sh + a_sun + a_ng, tau) + tau * tau * tau / 6.0 * jerk


def range_function(gravity):
    """Computed range minus the reference range, from the node state nearest the bounce time.

    menv = [tau_s, d_down (3), d_up (3), r_ref_bounce (3), w_rad, sun_eme_m (3), a_ng_eme (3)]: tau is
    the bounce time minus the node time; the position there follows from the node
    state, its gravity and gravity gradient by a third-order Taylor step (|tau| <= 30 s: < 1e-7 m).
    The output is range(x) - range(r_ref) formed without cancellation, so that the
    observed-minus-computed of a 1e11 m range carries no rounding that moves with x.
    """
    import casadi as ca

    x, gm, menv = ca.SX.sym("x", 6), ca.SX.sym("gm_m3ps2"), ca.SX.sym("menv", 17)
    r = _node_position(x, gravity, gm, menv[10], menv[11:14], menv[14:17], menv[0])
    delta = r - menv[7:10]
    out = 0.5 * (_norm_difference(r + menv[1:4], delta) + _norm_difference(r + menv[4:7], delta))
    f = ca.Function("range_minus_ref_m", [x, gm, menv], [out])
    assert not f.has_free()
    return f


def doppler_function(gravity):
    """Computed Doppler: range change over the count / count time, both ends from one node.

    menv = [tau_end, d_down_end (3), d_up_end (3), tau_start, dd_down (3), dd_up (3), w_rad, sun (3), a_ng (3), count_s]
    with dd = d(end) - d(start) (see range_difference_m). The modelled non-gravitational
    acceleration enters the Taylor step: without it SRP alone biases Doppler by ~1e-6 m/s.
    """
    import casadi as ca

    x, gm, menv = ca.SX.sym("x", 6), ca.SX.sym("gm_m3ps2"), ca.SX.sym("menv", 22)
    w_rad, sun, a_ng = menv[14], menv[15:18], menv[18:21]
    r_e = _node_position(x, gravity, gm, w_rad, sun, a_ng, menv[0])
    r_s = _node_position(x, gravity, gm, w_rad, sun, a_ng, menv[7])
    diff = range_difference_m(r_e, r_s, menv[1:4], menv[4:7], menv[8:11], menv[11:14])
    f = ca.Function("doppler_mps", [x, gm, menv], [diff / menv[21]])
    assert not f.has_free()
    return f


def delta_v_function():
    """Computed delta-V over one sample: (ng_scale * modelled mean NG + stochastic + bias) * T, spacecraft frame.

    menv = [modelled mean NG over the sample (3), sample_s].
    """
    import casadi as ca

    w, k_ng, bias, menv = ca.SX.sym("w_sc", 3), ca.SX.sym("ng_scale"), ca.SX.sym("bias", 3), ca.SX.sym("menv", 4)
    f = ca.Function("delta_v_mps", [w, k_ng, bias, menv], [(k_ng * menv[:3] + w + bias) * menv[3]])
    assert not f.has_free()
    return f
