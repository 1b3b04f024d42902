"""CCSDS Tracking Data Message (KVN) writing and strict reading.

Written: TIME_SYSTEM = UTC, TIMETAG_REF = RECEIVE, one segment per pass with
PARTICIPANT_1 = the DSN station, PATH = 1,2,1 (two-way), RANGE in km
(one-way-equivalent two-way range, RANGE_MODE = CONSTANT, no modulus) and
DOPPLER_INTEGRATED in km/s over INTEGRATION_INTERVAL ending at the time tag.
Accelerometer delta-V is a project extension: a segment whose data lines are
COMMENT lines ``COMMENT SLINAV_DV_SC <utc> <dvx> <dvy> <dvz>`` (m/s,
spacecraft frame, sample starting at the tag), so standard readers skip it.

Numbers are written as the exact decimal shift of the shortest repr of the
SI value, and times as UTC to the microsecond of whole-second epochs, so a
round trip reproduces every value bit for bit.
"""

from __future__ import annotations

import math
from decimal import Decimal
from pathlib import Path

import numpy as np

from . import ephemeris
from .tracking import DOPPLER, RANGE, Observations, Pass

SPACECRAFT = "OSIRIS-REX"


class TdmError(ValueError):
    """A TDM file is malformed; the message names the file and line."""


def _km(x_m: float) -> str:
    return str(Decimal(repr(float(x_m))).scaleb(-3))


def _m(text_km: str) -> float:
    return float(Decimal(text_km).scaleb(3))


def _utc(et: float) -> str:
    return ephemeris.utc_from_et(et, 6)


def format_tdm(obs: Observations, creation_utc: str = "2026-01-01T00:00:00") -> str:
    lines = ["CCSDS_TDM_VERS = 2.0", f"CREATION_DATE = {creation_utc}", "ORIGINATOR = SLINAV_OPT", ""]
    for p in obs.passes:
        sel = obs.pass_number == p.number
        if not sel.any():
            continue
        lines += ["META_START", "TIME_SYSTEM = UTC", f"PARTICIPANT_1 = {p.station}", f"PARTICIPANT_2 = {SPACECRAFT}",
                  "MODE = SEQUENTIAL", "PATH = 1,2,1", "TIMETAG_REF = RECEIVE",
                  f"INTEGRATION_INTERVAL = {obs.doppler_count_s:g}", "INTEGRATION_REF = END", "RANGE_MODE = CONSTANT",
                  "RANGE_MODULUS = 0", "RANGE_UNITS = km", f"START_TIME = {_utc(obs.et_s[sel].min())}",
                  f"STOP_TIME = {_utc(obs.et_s[sel].max())}",
                  "META_STOP", "DATA_START"]
        for k, t, v in zip(obs.kind[sel], obs.et_s[sel], obs.value[sel]):
            lines.append(f"{'RANGE' if k == RANGE else 'DOPPLER_INTEGRATED'} = {_utc(t)} {_km(v)}")
        lines += ["DATA_STOP", ""]
    if len(obs.dv_et_s):
        lines += ["META_START", "COMMENT slinav_opt extension: accelerometer delta-V, spacecraft frame, m/s,",
                  f"COMMENT sample of {obs.dv_sample_s:g} s starting at the tag, per-shot sigma {float(obs.dv_sigma_mps)!r} m/s^2",
                  "TIME_SYSTEM = UTC", f"PARTICIPANT_1 = {SPACECRAFT}", "MODE = SEQUENTIAL", "PATH = 1", "TIMETAG_REF = TRANSMIT",
                  "META_STOP", "DATA_START"]
        for t, dv in zip(obs.dv_et_s, obs.dv_sc_mps):
            lines.append(f"COMMENT SLINAV_DV_SC {_utc(t)} {float(dv[0])!r} {float(dv[1])!r} {float(dv[2])!r}")
        lines += ["DATA_STOP", ""]
    return "\n".join(lines)


def read_tdm(path, stations, range_sigma_m: float, doppler_sigma_mps: float, dv_sigma_mps: float | None = None) -> Observations:
    """Parse a TDM written by this tool or by a DSN-like source; all-or-nothing, errors name the line."""
    path = Path(path)
    try:
        raw_bytes = path.read_bytes()
    except FileNotFoundError:
        raise TdmError(f"{path}: file not found") from None
    except OSError as exc:
        raise TdmError(f"{path}: cannot read: {exc.strerror}") from None
    try:
        text = raw_bytes.decode("utf-8")
    except UnicodeDecodeError:
        text = None
    if text is None or "\x00" in text:
        raise TdmError(f"{path}: not a text file (a CCSDS TDM in KVN is plain text)")
    known = set(stations)
    kinds, sts, ets, vals, pnums, dv_t, dv = [], [], [], [], [], [], []
    passes: list[Pass] = []
    meta: dict = {}
    state = "header"
    count_s, sample_s = 60.0, 60.0
    last = {}

    def fail(i, why):
        raise TdmError(f"{path}:{i}: {why}")

    def number(i, s):
        try:
            x = float(s)
        except ValueError:
            fail(i, f"not a number: {s!r}")
        if not math.isfinite(x):
            fail(i, f"value must be finite, got {s}")
        return x

    def epoch(i, s):
        try:
            return ephemeris.et_from_utc(s)
        except Exception:
            fail(i, f"bad time tag {s!r}")

    for i, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line == "META_START":
            meta, state = {}, "meta"
            continue
        if line == "META_STOP":
            if meta.get("TIME_SYSTEM") != "UTC":
                fail(i, f"TIME_SYSTEM must be UTC, got {meta.get('TIME_SYSTEM')}")
            p1 = meta.get("PARTICIPANT_1")
            if p1 != SPACECRAFT and p1 not in known:
                fail(i, f"unknown station {p1!r} (problem stations: {', '.join(sorted(known))})")
            if p1 != SPACECRAFT:
                if meta.get("RANGE_UNITS", "km") != "km":
                    fail(i, f"RANGE_UNITS must be km, got {meta['RANGE_UNITS']}")
                if meta.get("TIMETAG_REF", "RECEIVE") != "RECEIVE":
                    fail(i, "TIMETAG_REF must be RECEIVE")
                path_ids = [x.strip() for x in meta.get("PATH", "1,2,1").split(",")]
                if len(path_ids) != 3 or path_ids[0] != path_ids[2] or path_ids[0] == path_ids[1]:
                    fail(i, f"PATH = {meta.get('PATH')}: only two-way tracking (e.g. PATH = 1,2,1) is modelled")
                seg_count_s = number(i, meta.get("INTEGRATION_INTERVAL", "60"))
                if seg_count_s <= 0:
                    fail(i, f"INTEGRATION_INTERVAL must be positive, got {seg_count_s:g}")
                if passes and seg_count_s != count_s:
                    fail(i, f"INTEGRATION_INTERVAL {seg_count_s:g} differs from the earlier segments' {count_s:g}")
                count_s = seg_count_s
                passes.append(Pass(len(passes) + 1, p1, epoch(i, meta["START_TIME"]) if "START_TIME" in meta else math.nan,
                                   epoch(i, meta["STOP_TIME"]) if "STOP_TIME" in meta else math.nan))
            state = "meta_done"
            continue
        if line == "DATA_START":
            if state != "meta_done":
                fail(i, "DATA_START without a metadata block")
            state, last = "data", {}
            continue
        if line == "DATA_STOP":
            state = "between"
            continue
        if "=" not in line and not line.startswith("COMMENT"):
            fail(i, f"expected KEY = value, got {line[:40]!r}")
        if line.startswith("COMMENT"):
            body = line[len("COMMENT"):].split()
            if state == "data" and body[:1] == ["SLINAV_DV_SC"]:
                if meta.get("PARTICIPANT_1") != SPACECRAFT:
                    fail(i, "accelerometer record in a station segment (PARTICIPANT_1 must be the spacecraft)")
                if len(body) != 5:
                    fail(i, "SLINAV_DV_SC needs a time tag and three components")
                t = epoch(i, body[1])
                if dv_t and t <= dv_t[-1]:
                    fail(i, "accelerometer epochs must increase strictly (unsorted or duplicate)")
                dv_t.append(t)
                dv.append([number(i, x) for x in body[2:]])
            elif state == "meta" and "per-shot sigma" in line and dv_sigma_mps is None:
                try:
                    dv_sigma_mps = float(line.split("per-shot sigma")[1].split()[0])
                except (IndexError, ValueError):
                    pass
            if state == "meta" and "sample of" in line:
                try:
                    sample_s = float(line.split("sample of")[1].split()[0])
                except (IndexError, ValueError):
                    pass
            continue
        key, value = (x.strip() for x in line.split("=", 1))
        if state == "meta":
            meta[key] = value
        elif state == "data":
            parts = value.split()
            if key not in ("RANGE", "DOPPLER_INTEGRATED"):
                fail(i, f"unsupported data keyword {key}")
            if meta.get("PARTICIPANT_1") == SPACECRAFT:
                fail(i, f"{key} record in the spacecraft's segment (station records need PARTICIPANT_1 = a station)")
            if len(parts) != 2:
                fail(i, f"{key} needs a time tag and a value")
            t = epoch(i, parts[0])
            if t <= last.get(key, -math.inf):
                fail(i, f"{key} epochs must increase strictly (unsorted or duplicate)")
            last[key] = t
            kinds.append(RANGE if key == "RANGE" else DOPPLER)
            sts.append(passes[-1].station)
            ets.append(t)
            number(i, parts[1])
            vals.append(_m(parts[1]))
            pnums.append(passes[-1].number)
        elif state == "header":
            if key == "CCSDS_TDM_VERS" and value not in ("1.0", "2.0"):
                fail(i, f"unsupported TDM version {value}")
        else:
            fail(i, f"{key} outside META or DATA block")
    if state in ("meta", "data", "meta_done"):
        raise TdmError(f"{path}: ends inside a {state.replace('_done', '')} block")
    pn = np.array(pnums, dtype=int)
    et_all = np.array(ets)
    for i, p in enumerate(passes):  # segments without START/STOP_TIME span their data
        if math.isnan(p.start_s) or math.isnan(p.end_s):
            sel = et_all[pn == p.number]
            if sel.size:
                passes[i] = Pass(p.number, p.station, float(sel.min()), float(sel.max()))
    kind = np.array(kinds, dtype=int)
    et = np.array(ets)
    order = np.lexsort((kind, et)) if len(et) else np.array([], dtype=int)
    sig = np.where(kind == RANGE, range_sigma_m, doppler_sigma_mps)
    return Observations(kind[order], np.array(sts, dtype=object)[order], et[order], np.array(vals)[order], sig[order],
                        np.array(pnums, dtype=int)[order], np.array(dv_t), np.array(dv).reshape(-1, 3),
                        dv_sigma_mps if dv_t else None, count_s, sample_s, passes)
