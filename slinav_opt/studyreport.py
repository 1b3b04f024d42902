"""Study reports built from a study's records: markdown, tables and figures, handed to report.py to write.

``table6``: our cells beside the paper's Table 6, the relative change from
DSN only, the study's three conclusions checked on our numbers, and a
Figure 8-style plot per orbit (position error and 1-sigma, DSN only vs the
1e-9 accelerometer).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import reference
from .study import label_columns

AXES = ("R", "T", "N")
GRADES = (None, 1e-8, 1e-9, 1e-10)


def reading_notes(study) -> list[str]:
    """The study file's notes (the authors' reading of the results) as a report section, or nothing."""
    return ["## Reading the numbers", "", study.notes.strip(), ""] if study.notes.strip() else []


def _accel(v):
    return None if v in ("", None) else float(v)


def _index(study, specs, cells):
    """(variant, estimator, problem name, accel sigma, dsn) -> cell row, and the problem names in order."""
    cols = label_columns(study)
    name_of = {}
    for s in specs:
        key = tuple(s.labels[c] if c != "problem" else s.problem.name for c in cols if c != "accelerometer_sigma_mps2")
        name_of[key] = s.problem.name
    out, problems = {}, []
    for c in cells:
        key = tuple(c[k] for k in cols if k != "accelerometer_sigma_mps2")
        name = name_of.get(key)
        if name is None:
            continue
        if name not in problems:
            problems.append(name)
        out[(c.get("variant", ""), c.get("estimator", ""), name, _accel(c.get("accelerometer_sigma_mps2")), c.get("dsn", "full"))] = c
    return out, problems


def _rtn(c):
    return None if c is None or c["rms_r_m"] == "" else (c["rms_r_m"], c["rms_t_m"], c["rms_n_m"])


def _grade(g):
    return "none" if g is None else f"{g:.0e}"


def _change(x, base):
    return f"{100 * (x / base - 1):+.0f} %" if base else ""


def _checks(idx, variants, estimators, problems):
    """The study's conclusions on our cells: (variant, estimator, conclusion, where, ours, holds)."""
    rows = []
    for v in variants:
        for e in estimators:
            for p in problems:
                get = lambda g, d: _rtn(idx.get((v, e, p, g, d)))  # noqa: E731
                none_f, g9_f, g10_f, g9_r = get(None, "full"), get(1e-9, "full"), get(1e-10, "full"), get(1e-9, "reduced")
                if none_f and g9_f:
                    for d in ("full", "reduced"):
                        a, b = get(None, d), get(1e-9, d)
                        if a and b:
                            drops = [1 - b[i] / a[i] for i in (0, 1)]
                            rows.append((v, e, "1e-9 cuts R and T by >= 30 % from DSN only", f"{p}, {d} DSN",
                                         f"R {-100 * drops[0]:+.0f} %, T {-100 * drops[1]:+.0f} %", min(drops) >= 0.30))
                if g9_r and none_f:
                    rows.append((v, e, "reduced DSN + 1e-9 no worse in-track than full DSN alone", p,
                                 f"T {g9_r[1]:.2f} m vs {none_f[1]:.2f} m", g9_r[1] <= none_f[1]))
                for d in ("full", "reduced"):
                    a, b = get(1e-9, d), get(1e-10, d)
                    if a and b:
                        ch = [abs(b[i] / a[i] - 1) for i in range(3)]
                        rows.append((v, e, "1e-9 -> 1e-10 changes no RMS by more than 10 %", f"{p}, {d} DSN",
                                     "R/T/N " + " / ".join(f"{100 * c:.0f} %" for c in ch), max(ch) <= 0.10))
    return rows


def table6(out, study, specs, records, cells) -> dict:
    idx, problems = _index(study, specs, cells)
    variants = list(dict.fromkeys(k[0] for k in idx))
    estimators = list(dict.fromkeys(k[1] for k in idx))
    n_prof = max((s.labels["seed"] for s in specs), default=0)
    lines = [
        "# Table 6 reproduced", "",
        f"Our cells (mean over {n_prof} Monte Carlo profiles of the per-axis RTN position RMS, metres, scored from the",
        "start of the 3rd planned DSN pass for Orbit A and the 2nd for Orbit B, the same window for full and reduced DSN)",
        f"beside {reference.PAPER}. Made by `slinav-opt study configs/table6.yaml --out results/table6`;",
        "every number here is in cells.csv / runs.csv.", "",
        "Variants: **study** is the filter as the paper describes it (filter Gm 0.15 % off and not estimated; its",
        "0.15 % a priori sigma is *considered* in the covariance; no SRP scale); **estimated** estimates Gm and an",
        "SRP scale factor, as the shipped run files do. `ckf` is the study's estimator (the forward filter);",
        "`batch` is the multiple-shooting batch, which uses all the data at every epoch (a smoother).", "",
    ]
    for v in variants:
        for e in estimators:
            lines += [f"## {v or 'base'} / {e}", "",
                      "| orbit | accel [m/s^2] | DSN | ours R / T / N [m] | paper R / T / N [m] | ours vs DSN only (R / T / N) | paper vs DSN only | NEES | in 3 sigma | runs (failed) |",
                      "|---|---|---|---|---|---|---|---|---|---|"]
            for p in problems:
                for d in ("full", "reduced"):
                    base_o = _rtn(idx.get((v, e, p, None, d)))
                    base_p = reference.TABLE6_RTN_M.get((p, None, d))
                    for g in GRADES:
                        c = idx.get((v, e, p, g, d))
                        if c is None:
                            continue
                        o, pp = _rtn(c), reference.TABLE6_RTN_M.get((p, g, d))
                        ours = " / ".join(f"{x:.2f}" for x in o) if o else "failed"
                        paper = " / ".join(f"{x:.1f}" for x in pp) if pp else ""
                        ch_o = " / ".join(_change(o[i], base_o[i]) for i in range(3)) if (o and base_o and g) else ""
                        ch_p = " / ".join(_change(pp[i], base_p[i]) for i in range(3)) if (pp and base_p and g) else ""
                        nees = f"{c['nees_mean']:.2f}" if c["nees_mean"] != "" else ""
                        w3 = f"{c['within_3sigma_fraction']:.3f}" if c["within_3sigma_fraction"] != "" else ""
                        lines.append(f"| {p.replace('orex_orbit_', '').upper()} | {_grade(g)} | {d} | {ours} | {paper} | "
                                     f"{ch_o} | {ch_p} | {nees} | {w3} | {c['n_runs']} ({c['n_failed']}) |")
            lines.append("")
    checks = _checks(idx, variants, estimators, problems)
    lines += reading_notes(study)
    lines += ["## The study's conclusions, checked on our cells", "",
              "| variant | estimator | conclusion | where | ours | holds |", "|---|---|---|---|---|---|"]
    lines += [f"| {v} | {e} | {what} | {where} | {ours} | {'yes' if ok else '**no**'} |" for v, e, what, where, ours, ok in checks]
    held = sum(ok for *_, ok in checks)
    lines += ["", f"{held} of {len(checks)} checks hold.", ""]
    lines += _budget_section(Path(out) / "budget" / "budget.csv")
    extra = {"table6.md": "\n".join(lines) + "\n", "checks.csv": [
        {"variant": v, "estimator": e, "conclusion": what, "where": where, "ours": ours, "holds": ok}
        for v, e, what, where, ours, ok in checks]}
    for p in problems:
        fig = _figure8(Path(out), specs, records, p, variants, estimators)
        if fig is not None:
            extra[f"figure8_{p}.png"] = fig
    return extra


def _budget_section(path: Path) -> list[str]:
    """What the error budget (configs/table6_budget.yaml, written to out/budget) says, if it has been run."""
    import csv

    if not path.is_file():
        return ["## Error budget", "", "Not run yet: `slinav-opt study configs/table6_budget.yaml --out results/table6/budget`,",
                "then this study again (its runs are stored; only the report is rewritten).", ""]
    rows = list(csv.DictReader(path.open()))
    lines = ["## Error budget: which truth refinements make our numbers", "",
             "From `budget/budget.csv` (the study's filter, CKF, full DSN, 10 profiles): each truth refinement made",
             "equal to the filter's model, one at a time. Share = sqrt(baseline^2 - without^2), the part of the RMS",
             "the item explains if the error sources add in quadrature; `all_equal` removes every one at once.", "",
             "| orbit | accel | baseline R / T / N [m] | largest shares R | T | N |", "|---|---|---|---|---|---|"]
    keys = list(dict.fromkeys((r.get("orbit", ""), r.get("accelerometer_sigma_mps2", "")) for r in rows))
    for key in keys:
        sel = [r for r in rows if (r.get("orbit", ""), r.get("accelerometer_sigma_mps2", "")) == key and r["item"] != "all_equal"]
        if not sel:
            continue
        b = sel[0]
        base = " / ".join(f"{float(b[f'baseline_rms_{a}_m']):.2f}" for a in "rtn")
        tops = []
        for a in "rtn":
            ranked = sorted(sel, key=lambda r: -float(r[f"quadrature_{a}_m"]))[:2]
            tops.append(", ".join(f"{r['item']} {float(r[f'quadrature_{a}_m']):.2f}" for r in ranked
                                  if float(r[f"quadrature_{a}_m"]) > 0) or "none")
        lines.append(f"| {key[0]} | {key[1] or 'none'} | {base} | {' | '.join(tops)} |")
    lines += ["", "Read with the paper: its Table 6 comes from a truth whose refinements are described only in words",
              "(16x16 field, self-shadowing, ray bounces, a better HGA, thermal re-radiation). The items above that carry",
              "most of our RMS are the ones whose size in the paper's truth decides how close our cells can come to its",
              "numbers; the items that contribute nothing here cannot explain a difference.", ""]
    return lines


def _figure8(out: Path, specs, records, problem_name, variants, estimators):
    """Position error and 1-sigma in RTN, DSN only vs the 1e-9 accelerometer, full DSN, profile 1 (the paper's Fig. 8)."""
    from .plotting import figure

    est = "ckf" if "ckf" in estimators else estimators[0]
    var = "study" if "study" in variants else variants[0]
    picks = {}
    for s in specs:
        lab = s.labels
        if (s.problem.name == problem_name and lab.get("seed") == 1 and lab.get("estimator", est) == est
                and lab.get("variant", "") == var and lab.get("dsn", "full") == "full"):
            g = lab.get("accelerometer_sigma_mps2")
            if g is None or (g is not None and abs(float(g) - 1e-9) < 1e-15):
                path = out / "runs" / f"{s.run_id}.npz"
                rec = records.get(s.run_id)
                if rec and rec["status"] == "ok" and path.is_file():
                    picks["DSN only" if g is None else "DSN + 1e-9 accelerometer"] = np.load(path)
    if not picks:
        return None
    fig, axes = figure(3, 1, figsize=(9, 7.5), sharex=True)
    for (label, d), colour in zip(sorted(picks.items()), ("tab:blue", "tab:orange")):
        for i, ax in enumerate(axes):
            ax.plot(d["t_h"], d["err_rtn_m"][:, i], color=colour, lw=0.9, label=f"{label}: error")
            ax.plot(d["t_h"], d["sigma_rtn_m"][:, i], color=colour, lw=0.7, ls="--", label=f"{label}: 1-sigma")
            ax.plot(d["t_h"], -d["sigma_rtn_m"][:, i], color=colour, lw=0.7, ls="--")
    for i, ax in enumerate(axes):
        ax.set_ylabel(f"{AXES[i]} [m]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7, ncol=2)
    axes[0].set_title(f"{problem_name}: {est} ({var}), full DSN, profile 1: position error and 1-sigma")
    axes[-1].set_xlabel("hours from arc start")
    return fig


def budget_rows(study, cells) -> list[dict]:
    """Each variant against 'baseline' in every other cell: RMS without the item, and its contribution.

    delta = baseline RMS - RMS with the item made equal to the filter's model;
    quadrature = sqrt(max(baseline^2 - item^2, 0)), the share of the RMS the
    item explains if the error sources add in quadrature.
    """
    others = [c for c in label_columns(study) if c != "variant"]
    base = {tuple(c[k] for k in others): c for c in cells if c.get("variant") == "baseline"}
    rows = []
    for c in cells:
        if c.get("variant") in ("baseline", None):
            continue
        key = tuple(c[k] for k in others)
        b = base.get(key)
        if b is None or c["rms_r_m"] == "" or b["rms_r_m"] == "":
            continue
        row = {k: c[k] for k in others}
        row["item"] = c["variant"]
        for ax in ("r", "t", "n"):
            bv, iv = b[f"rms_{ax}_m"], c[f"rms_{ax}_m"]
            row[f"baseline_rms_{ax}_m"] = bv
            row[f"rms_{ax}_m"] = iv
            row[f"delta_{ax}_m"] = bv - iv
            row[f"quadrature_{ax}_m"] = float(np.sqrt(max(bv * bv - iv * iv, 0.0)))
        row["n_runs"], row["n_failed"] = c["n_runs"], c["n_failed"]
        rows.append(row)
    return rows


def budget(out, study, specs, records, cells) -> dict:
    rows = budget_rows(study, cells)
    extra = {"budget.csv": rows}
    if not rows:
        return extra
    from .plotting import figure

    others = [c for c in label_columns(study) if c != "variant"]
    panels = list(dict.fromkeys(tuple(r[k] for k in others) for r in rows))
    items = list(dict.fromkeys(r["item"] for r in rows))
    fig, axes = figure(len(panels), 1, figsize=(10, 2.8 * len(panels)), squeeze=False)
    x = np.arange(len(items))
    for ax, key in zip(axes[:, 0], panels):
        sel = {r["item"]: r for r in rows if tuple(r[k] for k in others) == key}
        for j, a in enumerate(("r", "t", "n")):
            ax.bar(x + (j - 1) * 0.27, [sel[i][f"delta_{a}_m"] if i in sel else np.nan for i in items], 0.27,
                   label=AXES[j])
        ax.axhline(0, color="k", lw=0.6)
        b = next(iter(sel.values()))
        title = ", ".join(f"{k}={'none' if v == '' else v}" for k, v in zip(others, key))
        ax.set_title(f"{title}: baseline RMS R/T/N {b['baseline_rms_r_m']:.2f} / {b['baseline_rms_t_m']:.2f} / "
                     f"{b['baseline_rms_n_m']:.2f} m", fontsize=9)
        ax.set_ylabel("RMS removed [m]")
        ax.set_xticks(x)
        ax.set_xticklabels(items, rotation=20, fontsize=8)
        ax.grid(True, axis="y", alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    extra["budget.png"] = fig
    lines = ["# Error budget", "", "Each truth refinement made equal to the filter's model, one at a time; the contribution",
             "is the baseline RMS minus the RMS without it (positive: the refinement adds error). Made by",
             "`slinav-opt study configs/table6_budget.yaml --out results/table6/budget`.", "",
             "| " + " | ".join(others) + " | item | R [m] | T [m] | N [m] | removed R / T / N [m] |",
             "|" + "---|" * (len(others) + 5)]
    for r in rows:
        vals = " | ".join("none" if r[k] == "" else str(r[k]) for k in others)
        lines.append(f"| {vals} | {r['item']} | {r['rms_r_m']:.2f} | {r['rms_t_m']:.2f} | {r['rms_n_m']:.2f} | "
                     f"{r['delta_r_m']:+.2f} / {r['delta_t_m']:+.2f} / {r['delta_n_m']:+.2f} |")
    extra["budget.md"] = "\n".join(lines) + "\n"
    return extra


def estimator_rows(study, specs, records) -> list[dict]:
    """Per cell (all labels but the estimator) and estimator: mean RMS with its Monte Carlo standard error."""
    cols = [c for c in label_columns(study) if c != "estimator"]
    groups: dict[tuple, dict[str, list]] = {}
    for s in specs:
        rec = records.get(s.run_id)
        if rec is None:
            continue
        key = tuple(s.problem.name if c == "problem" else s.labels[c] for c in cols)
        groups.setdefault(key, {}).setdefault(s.labels["estimator"], []).append(rec)
    rows = []
    for key, by in groups.items():
        for est, recs in by.items():
            ok = [r for r in recs if r["status"] == "ok"]
            row = {c: ("" if v is None else v) for c, v in zip(cols, key)}
            row["estimator"] = est
            for a in ("r", "t", "n"):
                v = np.array([r[f"rms_{a}_m"] for r in ok])
                row[f"rms_{a}_m"] = float(v.mean()) if len(v) else ""
                row[f"se_{a}_m"] = float(v.std(ddof=1) / np.sqrt(len(v))) if len(v) > 1 else ""
            for k in ("nees_mean", "within_3sigma_fraction", "solve_time_s"):
                row[k] = float(np.mean([r[k] for r in ok])) if ok else ""
            row["n_runs"], row["n_failed"] = len(recs), len(recs) - len(ok)
            rows.append(row)
    return rows


def estimators(out, study, specs, records, cells) -> dict:
    """Batch, CKF and smoother side by side; cells where two disagree by more than 2 Monte Carlo standard errors."""
    rows = estimator_rows(study, specs, records)
    cols = [c for c in label_columns(study) if c != "estimator"]
    by = {}
    for r in rows:
        by.setdefault(tuple(r[c] for c in cols), {})[r["estimator"]] = r
    lines = ["# Batch vs sequential estimators", "",
             "Mean over profiles of the per-axis RMS (+/- its Monte Carlo standard error), NEES mean, fraction of errors",
             "inside 3 sigma and solve time, on identical observations. Made by",
             "`slinav-opt study configs/batch_vs_ckf.yaml --out results/batch_vs_ckf`.", "",
             "| " + " | ".join(cols) + " | estimator | R [m] | T [m] | N [m] | NEES | in 3 sigma | time [s] |",
             "|" + "---|" * (len(cols) + 7)]
    disagree = []
    for key, ests in by.items():
        for e, r in ests.items():
            vals = " | ".join("none" if v == "" else str(v) for v in key)
            cells_ = " | ".join(f"{r[f'rms_{a}_m']:.2f} +/- {r[f'se_{a}_m']:.2f}" if r[f"se_{a}_m"] != "" else
                                (f"{r[f'rms_{a}_m']:.2f}" if r[f"rms_{a}_m"] != "" else "failed") for a in "rtn")
            extra = (f"{r['nees_mean']:.2f} | {r['within_3sigma_fraction']:.3f} | {r['solve_time_s']:.2f}"
                     if r["nees_mean"] != "" else " | | ")
            lines.append(f"| {vals} | {e} | {cells_} | {extra} |")
        names = list(ests)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                ra, rb = ests[a], ests[b]
                for ax in "rtn":
                    if "" in (ra[f"se_{ax}_m"], rb[f"se_{ax}_m"]):
                        continue
                    d = ra[f"rms_{ax}_m"] - rb[f"rms_{ax}_m"]
                    se = float(np.hypot(ra[f"se_{ax}_m"], rb[f"se_{ax}_m"]))
                    if abs(d) > 2 * se:
                        disagree.append({**dict(zip(cols, key)), "pair": f"{a} - {b}", "axis": ax.upper(),
                                         "difference_m": d, "standard_error_m": se})
    lines += ["", f"## Where two estimators disagree by more than 2 standard errors ({len(disagree)})", "",
              "| " + " | ".join(cols) + " | pair | axis | difference [m] | standard error [m] |",
              "|" + "---|" * (len(cols) + 4)]
    for d in disagree:
        vals = " | ".join("none" if d[c] == "" else str(d[c]) for c in cols)
        lines.append(f"| {vals} | {d['pair']} | {d['axis']} | {d['difference_m']:+.2f} | {d['standard_error_m']:.2f} |")
    return {"estimators.md": "\n".join(lines) + "\n", "estimators.csv": rows, "disagreements.csv": disagree}
