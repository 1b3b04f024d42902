"""The truth's right-hand side for one state: a geometry kernel (numba) feeding one compiled CasADi Function.

The truth integrates some 2,300 right-hand sides a day, one state each. Through the batch routines
(AttitudeSchedule.evaluate, ng_accelerations_sc, the ephemeris splines) most of a call is Python and small-array
work around microseconds of arithmetic. Here one numba call interpolates the Sun and the Earth, sets the attitude
and works out the dish's lit facets and bounce and Bennu's light (the same kernels the batch routines loop over),
and one compiled call of models.state_acceleration_function (the generic force models) gives the acceleration.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..core import compiled, interrupt
from ..environment import models
from ..environment.attitude import attitude_one
from ..environment.ephemeris import EphemerisError, hermite_row
from ..environment.forces import body_light_row, dish_bounce_row, dish_lit_row


@njit(cache=True)
def _geometry(t, x_rel, r, sun_x, sun_c, earth_x, earth_c, earth_windows, imaging_windows, slew_s, sweep_rad,
              secondary, dish_c, dish_n, dish_w, depth_m, focal_m, dish_on, body_c, body_n, body_a, light_on, g):
    """The geometry vector (models.geometry_width) of epoch t (x_rel: its offset from the ephemeris' t_ref)."""
    k = dish_c.shape[0]
    sun = g[0:3]
    hermite_row(x_rel, sun_x, sun_c, sun)
    earth = np.empty(3)
    hermite_row(x_rel, earth_x, earth_c, earth)
    dcm = np.empty((3, 3))
    attitude_one(t, r, sun, earth, earth_windows, imaging_windows, slew_s, sweep_rad, secondary, dcm)
    for i in range(3):
        for j in range(3):
            g[3 + 3 * i + j] = dcm[i, j]
    tx, ty, tz = sun[0] - r[0], sun[1] - r[1], sun[2] - r[2]
    d = math.sqrt(tx * tx + ty * ty + tz * tz)
    tx, ty, tz = tx / d, ty / d, tz / d
    sx = dcm[0, 0] * tx + dcm[0, 1] * ty + dcm[0, 2] * tz
    sy = dcm[1, 0] * tx + dcm[1, 1] * ty + dcm[1, 2] * tz
    sz = dcm[2, 0] * tx + dcm[2, 1] * ty + dcm[2, 2] * tz
    lit = g[12:12 + k]
    bounce = g[12 + k:15 + k]
    if dish_on:
        dish_lit_row(dish_c, dish_n, sx, sy, sz, depth_m, focal_m, lit)
        dish_bounce_row(dish_c, dish_n, dish_w, sx, sy, sz, lit, depth_m, focal_m, bounce)
    else:
        lit[:] = 1.0
        bounce[:] = 0.0
    d_eme = g[16 + k:19 + k]
    if light_on:
        n_sun = math.sqrt(sun[0] * sun[0] + sun[1] * sun[1] + sun[2] * sun[2])
        u_sun = np.empty(3)
        for i in range(3):
            u_sun[i] = sun[i] / n_sun
        g[15 + k] = body_light_row(r, u_sun, body_c, body_n, body_a, d_eme)
    else:
        g[15 + k] = 0.0
        d_eme[0], d_eme[1], d_eme[2] = 1.0, 0.0, 0.0


class StateRhs:
    """dy/dt of y = [r_eme_m, v_eme_mps] under the truth model set: a callable for scipy's solve_ivp.

    Valid inside the ephemeris' sampled span (checked for the span asked at construction).
    """

    def __init__(self, mdl: models.ModelSet, gravity, body, eph, schedule, gm_m3ps2: float, et_span_s):
        sun, earth = eph.about_bennu()
        self._t_ref = sun.t_ref
        for et in et_span_s:
            sun.pos(np.array([et]))  # EphemerisError outside the sampled span, before any step
        if sun.t_ref != earth.t_ref:
            raise EphemerisError("the Sun and the Earth are sampled on different grids")
        dish = mdl.dish
        first = dish["first"]
        dish_on = mdl.self_shadowing or mdl.single_bounce
        weights = np.ascontiguousarray(mdl.plates.specular[first:] * mdl.plates.areas_m2[first:])
        facets = models.bennu_facets(mdl)
        self._tables = (*sun.table(), *earth.table(), *schedule.tables(),
                        np.ascontiguousarray(dish["centres"], dtype=float),
                        np.ascontiguousarray(dish["normals"], dtype=float), weights, float(dish["depth_m"]),
                        float(dish["focal_m"]), dish_on, *(np.ascontiguousarray(a) for a in facets),
                        bool(mdl.albedo_enabled))
        self._g = np.zeros(models.geometry_width(mdl))
        fn = models.state_acceleration_function(mdl, gravity, f"{gravity.name()}_state")
        self._acc = compiled.Evaluator(compiled.compiled(fn))
        self._body, self._gm = body, float(gm_m3ps2)
        self.evaluations = 0

    def acceleration(self, t: float, r) -> np.ndarray:
        r = np.ascontiguousarray(r, dtype=float)
        _geometry(t, t - self._t_ref, r, *self._tables, self._g)
        return self._acc(r, self._body.w_rad(t), self._gm, self._g)[0]

    def __call__(self, t, y):
        interrupt.check()
        self.evaluations += 1
        out = np.empty(6)
        out[:3] = y[3:]
        out[3:] = self.acceleration(t, y[:3])
        return out
