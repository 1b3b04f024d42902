"""Attitude profiles: science pointing, daily HGA Earth-pointing, imaging sweeps.

Spacecraft frame (study Sec. 2): +X through the HGA, +Z along the low-gain
antenna face (nadir in science attitude), +Y completes. Science: +Z nadir,
+X as close to the Sun as nadir allows. Earth pointing: +X at Earth, +Z as
close to nadir as that allows. Slews rotate along the shortest arc with a
smooth (cosine) profile; Orbit A's imaging sweeps rock +Z across Bennu about
+X. The same Earth-pointing windows set the DSN passes (measurements/schedules.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.core.extending import intrinsic

from ..core.arrays import kernel_array

SCIENCE, SLEW, EARTH, IMAGING = 0, 1, 2, 3


@dataclass(frozen=True)
class Window:
    start_s: float
    end_s: float


def earth_dcm(r_eme_m, earth_eme_m, sun_eme_m=None, secondary: str = "nadir"):
    """+X (HGA) at Earth; +Z as close to nadir (secondary 'nadir'), to the Sun ('sun') or away from it ('anti_sun')
    as that allows. With the Sun as secondary it stays in the X-Z plane: the Y-axis array gimbals see it face on."""
    r, earth = _rows(r_eme_m), _rows(earth_eme_m)
    sun = r if sun_eme_m is None else _rows(sun_eme_m)  # not read with the nadir secondary
    out = np.empty((len(r), 3, 3))
    _earth_many(r, earth, sun, SECONDARY_CODE[secondary], out)
    return out


def _rows(x) -> np.ndarray:
    return kernel_array(np.atleast_2d(np.asarray(x, dtype=float)))


def earth_windows(et_start_s: float, et_end_s: float, att_cfg) -> list[Window]:
    """Daily HGA Earth-pointing windows (slews outside them) wholly inside the arc."""
    out = []
    day = 0
    while True:
        start = et_start_s + day * 86400.0 + att_cfg.daily_pass_start_h * 3600.0
        end = start + att_cfg.pass_duration_h * 3600.0
        if start - att_cfg.slew_duration_s > et_end_s:
            return out
        if start - att_cfg.slew_duration_s >= et_start_s and end + att_cfg.slew_duration_s <= et_end_s:
            out.append(Window(start, end))
        day += 1


def imaging_windows(et_start_s: float, et_end_s: float, att_cfg, earth: list[Window]) -> list[Window]:
    """Imaging sweeps spaced evenly in the science time between Earth-pointing windows."""
    n = att_cfg.imaging_sweeps_per_day
    if n == 0:
        return []
    out = []
    bounds = [et_start_s] + [x for w in earth for x in (w.start_s - att_cfg.slew_duration_s, w.end_s + att_cfg.slew_duration_s)] + [et_end_s]
    for a, b in zip(bounds[0::2], bounds[1::2]):
        count = int(round(n * (b - a) / 86400.0))
        for k in range(count):
            centre = a + (k + 0.5) * (b - a) / count
            half = att_cfg.imaging_sweep_duration_s / 2.0
            if centre - half > a and centre + half < b:
                out.append(Window(centre - half, centre + half))
    return out


def slew_dcm(dcm_from, dcm_to, frac):
    """Attitude a fraction frac (N,) of the way along the shortest rotation from dcm_from to dcm_to (N, 3, 3 each).

    The rotation taking the first attitude to the second, in the first's own axes, is
    dcm_from dcm_to^T; a fraction of its rotation vector is applied on the right of
    the first attitude's sc-to-EME rotation.
    """
    dcm_from, dcm_to = np.asarray(dcm_from, dtype=float), np.asarray(dcm_to, dtype=float)
    out = np.empty_like(dcm_from)
    for i in range(len(dcm_from)):
        _slew_one(dcm_from[i], dcm_to[i], float(frac[i]), out[i])
    return out


# ------------------------------------------------- compiled kernels --
# One attitude per right-hand side of the truth, and tens of thousands for the accelerometer's quadrature: the
# schedule's geometry is written as scalar kernels (numba) that both call. Rotation arithmetic follows SciPy's
# Rotation (Shepperd's quaternion, rotation vector with its small-angle series) step by step.
@njit(cache=True, inline="always")
def _unit3(x, y, z):
    n = math.sqrt(x * x + y * y + z * z)
    return x / n, y / n, z / n


@njit(cache=True, inline="always")
def _frame_rows(out, x0, x1, x2, z0, z1, z2):
    out[0, 0], out[0, 1], out[0, 2] = x0, x1, x2
    out[2, 0], out[2, 1], out[2, 2] = z0, z1, z2
    out[1, 0] = z1 * x2 - z2 * x1
    out[1, 1] = z2 * x0 - z0 * x2
    out[1, 2] = z0 * x1 - z1 * x0


@njit(cache=True)
def _primary_secondary(out, p0, p1, p2, s0, s1, s2):
    x0, x1, x2 = _unit3(p0, p1, p2)
    d = s0 * x0 + s1 * x1 + s2 * x2
    z0, z1, z2 = _unit3(s0 - d * x0, s1 - d * x1, s2 - d * x2)
    _frame_rows(out, x0, x1, x2, z0, z1, z2)


@njit(cache=True)
def _science_one(r, sun, out):
    z0, z1, z2 = _unit3(-r[0], -r[1], -r[2])
    d = sun[0] * z0 + sun[1] * z1 + sun[2] * z2
    x0, x1, x2 = _unit3(sun[0] - d * z0, sun[1] - d * z1, sun[2] - d * z2)
    _frame_rows(out, x0, x1, x2, z0, z1, z2)


@njit(cache=True)
def _earth_one(r, earth, sun, secondary, out):
    """secondary: 0 nadir, 1 Sun, 2 away from the Sun (earth_dcm)."""
    if secondary == 0:
        s0, s1, s2 = -r[0], -r[1], -r[2]
    elif secondary == 1:
        s0, s1, s2 = sun[0] - r[0], sun[1] - r[1], sun[2] - r[2]
    else:
        s0, s1, s2 = -(sun[0] - r[0]), -(sun[1] - r[1]), -(sun[2] - r[2])
    _primary_secondary(out, earth[0] - r[0], earth[1] - r[1], earth[2] - r[2], s0, s1, s2)


@njit(cache=True)
def _quat_from_matrix(m, q):
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    choice, best = 3, tr
    for i in range(2, -1, -1):  # argmax, first of equals
        if m[i, i] >= best:
            choice, best = i, m[i, i]
    if choice == 3:
        q[0], q[1], q[2], q[3] = m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1], 1 + tr
    else:
        i = choice
        j, k = (i + 1) % 3, (i + 2) % 3
        q[i] = 1 - tr + 2 * m[i, i]
        q[j] = m[j, i] + m[i, j]
        q[k] = m[k, i] + m[i, k]
        q[3] = m[k, j] - m[j, k]
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    for i in range(4):
        q[i] /= n


@njit(cache=True)
def _matrix_from_rotvec(v0, v1, v2, out):
    angle = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    if angle <= 1e-3:
        a2 = angle * angle
        scale = 0.5 - a2 / 48 + a2 * a2 / 3840
    else:
        scale = math.sin(angle / 2) / angle
    x, y, z, w = v0 * scale, v1 * scale, v2 * scale, math.cos(angle / 2)
    x2, y2, z2, w2 = x * x, y * y, z * z, w * w
    xy, zw, xz, yw, yz, xw = x * y, z * w, x * z, y * w, y * z, x * w
    out[0, 0], out[0, 1], out[0, 2] = x2 - y2 - z2 + w2, 2 * (xy - zw), 2 * (xz + yw)
    out[1, 0], out[1, 1], out[1, 2] = 2 * (xy + zw), -x2 + y2 - z2 + w2, 2 * (yz - xw)
    out[2, 0], out[2, 1], out[2, 2] = 2 * (xz - yw), 2 * (yz + xw), -x2 - y2 + z2 + w2


@intrinsic
def _fma(typingctx, a, b, c):
    """a * b + c rounded once (LLVM's fma)."""
    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        return builder.call(cgutils.get_or_insert_function(builder.module, ir.FunctionType(d, [d, d, d]), "llvm.fma.f64"), args)
    return types.float64(types.float64, types.float64, types.float64), codegen


@njit(cache=True, inline="always")
def _dot3(a0, b0, a1, b1, a2, b2):
    """a . b as BLAS's dgemm forms it for 3 x 3 products (fused multiply-adds in index order): the slew's DCMs stay
    the ones SciPy's matrix products gave, without compiling numba's BLAS binding (seconds, on every install)."""
    return _fma(a2, b2, _fma(a1, b1, a0 * b0))


@njit(cache=True)
def _slew_one(dcm_from, dcm_to, frac, out):
    """slew_dcm for one attitude: out = part^T dcm_from, part the fraction frac of the rotation dcm_from dcm_to^T."""
    rel = np.empty((3, 3))
    for i in range(3):
        for k in range(3):
            rel[i, k] = _dot3(dcm_from[i, 0], dcm_to[k, 0], dcm_from[i, 1], dcm_to[k, 1], dcm_from[i, 2], dcm_to[k, 2])
    q = np.empty(4)
    _quat_from_matrix(rel, q)
    if q[3] < 0:
        for i in range(4):
            q[i] = -q[i]
    ax = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2])
    angle = 2 * math.atan2(ax, q[3])
    if angle <= 1e-3:
        a2 = angle * angle
        scale = 2 + a2 / 12 + 7 * a2 * a2 / 2880
    else:
        scale = angle / math.sin(angle / 2.0)
    part = np.empty((3, 3))
    _matrix_from_rotvec(scale * q[0] * frac, scale * q[1] * frac, scale * q[2] * frac, part)
    for i in range(3):
        for k in range(3):
            out[i, k] = _dot3(part[0, i], dcm_from[0, k], part[1, i], dcm_from[1, k], part[2, i], dcm_from[2, k])


@njit(cache=True)
def attitude_one(t, r, sun, earth, earth_windows, imaging_windows, slew_s, sweep_rad, secondary, out):
    """dcm_sc_from_eme (into out) and mode at epoch t: the schedule of AttitudeSchedule.tables() for one state."""
    _science_one(r, sun, out)
    mode = SCIENCE
    tmp = np.empty((3, 3))
    for w in range(earth_windows.shape[0]):
        start, end = earth_windows[w, 0], earth_windows[w, 1]
        if t < start - slew_s or t > end + slew_s:
            continue
        frac = 1.0
        if slew_s > 0:
            if t < start:
                frac = 0.5 * (1 - math.cos(math.pi * (t - (start - slew_s)) / slew_s))
            elif t > end:
                frac = 0.5 * (1 + math.cos(math.pi * (t - end) / slew_s))
        _earth_one(r, earth, sun, secondary, tmp)
        if frac < 1.0:
            cur = out.copy()
            _slew_one(cur, tmp, frac, out)
            mode = SLEW
        else:
            for i in range(3):
                for k in range(3):
                    out[i, k] = tmp[i, k]
            mode = EARTH
    for w in range(imaging_windows.shape[0]):
        start, end = imaging_windows[w, 0], imaging_windows[w, 1]
        if t < start or t > end:
            continue
        tau = (t - start) / (end - start)
        angle = sweep_rad * math.sin(2 * math.pi * tau) * math.sin(math.pi * tau)
        _matrix_from_rotvec(angle, 0.0, 0.0, tmp)  # the rock about spacecraft +X
        cur = out.copy()
        for i in range(3):
            for k in range(3):
                acc = 0.0
                for j in range(3):
                    acc += tmp[j, i] * cur[j, k]
                out[i, k] = acc
        mode = IMAGING
    return mode


@njit(cache=True)
def _attitude_many(et, r, sun, earth, earth_windows, imaging_windows, slew_s, sweep_rad, secondary, dcm, mode):
    for i in range(et.shape[0]):
        mode[i] = attitude_one(et[i], r[i], sun[i], earth[i], earth_windows, imaging_windows, slew_s, sweep_rad,
                               secondary, dcm[i])


@njit(cache=True)
def _earth_many(r, earth, sun, secondary, out):
    for i in range(r.shape[0]):
        _earth_one(r[i], earth[i], sun[i], secondary, out[i])


SECONDARY_CODE = {"nadir": 0, "sun": 1, "anti_sun": 2}


@dataclass(frozen=True)
class AttitudeSchedule:
    """When the spacecraft is in which attitude; the DCM follows from geometry at each time."""

    earth_windows: list[Window]
    imaging_windows: list[Window]
    slew_duration_s: float
    sweep_amplitude_rad: float
    earth_secondary: str = "nadir"

    @classmethod
    def from_config(cls, att_cfg, et_start_s: float, et_end_s: float) -> "AttitudeSchedule":
        wins = earth_windows(et_start_s, et_end_s, att_cfg)
        return cls(wins, imaging_windows(et_start_s, et_end_s, att_cfg, wins), att_cfg.slew_duration_s,
                   math.radians(att_cfg.imaging_sweep_amplitude_deg), att_cfg.earth_pointing_secondary)

    def phases(self, et_start_s: float, et_end_s: float) -> list[tuple[float, float, int]]:
        """(start, end, mode) of every attitude phase covering [et_start_s, et_end_s], in time order."""
        slew = self.slew_duration_s
        marks = []
        for w in self.earth_windows:
            marks += [(w.start_s - slew, w.start_s, SLEW), (w.start_s, w.end_s, EARTH), (w.end_s, w.end_s + slew, SLEW)]
        marks += [(w.start_s, w.end_s, IMAGING) for w in self.imaging_windows]
        cuts = sorted({et_start_s, et_end_s, *[t for a, b, _ in marks for t in (a, b) if et_start_s < t < et_end_s]})
        out = []
        for a, b in zip(cuts[:-1], cuts[1:]):
            if b <= a:
                continue
            mid = 0.5 * (a + b)
            mode = next((m for lo, hi, m in marks if lo <= mid < hi), SCIENCE)
            if out and out[-1][2] == mode and out[-1][1] == a:
                out[-1] = (out[-1][0], b, mode)
            else:
                out.append((a, b, mode))
        return out

    def dcm_sc_from_eme(self, et_s, r_eme_m, sun_eme_m, earth_eme_m):
        """Attitude (N, 3, 3) at et_s (N,) for spacecraft, Sun and Earth positions about Bennu (N, 3)."""
        return self.evaluate(et_s, r_eme_m, sun_eme_m, earth_eme_m)[0]

    def tables(self) -> tuple:
        """The schedule as arrays for attitude_one: Earth windows (K, 2), imaging windows (M, 2), slew (s),
        sweep amplitude (rad), secondary-axis code."""
        def spans(ws):
            return np.array([(w.start_s, w.end_s) for w in ws], dtype=float).reshape(-1, 2)

        return (spans(self.earth_windows), spans(self.imaging_windows), float(self.slew_duration_s),
                float(self.sweep_amplitude_rad), SECONDARY_CODE[self.earth_secondary])

    def evaluate(self, et_s, r_eme_m, sun_eme_m, earth_eme_m):
        """(dcm_sc_from_eme (N, 3, 3), mode (N,)) at et_s (N,) for spacecraft, Sun and Earth about Bennu (N, 3)."""
        et_s = kernel_array(np.atleast_1d(np.asarray(et_s, dtype=float)))
        r, sun, earth = (kernel_array(np.broadcast_to(np.atleast_2d(np.asarray(x, dtype=float)), (len(et_s), 3)))
                         for x in (r_eme_m, sun_eme_m, earth_eme_m))
        dcm = np.empty((len(et_s), 3, 3))
        mode = np.empty(len(et_s), dtype=np.int8)
        _attitude_many(et_s, r, sun, earth, *self.tables(), dcm, mode)
        return dcm, mode
