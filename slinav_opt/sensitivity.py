"""The weighting report of a sensitivity study: RMS and NEES over every pair of knobs, with the consistent region.

A study with ``pairs:`` (config.Study) moves at most two knobs away from their
nominal values at once, so each pair of knobs has its full grid with the
others at nominal. For every group of the remaining axes (orbit, estimator,
...) this draws, per pair, a heat map of the RMS position error magnitude
sqrt(R^2 + T^2 + N^2) and one of the position NEES mean, and outlines the
cells whose NEES mean lies inside its 95 % band.

The band treats each profile's time-averaged NEES as one chi-square sample
with 3 degrees of freedom (errors are correlated along an arc, so this is
the widest honest band): K profiles give [chi2(0.025, 3K), chi2(0.975, 3K)] / K.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np

from .config import GRAVITY_COEFFICIENT, axis_label, axis_values, is_scale_axis
from .study import label_columns
from .studyreport import GRADES, reading_notes


def nees_band(profiles: int, dof: int = 3, level: float = 0.95) -> tuple[float, float]:
    """95 % band of the mean of `profiles` chi-square(dof) samples."""
    from scipy.stats import chi2

    k = dof * profiles
    a = (1.0 - level) / 2.0
    return float(chi2.ppf(a, k) / profiles), float(chi2.ppf(1.0 - a, k) / profiles)


def _labels(study, key) -> list:
    return [axis_label(study.axes[key], v) for v in axis_values(study.axes[key])]


def _nominal(study, key):
    return axis_label(study.axes[key], study.pairs[key])


def _same(a, b) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return math.isclose(float(a), float(b), rel_tol=1e-12)
    return str(a) == str(b)


def cell_metrics(cell: dict) -> dict:
    """RMS |RTN|, NEES mean, 3-sigma fraction, profiles that succeeded, and whether NEES is inside its band."""
    ok = cell["n_runs"] - cell["n_failed"]
    if not ok or cell["rms_r_m"] == "":
        return {"rms_m": math.nan, "nees": math.nan, "in3": math.nan, "ok_runs": 0, "nees_in_band": False,
                "nis_dsn": math.nan}
    lo, hi = nees_band(ok)
    nees = float(cell["nees_mean"])
    rms = math.sqrt(sum(float(cell[f"rms_{a}_m"]) ** 2 for a in "rtn"))
    nis = cell.get("nis_dsn", "")
    return {"rms_m": rms, "nees": nees, "in3": float(cell["within_3sigma_fraction"]), "ok_runs": ok,
            "nees_in_band": lo <= nees <= hi, "nis_dsn": float(nis) if nis not in ("", None) else math.nan}


def grids(study, cells: list[dict]) -> dict:
    """{group: {(axis_a, axis_b): (values_a, values_b, metrics[ia][ib] or None)}} for every pair of knobs."""
    knobs = list(study.pairs)
    group_cols = [c for c in label_columns(study) if c not in knobs]
    nominal = {k: _nominal(study, k) for k in knobs}
    out: dict = {}
    for cell in cells:
        group = tuple(cell[c] for c in group_cols)
        out.setdefault(group, {})
    for group in out:
        members = [c for c in cells if tuple(c[g] for g in group_cols) == group]
        for a, b in itertools.combinations(knobs, 2):
            va, vb = _labels(study, a), _labels(study, b)
            grid = [[None] * len(vb) for _ in va]
            for c in members:
                if not all(_same(c[k], nominal[k]) for k in knobs if k not in (a, b)):
                    continue
                ia = next((i for i, v in enumerate(va) if _same(c[a], v)), None)
                ib = next((i for i, v in enumerate(vb) if _same(c[b], v)), None)
                if ia is not None and ib is not None:
                    grid[ia][ib] = cell_metrics(c)
            out[group][(a, b)] = (va, vb, grid)
    return {"group_columns": group_cols, "groups": out}


def _short(key: str) -> str:
    return {"weights.range": "range sigma x", "weights.doppler": "Doppler sigma x",
            "weights.accelerometer": "accelerometer sigma x",
            "process_noise_sigma_mps2": "process noise sigma"}.get(key, key)


def heat_map(group_label: str, pairs: dict, metric: str):
    """One figure: a panel per pair of knobs; consistent cells outlined in black."""
    from matplotlib.colors import LogNorm, TwoSlopeNorm
    from matplotlib.patches import Rectangle

    from .plotting import figure

    n = len(pairs)
    ncols = min(3, n)
    nrows = math.ceil(n / ncols)
    fig, axes = figure(nrows, ncols, figsize=(4.6 * ncols, 4.0 * nrows), squeeze=False, constrained_layout=True)
    values = [m[metric] for va, vb, g in pairs.values() for row in g for m in row if m is not None
              and np.isfinite(m[metric])]
    if metric == "rms_m":
        norm, cmap, unit = LogNorm(min(values), max(values)), "viridis", "RMS of the position error [m]"
        shown = (lambda v: v)
    else:  # log10 of NEES on a diverging scale centred on 3: a factor 2 off reads the same above and below
        lo, hi = math.log10(min(values + [1.0])), math.log10(max(values + [9.0]))
        norm, cmap, unit = TwoSlopeNorm(math.log10(3.0), lo, hi), "coolwarm", "NEES mean (log scale, 3 = consistent)"
        shown = (lambda v: math.log10(v))
    image = None
    for ax, ((a, b), (va, vb, grid)) in zip(axes.ravel(), pairs.items()):
        z = np.array([[np.nan if m is None or not np.isfinite(m[metric]) else shown(m[metric]) for m in row]
                      for row in grid])
        image = ax.imshow(z, origin="lower", cmap=cmap, norm=norm, aspect="auto")
        for i, j in itertools.product(range(len(va)), range(len(vb))):
            m = grid[i][j]
            if m is None:
                continue
            ax.text(j, i, "fail" if not np.isfinite(m[metric]) else f"{m[metric]:.2g}", ha="center", va="center",
                    fontsize=7, color="white" if metric == "rms_m" else "black")
            if m["nees_in_band"]:
                ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, ec="black", lw=2.0))
        ax.set_xticks(range(len(vb)), [str(v) for v in vb], fontsize=7)
        ax.set_yticks(range(len(va)), [str(v) for v in va], fontsize=7)
        ax.set_xlabel(_short(b))
        ax.set_ylabel(_short(a))
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    bar = fig.colorbar(image, ax=axes.ravel().tolist(), shrink=0.8, label=unit)
    if metric != "rms_m":
        ticks = [t for t in (1, 2, 3, 5, 10, 30, 100, 300, 1000, 3000, 10000) if lo <= math.log10(t) <= hi]
        bar.set_ticks([math.log10(t) for t in ticks], labels=[str(t) for t in ticks])
    fig.suptitle(f"{group_label}: {unit}; black outline = NEES mean inside its 95 % band (other knobs at nominal)",
                 fontsize=10)
    return fig


def _slug(values) -> str:
    return "_".join(str(v).replace("+", "").replace("/", "-").replace(" ", "") for v in values if v != "") or "all"


def weighting(out, study, specs, records, cells) -> dict:
    """weighting.md (nominal, best and best consistent cell per group) and two heat maps per group."""
    g = grids(study, cells)
    cols = g["group_columns"]
    knobs = list(study.pairs)
    files: dict = {}
    lines = ["# Measurement weighting and process noise", "",
             "Heat maps of the RMS position error magnitude sqrt(R^2 + T^2 + N^2) and the NEES mean over every pair of "
             "knobs (sigma multipliers: above 1 the type counts less), the other "
             "knobs at nominal; a black outline marks a cell whose NEES mean lies inside its 95 % band "
             f"(widest honest band, see slinav_opt/sensitivity.py; {nees_band(study.profiles)[0]:.2f}.."
             f"{nees_band(study.profiles)[1]:.2f} for {study.profiles} profiles).", ""]
    best_rows = []
    for group, pairs in g["groups"].items():
        label = ", ".join(f"{c}={v}" for c, v in zip(cols, group))
        slug = _slug(group)
        files[f"rms_{slug}.png"] = heat_map(label, pairs, "rms_m")
        files[f"nees_{slug}.png"] = heat_map(label, pairs, "nees")
        seen = {}
        for (a, b), (va, vb, grid) in pairs.items():
            for i, j in itertools.product(range(len(va)), range(len(vb))):
                m = grid[i][j]
                if m is not None:
                    setting = {k: _nominal(study, k) for k in knobs}
                    setting[a], setting[b] = va[i], vb[j]
                    seen[tuple(setting.items())] = m
        finite = {k: m for k, m in seen.items() if np.isfinite(m["rms_m"])}
        nominal_key = tuple((k, _nominal(study, k)) for k in knobs)
        nominal = (nominal_key, seen[nominal_key]) if nominal_key in seen else None
        best = min(finite.items(), key=lambda kv: kv[1]["rms_m"]) if finite else None
        cons = {k: m for k, m in finite.items() if m["nees_in_band"]}
        best_c = min(cons.items(), key=lambda kv: kv[1]["rms_m"]) if cons else None
        lines += [f"## {label}", "", f"![RMS]({f'rms_{slug}.png'}) ![NEES]({f'nees_{slug}.png'})", "",
                  "| | setting | RMS position error [m] | NEES mean | in 3 sigma |", "|---|---|---|---|---|"]
        for name, item in (("nominal", nominal), ("best RMS", best), ("best consistent", best_c)):
            if item is None:
                lines.append(f"| {name} | none | | | |")
                continue
            key, m = item
            setting = ", ".join(f"{_short(k)} {v}" for k, v in key if not _same(v, _nominal(study, k))) or "nominal"
            lines.append(f"| {name} | {setting} | {m['rms_m']:.2f} | {m['nees']:.2f} | {m['in3']:.3f} |")
            best_rows.append({**dict(zip(cols, group)), "which": name, **dict(key), "rms_m": m["rms_m"],
                              "nees_mean": m["nees"], "within_3sigma_fraction": m["in3"]})
        lines += ["", f"{len(cons)} of {len(finite)} settings consistent.", ""]
    lines += reading_notes(study)
    files["weighting.md"] = "\n".join(lines)
    files["best.csv"] = best_rows
    return files


# ------------------------------------------------------------- gravity --
def _grade_label(g) -> str:
    return "DSN only" if g in (None, "") else f"{float(g):g}"


def gravity_rows(specs, records) -> list[dict]:
    """Per (problem, accelerometer grade, estimator, coefficient): the recovered value against the truth's.

    error = the estimator's value of the coefficient (its filter value plus the estimated change) minus the
    truth world's; Gm in m^3/s^2, coefficients normalized. Only estimated parameters of runs that are ok.
    """
    from . import models

    fields: dict = {}
    groups: dict = {}
    for s in specs:
        rec = records.get(s.run_id)
        if rec is None or rec["status"] != "ok":
            continue
        p = s.problem
        if p.name not in fields:
            fields[p.name] = (models.truth_models(p).gravity, models.filter_models(p).gravity)
        truth_f, filt_f = fields[p.name]
        g = s.labels.get("accelerometer_sigma_mps2") if "accelerometer" in s.run.measurements else None
        for name, par in rec["params"].items():
            if par["mode"] != "estimated" or par["sigma"] is None or not (name == "gm" or GRAVITY_COEFFICIENT.match(name)):
                continue
            if name == "gm":
                truth_v, value, sigma = p.bennu.gm_m3ps2, filt_f.gm_m3ps2 * (1 + par["value"]), filt_f.gm_m3ps2 * par["sigma"]
            else:
                arr_t, arr_f = (truth_f.c, filt_f.c) if name[0] == "c" else (truth_f.s, filt_f.s)
                n, m = int(name[1]), int(name[2])
                truth_v, value, sigma = float(arr_t[n, m]), float(arr_f[n, m]) + par["value"], par["sigma"]
            groups.setdefault((p.name, g, s.run.estimator, name), []).append((value - truth_v, sigma, truth_v))
    rows = []
    for (pname, g, est, name), vals in sorted(groups.items(), key=lambda kv: (kv[0][0], GRADES.index(kv[0][1])
                                                                              if kv[0][1] in GRADES else 9,
                                                                              kv[0][2], kv[0][3])):
        err = np.array([v[0] for v in vals])
        sig = np.array([v[1] for v in vals])
        rows.append({"problem": pname, "accel_sigma_mps2": "" if g is None else g, "estimator": est, "coefficient": name,
                     "truth": vals[0][2], "mean_error": float(err.mean()), "rms_error": float(np.sqrt(np.mean(err**2))),
                     "mean_formal_sigma": float(sig.mean()),
                     "rms_normalized_error": float(np.sqrt(np.mean((err / sig) ** 2))), "n_runs": len(vals)})
    return rows


def gravity_figure(rows, problem_name):
    from .plotting import figure

    mine = [r for r in rows if r["problem"] == problem_name]
    coeffs = list(dict.fromkeys(r["coefficient"] for r in mine))
    if not coeffs:
        return None
    fig, axes = figure(1, len(coeffs), figsize=(3.4 * len(coeffs), 3.6), squeeze=False)
    grades = [g for g in GRADES if any((r["accel_sigma_mps2"] or None) == g for r in mine)]
    x = np.arange(len(grades))
    for ax, c in zip(axes[0], coeffs):
        for est, colour in (("batch", "tab:blue"), ("ckf", "tab:orange"), ("ckf+smoother", "tab:green")):
            sel = {(r["accel_sigma_mps2"] or None): r for r in mine if r["coefficient"] == c and r["estimator"] == est}
            if not sel:
                continue
            ax.plot(x, [sel[g]["rms_error"] if g in sel else np.nan for g in grades], "o-", color=colour,
                    label=f"{est} RMS error")
            ax.plot(x, [sel[g]["mean_formal_sigma"] if g in sel else np.nan for g in grades], "s--", color=colour,
                    mfc="none", label=f"{est} formal sigma")
        ax.set_xticks(x, [_grade_label(g) for g in grades], fontsize=8)
        ax.set_title(c + (" [m^3/s^2]" if c == "gm" else " (normalized)"), fontsize=9)
        ax.set_ylim(bottom=0)
        ax.ticklabel_format(axis="y", style="sci", scilimits=(0, 0))
        ax.grid(True, alpha=0.3)
    axes[0][0].legend(fontsize=6, loc="lower left")
    fig.suptitle(f"{problem_name}: recovered gravity, error and formal sigma against accelerometer grade", fontsize=10)
    return fig


def gravity(out, study, specs, records, cells) -> dict:
    """gravity.csv, gravity.md (sigma shrink per coefficient, normalized-error check) and a figure per orbit."""
    rows = gravity_rows(specs, records)
    files = {"gravity.csv": rows}
    lines = ["# Gravity recovery with an accelerometer", "",
             "error = recovered value minus the truth world's (Gm in m^3/s^2, coefficients normalized); formal sigma =",
             "the estimator's own; normalized error = error / formal sigma, whose RMS should lie in [0.5, 2].", ""]
    problems = list(dict.fromkeys(r["problem"] for r in rows))
    bad = [r for r in rows if not 0.5 <= r["rms_normalized_error"] <= 2.0]
    for pname in problems:
        fig = gravity_figure(rows, pname)
        if fig is not None:
            files[f"gravity_{pname}.png"] = fig
        lines += [f"## {pname}", "", f"![gravity](gravity_{pname}.png)", "",
                  "Formal sigma relative to DSN only (the accelerometer's shrink), and the RMS normalized error:", "",
                  "| estimator | coefficient | DSN only sigma | 1e-8 | 1e-9 | 1e-10 | RMS normalized error (DSN only .. 1e-10) |",
                  "|---|---|---|---|---|---|---|"]
        mine = [r for r in rows if r["problem"] == pname]
        for est in dict.fromkeys(r["estimator"] for r in mine):
            for c in dict.fromkeys(r["coefficient"] for r in mine):
                by = {(r["accel_sigma_mps2"] or None): r for r in mine if r["estimator"] == est and r["coefficient"] == c}
                base = by.get(None)
                ratios = [f"{by[g]['mean_formal_sigma'] / base['mean_formal_sigma']:.2f}" if base and g in by else ""
                          for g in GRADES[1:]]
                norm = " / ".join(f"{by[g]['rms_normalized_error']:.2f}" for g in GRADES if g in by)
                lines.append(f"| {est} | {c} | {base['mean_formal_sigma']:.3g} | " if base else f"| {est} | {c} | | ")
                lines[-1] += " | ".join(ratios) + f" | {norm} |"
        lines.append("")
    lines += [f"Cells with an RMS normalized error outside [0.5, 2]: {len(bad)} of {len(rows)}.", ""]
    for r in bad:
        lines.append(f"- {r['problem']}, {_grade_label(r['accel_sigma_mps2'] or None)}, {r['estimator']}, "
                     f"{r['coefficient']}: {r['rms_normalized_error']:.2f}")
    lines += [""] + reading_notes(study) if study.notes.strip() else []
    files["gravity.md"] = "\n".join(lines) + "\n"
    return files


# -------------------------------------------------------------- tuning --
IN3_MIN = 0.97  # errors inside 3 sigma a consistent estimator shows at least (99.7 % expected)
# A filter's mean squared whitened DSN innovation (1 expected) must lie in this band. Not a chi-square band: the
# innovations of successive rows share the state error, so the row count overstates the degrees of freedom
# (thousands of rows would give +-2 %); the band asks that the filter predicts its innovation variance to 25 %.
NIS_DSN_BAND = (0.8, 1.25)


def _knobs(study) -> list[str]:
    names = [k for k, v in study.axes.items() if is_scale_axis(v)]
    if not names:
        raise ValueError("a tuning study needs at least one scale axis (the knobs to tune)")
    return names


def consistent(m: dict) -> bool:
    """NEES mean in its band, >= 97 % inside 3 sigma, and (a filter) DSN innovations of the size it predicts."""
    nis_ok = not np.isfinite(m["nis_dsn"]) or NIS_DSN_BAND[0] <= m["nis_dsn"] <= NIS_DSN_BAND[1]
    return bool(m["nees_in_band"]) and np.isfinite(m["in3"]) and m["in3"] >= IN3_MIN and nis_ok


def _factor(label) -> float:
    return float(str(label).lstrip("x"))


def tuning_choice(study, cells: list[dict]) -> tuple[list[str], list[dict]]:
    """Per group of cells sharing everything but dsn, estimator and the knobs (the scale axes): the knob values
    that make every cell of the group consistent (see consistent()) with the smallest mean RMS.

    Every candidate is run on the same profiles (common random numbers), so differences between candidates
    are not Monte Carlo noise of different draws; a candidate must pass in every cell, not on average.
    Without a fully consistent candidate the one with most consistent cells (then smallest RMS) is taken; of
    candidates that tie (a knob that does not apply to the group, e.g. an accelerometer weight without an
    accelerometer), the one nearest the shipped values.
    """
    knobs = _knobs(study)
    inner = {"dsn", "estimator", *knobs}
    group_cols = [c for c in label_columns(study) if c not in inner]
    groups: dict = {}
    for c in cells:
        groups.setdefault(tuple(c[g] for g in group_cols), {}).setdefault(tuple(c[k] for k in knobs), []).append(c)
    rows = []
    for key, by_value in groups.items():
        cands = []
        for values, members in by_value.items():
            ms = [cell_metrics(c) for c in members]
            n_ok = sum(consistent(m) for m in ms)
            rms = float(np.mean([m["rms_m"] for m in ms]))
            nis = [m["nis_dsn"] for m in ms if np.isfinite(m["nis_dsn"])]
            cands.append((values, n_ok, len(ms), rms, float(np.mean(nis)) if nis else math.nan))
        distance = (lambda c: sum(abs(math.log(_factor(v))) for v in c[0]))
        best = min(cands, key=lambda c: (-(c[1] == c[2]), -c[1], c[3] if np.isfinite(c[3]) else math.inf,
                                         distance(c)))
        for values, n_ok, n, rms, nis in sorted(cands, key=lambda c: [_factor(v) for v in c[0]]):
            rows.append({**dict(zip(group_cols, key)), **dict(zip(knobs, values)), "consistent_cells": n_ok,
                         "cells": n, "mean_rms_m": rms, "mean_nis_dsn_ckf": nis, "chosen": values == best[0]})
    return group_cols, rows


def tuning_figure(rows: list[dict], group_cols: list[str], knobs: list[str]):
    """A panel per group over the two knobs: mean RMS (colour and number), consistent cells of the group, the
    fully consistent candidates outlined in black and the chosen one in red."""
    from matplotlib.colors import LogNorm
    from matplotlib.patches import Rectangle

    from .plotting import figure

    a, b = knobs
    groups = list(dict.fromkeys(tuple(r[c] for c in group_cols) for r in rows))
    va = sorted({r[a] for r in rows}, key=_factor)
    vb = sorted({r[b] for r in rows}, key=_factor)
    ncols = min(4, len(groups))
    nrows = math.ceil(len(groups) / ncols)
    fig, axes = figure(nrows, ncols, figsize=(3.4 * ncols, 3.0 * nrows), squeeze=False, constrained_layout=True)
    rms = [r["mean_rms_m"] for r in rows if np.isfinite(r["mean_rms_m"])]
    norm = LogNorm(min(rms), max(rms))
    image = None
    for ax, group in zip(axes.ravel(), groups):
        mine = {(r[a], r[b]): r for r in rows if tuple(r[c] for c in group_cols) == group}
        z = np.full((len(va), len(vb)), np.nan)
        for (x, y), r in mine.items():
            z[va.index(x), vb.index(y)] = r["mean_rms_m"]
        image = ax.imshow(z, origin="lower", cmap="viridis", norm=norm, aspect="auto")
        for (x, y), r in mine.items():
            i, j = va.index(x), vb.index(y)
            ax.text(j, i, f"{r['mean_rms_m']:.2f}\n{r['consistent_cells']}/{r['cells']}", ha="center", va="center",
                    fontsize=6, color="white")
            if r["chosen"] or r["consistent_cells"] == r["cells"]:
                ax.add_patch(Rectangle((j - 0.45, i - 0.45), 0.9, 0.9, fill=False, lw=2.0,
                                       ec="red" if r["chosen"] else "black"))
        ax.set_xticks(range(len(vb)), vb, fontsize=7)
        ax.set_yticks(range(len(va)), va, fontsize=7)
        ax.set_xlabel(_short(b), fontsize=8)
        ax.set_ylabel(_short(a), fontsize=8)
        ax.set_title(", ".join(str(g) if g != "" else "DSN only" for g in group), fontsize=8)
    for ax in axes.ravel()[len(groups):]:
        ax.set_visible(False)
    fig.colorbar(image, ax=axes.ravel().tolist(), shrink=0.8, label="mean RMS of the position error [m]")
    fig.suptitle("Tuning candidates: mean RMS and consistent cells of each group; black = every cell consistent, "
                 "red = chosen", fontsize=9)
    return fig


def tuning(out, study, specs, records, cells) -> dict:
    """tuning.md, candidates.csv, and the recommended settings as run files and a study file of the Table 6 cells."""
    import os

    from .config import to_yaml

    knobs = _knobs(study)
    group_cols, rows = tuning_choice(study, cells)
    chosen = [r for r in rows if r["chosen"]]
    base_path = (Path(study.source_dir) / study.base).resolve()
    rel = (lambda p: os.path.relpath(p, Path(out).resolve()))
    overlays, files = {}, {"candidates.csv": rows}
    if len(knobs) == 2:
        files["tuning.png"] = tuning_figure(rows, group_cols, knobs)
    named = ", ".join(f"`{k}`" for k in knobs)
    lines = ["# Tuning from consistency", "",
             f"Knobs: {named} (factors on each cell's own value). A candidate is accepted for a group when every",
             "cell of the group (DSN schedule x estimator) has its position NEES mean inside the 95 % band, at least",
             f"{IN3_MIN:.0%} of its errors inside 3 sigma and, for the CKF, a mean squared whitened DSN innovation (NIS",
             f"per row, from the data alone) inside [{NIS_DSN_BAND[0]:g}, {NIS_DSN_BAND[1]:g}]; among accepted "
             "candidates the smallest mean RMS |RTN| wins.",
             "All candidates share the same profiles (common random numbers).", ""]
    if "tuning.png" in files:
        lines += ["![tuning](tuning.png)", ""]
    lines += ["| " + " | ".join(group_cols + knobs) + " | consistent cells | mean RMS [m] | CKF DSN NIS | chosen |",
              "|" + "---|" * (len(group_cols) + len(knobs) + 4)]
    for r in rows:
        lines.append("| " + " | ".join(str(r[c]) if r[c] != "" else "none" for c in group_cols + knobs)
                     + f" | {r['consistent_cells']}/{r['cells']} | {r['mean_rms_m']:.2f} | {r['mean_nis_dsn_ckf']:.3f} | "
                     + ("**yes**" if r["chosen"] else "") + " |")
    for r in chosen:
        spec = next(s for s in specs if all(str(s.labels.get(c) if s.labels.get(c) is not None else "")
                                            == str(r[c]) for c in group_cols) and all(s.labels[k] == r[k] for k in knobs))
        run = spec.run
        label = "_".join(str(r[c]) if r[c] != "" else "dsn-only" for c in group_cols if c != "variant") or "all"
        overlay = {"problem": rel(run.problem_path().resolve()), "accelerometer_sigma_mps2": run.accelerometer_sigma_mps2,
                   "measurements": list(run.measurements),
                   "process_noise_sigma_mps2": (float(run.process_noise_sigma_mps2)
                                                if isinstance(run.process_noise_sigma_mps2, float)
                                                else list(run.process_noise_sigma_mps2)),
                   "weights": run.weights.model_dump(mode="json")}
        overlays[label] = overlay
        how = ", ".join(f"{k} {r[k]}" for k in knobs)
        files[f"run_{label}.yaml"] = _run_file(out, study, {**overlay, "problem": str(run.problem_path().resolve())},
                                               f"# Recommended by the tuning study ({how}), written by the tool.")
    recommended = {"base": rel(base_path), "profiles": study.profiles, "report": "consistency",
                   "axes": {"cell": overlays, "dsn": ["full", "reduced"], "estimator": ["batch", "ckf"]}}
    files["recommended.yaml"] = ("# The Table 6 cells with the recommended settings, written by the tuning study:\n"
                                 "#   slinav-opt study THIS_FILE --out results/tuning\n"
                                 + to_yaml(recommended))
    lines += ["", "Recommended settings: `recommended.yaml` (a study of the Table 6 cells with them) and one run file",
              "per group (`run_*.yaml`).", ""]
    lines += reading_notes(study)
    files["tuning.md"] = "\n".join(lines)
    return files


def _run_file(out, study, layer: dict, header: str) -> str:
    """A run file written into `out`: the study's base with `layer` (paths absolute, or relative to the study
    file) on top, every path made relative to `out`."""
    import os

    from .config import PATH_KEYS, _absolute_paths, merge, read_mapping, to_yaml

    folder = Path(study.source_dir)
    base_path = (folder / study.base).resolve()
    data = merge(_absolute_paths(read_mapping(base_path), base_path.parent), _absolute_paths(layer, folder))
    for k in PATH_KEYS:
        if isinstance(data.get(k), str):
            data[k] = os.path.relpath(data[k], Path(out).resolve())
    return header + "\n" + to_yaml(data)


def cell_run_files(out, study) -> dict:
    """run_<value>.yaml for each value of the study's named-overlay axes: the base run file with that overlay
    (paths relative to the output folder), so a setting a study found good is one file to run."""
    return {f"run_{value}.yaml": _run_file(out, study, layer, f"# The run file of the cells with {axis} = {value}, "
                                           "written by the study (the study file's base with that overlay).")
            for axis, spec in study.axes.items() if isinstance(spec, dict) and not is_scale_axis(spec)
            for value, layer in spec.items()}


def consistency(out, study, specs, records, cells) -> dict:
    """consistency.md: per cell, NEES mean against its band, the 3-sigma fraction, and pass / fail; and the run
    file of every named cell (cell_run_files)."""
    cols = label_columns(study)
    lines = ["# Consistency of the cells", "",
             f"NEES mean inside its 95 % band (see slinav_opt/sensitivity.py), at least {IN3_MIN:.0%} of the errors "
             f"inside 3 sigma and, for the CKF, the mean squared whitened DSN innovation (NIS per row, from the data "
             f"alone) inside [{NIS_DSN_BAND[0]:g}, {NIS_DSN_BAND[1]:g}].", "",
             "| " + " | ".join(cols) + " | RMS R/T/N [m] | NEES mean | band | in 3 sigma | DSN NIS | ok |",
             "|" + "---|" * (len(cols) + 6)]
    rows, n_ok = [], 0
    for c in cells:
        m = cell_metrics(c)
        band = nees_band(m["ok_runs"]) if m["ok_runs"] else (math.nan, math.nan)
        ok = consistent(m)
        n_ok += ok
        rms = "/".join(f"{float(c[f'rms_{a}_m']):.2f}" if c[f"rms_{a}_m"] != "" else "-" for a in "rtn")
        lines.append("| " + " | ".join(str(c[k]) if c[k] != "" else "none" for k in cols)
                     + f" | {rms} | {m['nees']:.2f} | {band[0]:.2f}..{band[1]:.2f} | {m['in3']:.3f} | "
                     + (f"{m['nis_dsn']:.3f}" if np.isfinite(m["nis_dsn"]) else "") + " | "
                     + ("yes" if ok else "**no**") + " |")
        rows.append({**{k: c[k] for k in cols}, "rms_m": m["rms_m"], "nees_mean": m["nees"], "nees_low": band[0],
                     "nees_high": band[1], "within_3sigma_fraction": m["in3"], "nis_dsn": m["nis_dsn"], "consistent": ok})
    lines += ["", f"{n_ok} of {len(cells)} cells consistent.", ""]
    runs = cell_run_files(out, study)
    if runs:
        lines += ["Run files of the named cells: " + ", ".join(f"`{f}`" for f in runs), ""]
    lines += reading_notes(study)
    return {"consistency.md": "\n".join(lines), "consistency.csv": rows, **runs}
