"""The harness report: one JSON object (``--json``) and the readable terminal text.

The JSON object (positions dimensionless, in units of L along the bed from its top; SI under ``si``):

``scene``
    name, description, source, units, eps, bed, release, material (and mass_kg when known).
``units``
    what the dimensionless numbers mean, and the SI scales (``si``: L_m, H_m, time_scale_s, ...).
``effects``
    list of ``{name, description}``: the core's :func:`savage_hutter.build_effects` for the scene.
``plan``
    the ladders, the viscosity sweep, the solver options, the audit grid, ``jobs``.
``solvers.{lagrangian,eulerian}``
    the finest run: ``front, rear, length, stop_time, peak_front_speed, cells, seconds, status, options,
    error, warnings, health`` and ``si.{front_m, rear_m, length_m, stop_time_s, peak_front_speed_m_per_s}``;
    ``health`` is :func:`savage_hutter.diagnostics.health` of the run as a dict (``finite, min_h, mass_error,
    constant_k, energy_rise, energy_bound, sign_changes, alternation, alternation_t, at_rest,
    equilibrium_excess, equilibrium_xi, concerns, ok``); its ``concerns`` are also among ``warnings``.
``deposit.{lagrangian,eulerian}``
    mass fraction per bin (50 mm, aligned on the start of the run-out zone): ``origin, width, bins``
    (list of ``{from, to, fraction}``, positions from the origin), ``upstream_of_runout_zone``.
``paper``
    for pluss87 and pluss28: the paper's observations and the computed values, per solver (else null).
``convergence.{lagrangian,eulerian}``
    list per rung of ``{cells, front, rear, seconds, status, stop_time, change_front, order_front,
    richardson_front, change_rear, order_rear, richardson_rear, error, quantiles}`` (``quantiles``: the
    rung's deposit quantiles, ``{rear_1pct, median, front_99pct}``, or null).
``convergence_summary.{lagrangian,eulerian}.{front,rear}``
    ``converged`` (Richardson's estimate, or the finest rung where no order was observed), ``error`` (estimated
    discretization error of the finest rung, :func:`comparisons.ladder.analyse`: the Richardson distance
    times 1.25 with the order at most 1; without an observed order 3 x the last change, or 3 x the spread of the
    three finest rungs where the changes do not fall),
    ``order``, ``order_source`` ("observed", "capped" at 1, "oscillating", "not converging", "assumed" 1 or "constant"), ``richardson_error``,
    ``spread``, and ``threshold`` (Eulerian margins: :func:`comparisons.runout.threshold_sensitivity`, the
    margin's shifts when it is read at h_front / 10 and 10 h_front on the finest deposit; else null).
``crosscheck``
    ``verdict`` ("agree", "disagree" or "undetermined"), ``difference`` (L - E), ``bound`` (sum of the
    estimated errors, and for the margins of the threshold sensitivities; ``bound_parts``), ``ratio``, per-solver estimates, and the same for the rear under ``rear`` and for
    the deposit's volume quantiles under ``quantiles.{rear_1pct,median,front_99pct}`` (where 1 %, 50 %,
    99 % of the volume lies behind; independent of how each solver defines a margin; ``finest`` holds
    each solver's finest-rung value).
``extra_ladders.{label}``
    the further ladders (``lagrangian_implicit``, ``lagrangian_vanishing_viscosity``): ``solver, options,
    rows`` (as ``convergence``), ``front``, ``rear`` (as ``convergence_summary``), and for the ladder whose
    viscosity vanishes under refinement (``options.mu_times_cells``: mu = C / cells at each rung) a
    ``crosscheck`` against the Eulerian ladder, as ``crosscheck``.
``work_precision``
    per solver ``points`` (``{cells, seconds, error}``, error relative to the front's travel: the distance
    from the converged estimate), ``finest_error`` (the finest rung's error bar, same scale) and
    ``seconds_to`` for each tolerance (``{"0.01": {seconds, how}, "0.001": ...}``).
``variants``
    list of ``{solver, cells, options, changed, front, rear, front_change, rear_change, status}``: a run
    with one option changed (the Eulerian ``beta_gradient``, ``strain_min`` and ``k_slope``, the Lagrangian ``viscosity_form``) beside the ladder run with the same cells.
``viscosity``
    list of ``{mu, cells, front, rear, status, distance_from_eulerian, error}`` (error: ``reason, t, xi``
    of a SolverError).
``mass_audit``
    per solver a list (one entry per audited rung) of ``{cells, l1, t, max_l1, final_l1, mass_drift,
    grid_cells, steps, seconds}``.
``timing``
    ``total_seconds`` and the seconds of the runs.
``figures``
    the files written.
"""

from __future__ import annotations

import json
import math

import numpy as np

__all__ = ["to_json", "clean", "render"]


def clean(obj):
    """A JSON-safe copy: numpy scalars and arrays to Python, NaN and infinities to None, keys to str."""
    if isinstance(obj, dict):
        return {str(k): clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [clean(v) for v in obj.tolist()]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        return x if math.isfinite(x) else None
    return obj


def to_json(report: dict) -> str:
    """The report as one JSON object (strict JSON: no NaN)."""
    return json.dumps(clean(report), allow_nan=False, indent=1)


# ---------------------------------------------------------------------------------------------------
# text
def _finite(x) -> bool:
    return x is not None and isinstance(x, (int, float, np.floating, np.integer)) and math.isfinite(float(x))


def _f(x, fmt="{:.4f}", none="-"):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return none
    return fmt.format(x)


def _pos(rep, xi, digits=4):
    """A position: SI (m) and dimensionless, or dimensionless only."""
    if not _finite(xi):
        return "-"
    L = (rep["units"].get("si") or {}).get("L_m")
    if L is None:
        return f"{xi:.{digits}f}"
    return f"{xi * L:.{digits}f} m ({xi:.{digits}f})"


def _mm(rep, d, digits=1):
    if not _finite(d):
        return "-"
    L = (rep["units"].get("si") or {}).get("L_m")
    if L is None:
        return f"{d:+.{digits + 3}f} L"
    return f"{d * L * 1e3:+.{digits}f} mm"


def _time(rep, t):
    if not _finite(t):
        return "-"
    ts = (rep["units"].get("si") or {}).get("time_scale_s")
    return f"{t * ts:.3f} s ({t:.3f})" if ts else f"{t:.3f}"


def _speed(rep, u):
    if not _finite(u):
        return "-"
    vs = (rep["units"].get("si") or {}).get("velocity_scale_m_per_s")
    return f"{u * vs:.3f} m/s ({u:.3f})" if vs else f"{u:.3f}"


def _opts(d: dict) -> str:
    return ", ".join(f"{k} = {v}" for k, v in d.items())


def _table(rows: list[list[str]], indent: str = "  ") -> list[str]:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    out = []
    for j, r in enumerate(rows):
        out.append(indent + "  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths))))
        if j == 0:
            out.append(indent + "  ".join("-" * w for w in widths))
    return out


def _error_text(rep, err: dict | None, short: bool = False) -> str:
    """A SolverError's reason and where; ``short`` keeps the reason up to its first parenthesis."""
    if not err:
        return ""
    where = []
    if err.get("t") is not None:
        where.append(f"t = {_time(rep, err['t'])}")
    if err.get("xi") is not None:
        where.append(f"xi = {_pos(rep, err['xi'], 3)}")
    reason = err.get("reason", "") or ""
    if short:
        reason = reason.split(" (")[0]
    return reason + (" at " + ", ".join(where) if where else "")


def _summary(rep: dict) -> list[str]:
    """A few lines: the converged runouts and the verdict, the viscosity's weight, the audit."""
    out = ["Summary"]
    cc = rep["crosscheck"]
    if cc["verdict"] != "undetermined":
        out.append(f"  runout (front at rest, estimated converged): Lagrangian {_pos(rep, cc['lagrangian']['converged'])} "
                   f"+/- {_mm(rep, cc['lagrangian']['error'])[1:]}, Eulerian {_pos(rep, cc['eulerian']['converged'])} "
                   f"+/- {_mm(rep, cc['eulerian']['error'])[1:]}: {cc['verdict'].upper()} "
                   f"(difference {_mm(rep, cc['difference'])}, bound {_mm(rep, cc['bound'])[1:]}"
                   + _bound_parts(rep, cc) + (", with caveats" if cc.get("caveats") else "") + ")")
    else:
        out.append("  runout: no converged estimate from at least one ladder (see the ladders)")
    rows = rep.get("viscosity") or []
    ok = [r for r in rows if r["distance_from_eulerian"] is not None and not r.get("warnings")]
    if ok:
        d = [r["distance_from_eulerian"] for r in ok]
        mus = sorted({r["mu"] for r in ok})
        out.append(f"  artificial viscosity mu = {', '.join(f'{m:g}' for m in mus)}: Lagrangian runout "
                   f"{_mm(rep, min(d))} to {_mm(rep, max(d))} from the converged Eulerian one")
    for r in rows:
        if r["status"] in ("failed", "error", "timeout"):
            out.append(f"  mu = {r['mu']:g}, {r['cells']} cells: {r['status']}: {_error_text(rep, r['error'], short=True)}")
    for s in ("lagrangian", "eulerian"):
        a = [x for x in rep["mass_audit"].get(s, []) if "max_l1" in x]
        if a:
            trend = " -> ".join(f"{x['max_l1']:.1e}" for x in a)
            grids = "/".join(f"{x.get('cells_per_length', 0):g}" for x in a)
            out.append(f"  mass audit {s.capitalize()}: max L1 {trend} on audit grids {grids} per L")
    out.append("")
    return out


def _bound_parts(rep: dict, c: dict) -> str:
    parts = c.get("bound_parts") or {}
    if not parts.get("threshold"):
        return ""
    return (f" ({_mm(rep, parts['discretization'])[1:]} discretization + {_mm(rep, parts['threshold'])[1:]} "
            "margin threshold)")


def _summary_lines(rep: dict, q: str, a: dict, indent: str = "    ") -> list[str]:
    """A ladder's estimate of one quantity: converged value, error bar and how it was made; the threshold."""
    how = {"observed": f"Richardson, order {_f(a['order'], '{:.2f}')} observed, x 1.25",
           "capped": "Richardson, observed order above 1 used as 1, x 1.25",
           "oscillating": "no order observed, the changes alternate in sign: the finest rung, 3 x the last change "
                          "(order 1 assumed)",
           "not converging": "no order observed, the changes do not fall: the finest rung, 3 x the spread of the "
                             "three finest",
           "assumed": "two rungs: the finest rung, 3 x the last change",
           "constant": "the three finest rungs agree exactly"}.get(a["order_source"], a["order_source"])
    out = [f"{indent}{q}: {_pos(rep, a['converged'])} +/- {_mm(rep, a['error'])[1:]} (estimated discretization error "
           f"of the finest rung; {how})"]
    t = a.get("threshold")
    if t and t.get("sensitivity") is not None:
        out.append(f"{indent}  margin threshold: read at h_front / {t['factor']:g} and x {t['factor']:g} "
                   f"(h_front = {t['h_front']:g} H) on the {t['cells']}-cell deposit, the {q} moves "
                   f"{_mm(rep, t['shift_below'])} / {_mm(rep, t['shift_above'])}: +/- {_mm(rep, t['sensitivity'])[1:]} "
                   "by definition (added to the cross-check's bound)")
    return out


def _crosscheck_lines(rep: dict, cc: dict, indent: str = "  ") -> list[str]:
    """The verdict lines of one cross-check (front, rear, volume quantiles) and its caveats."""
    out = []
    for c in (cc, cc["rear"], *cc.get("quantiles", {}).values()):
        if c["verdict"] == "undetermined":
            out.append(f"{indent}{c['quantity']}: UNDETERMINED (a ladder gave no estimate)")
            continue
        out.append(f"{indent}{c['quantity']}: {c['verdict'].upper()}: Lagrangian {_pos(rep, c['lagrangian']['converged'])} "
                   f"+/- {_mm(rep, c['lagrangian']['error'])[1:]}, Eulerian {_pos(rep, c['eulerian']['converged'])} "
                   f"+/- {_mm(rep, c['eulerian']['error'])[1:]}; difference {_mm(rep, c['difference'])} against "
                   f"{_mm(rep, c['bound'])[1:]}" + _bound_parts(rep, c) + f" (ratio {_f(c['ratio'], '{:.2f}')})")
    if cc.get("caveats"):
        out.append(f"{indent}caveats (the verdict is only as good as the weaker ladder):")
        for cv in dict.fromkeys(cc["caveats"] + cc["rear"].get("caveats", [])):
            out.append(f"{indent}  - {cv}")
    return out


def _health_lines(rep: dict, sl: dict, se: dict) -> list[str]:
    """The health table of the two finest runs (savage_hutter.diagnostics.health), with its concerns."""
    hl, he = sl.get("health"), se.get("health")
    if not hl and not he:
        return []
    out = ["Health of the finest runs (the stress suite's measures, savage_hutter.diagnostics; "
           "'concerns' lists what exceeds its bounds)"]

    def cell(h, fn):
        if not h or "finite" not in h:
            return "-"
        return fn(h) if h["finite"] else "not finite"

    rows = [["", "Lagrangian", "Eulerian"]]
    rows.append(["mass + outflow, relative error"] + [cell(h, lambda h: f"{h['mass_error']:.1e}") for h in (hl, he)])
    rows.append(["least thickness h"] + [cell(h, lambda h: f"{h['min_h']:.3g}") for h in (hl, he)])
    rows.append(["energy: largest rise / released"]
                + [cell(h, lambda h: f"{h['energy_rise']:.2e} " + (
                    f"(K constant: bound {h['energy_bound']:.1e})" if h["constant_k"]
                    else "(K switches, Eq. 13: shown, not judged)")) for h in (hl, he)])
    rows.append(["second difference of h: sign changes, longest alternation"]
                + [cell(h, lambda h: f"{h['sign_changes']}, {h['alternation']}"
                        + (f" (at {_time(rep, h['alternation_t'])})" if h.get("alternation_t") is not None else ""))
                   for h in (hl, he)])
    rows.append(["at rest with u exactly 0; deposit held by friction"]
                + [cell(h, lambda h: ("yes" if h["at_rest"] else "no") + (
                    "" if h.get("equilibrium_excess") is None else
                    ("; held" if h["equilibrium_excess"] <= 1e-12 else
                     f"; NOT held at {_pos(rep, h['equilibrium_xi'])}"))) for h in (hl, he)])
    rows.append(["concerns"] + [("none" if h.get("ok") else "; ".join(h.get("concerns", []))) if h else "-"
                                for h in (hl, he)])
    out.extend(_table(rows))
    out.append("")
    return out


def render(rep: dict) -> str:
    """The readable terminal report."""
    sc = rep["scene"]
    L = []
    add = L.append
    add(f"Savage-Hutter run-out: {sc['name']} - {sc['description']}")
    add(f"  source {sc['source']}; bed {sc['bed']}; eps = {sc['eps']:.4g}; release {sc['release']['shape']} "
        f"of length {_pos(rep, sc['release']['length'], 3)}")
    m = sc["material"]
    add(f"  delta = {m['delta_deg']:.4g} deg, phi = {m['phi_deg']:.4g} deg, K_act = {m['k_act']:.4f}, "
        f"K_pass = {m['k_pass']:.4f}" + (f"; released mass {sc['mass_kg']:.2f} kg" if sc.get("mass_kg") else ""))
    si = rep["units"].get("si")
    if si:
        add(f"  scales: L = {si['L_m']:g} m, H = {si['H_m']:g} m; time unit {si['time_scale_s']:.4f} s, "
            f"velocity unit {si['velocity_scale_m_per_s']:.4f} m/s; positions along the bed from its top")
    else:
        add("  dimensionless scene: positions in units of L, time in sqrt(L/g)")
    add("")
    add("Effects simulated")
    for e in rep["effects"]:
        add(f"  - {e['description']}")
    add("")

    # runout ---------------------------------------------------------------------------------------
    sl, se = rep["solvers"]["lagrangian"], rep["solvers"]["eulerian"]
    add("Runout (each solver's finest run; SI and dimensionless)")
    rows = [["", f"Lagrangian ({sl['cells']} cells, {_opts(sl['options'])})",
             f"Eulerian ({se['cells']} cells, {_opts(se['options'])})"]]
    rows.append(["front at rest"] + [_pos(rep, s["front"]) for s in (sl, se)])
    rows.append(["rear at rest"] + [_pos(rep, s["rear"]) for s in (sl, se)])
    rows.append(["deposit length"] + [_pos(rep, s["length"]) for s in (sl, se)])
    if "front_beyond_runout_zone_start" in sl or "front_beyond_runout_zone_start" in se:
        rows.append(["front beyond start of run-out zone"]
                    + [_pos(rep, s.get("front_beyond_runout_zone_start")) for s in (sl, se)])
    rows.append(["stop time"] + [_time(rep, s["stop_time"]) if s["stop_time"] is not None else
                                 (f"not at rest by {_time(rep, s.get('t_final'))}" if s.get("t_final") is not None else "-")
                                 for s in (sl, se)])
    rows.append(["peak front speed"] + [_speed(rep, s["peak_front_speed"]) for s in (sl, se)])
    rows.append(["status"] + [s["status"] + (": " + _error_text(rep, s["error"]) if s["error"] else "")
                              + ("; " + "; ".join(s["warnings"]) if s.get("warnings") else "")
                              for s in (sl, se)])
    rows.append(["wall time"] + [f"{s['seconds']:.2f} s" for s in (sl, se)])
    L.extend(_table(rows))
    add("")
    L.extend(_health_lines(rep, sl, se))

    if rep.get("paper"):
        add("Beside the paper's observations (HSN89, experiment 88: 2000 g on the 50 deg chute)")
        pl, pe = rep["paper"].get("lagrangian"), rep["paper"].get("eulerian")
        rows = [["paper", "computed: Lagrangian", "Eulerian"]]

        def both(fn):
            return [fn(p) if p else "-" for p in (pl, pe)]

        rows.append(["rear nearly at rest for ~0.5 s"]
                    + both(lambda p: f"rear moved {_f(p['rear_nearly_at_rest']['moved_m'], '{:.3f}')} m by "
                                     + _time(rep, p["rear_nearly_at_rest"]["t"])))
        rows.append(["length passes a maximum"]
                    + both(lambda p: ("yes" if p["length_maximum"]["passes_maximum"] else "no")
                           + f": {_pos(rep, p['length_maximum']['max_length'], 3)} at "
                           + _time(rep, p["length_maximum"]["t"])
                           + f", final {_pos(rep, p['length_maximum']['final_length'], 3)}"))
        rows.append(["front well into the horizontal part"]
                    + both(lambda p: _pos(rep, (p.get("front_into_runout_zone") or {}).get("beyond_start"), 3)
                           + " beyond its start"))
        rows.append(["rear stops soon after reaching it"]
                    + both(lambda p: "reaches " + _time(rep, p["rear_stops_after_reaching_horizontal"]["t_reaches"])
                           + ", stops " + _time(rep, p["rear_stops_after_reaching_horizontal"]["t_stops"])))
        rows.append(["motion lasts ~1.4 s (2000 g)"]
                    + [((_time(rep, p["motion_duration"]["t"]) if p["motion_duration"]["t"] is not None
                         else f"not at rest by {_time(rep, so.get('t_final'))}")
                        + f"; the front stops at {_time(rep, p['motion_duration'].get('t_front_stops'))}") if p else "-"
                       for p, so in ((pl, sl), (pe, se))])
        L.extend(_table(rows))
        add(f"  (rear 'nearly at rest' = until it has moved {pl['rear_nearly_at_rest']['definition'].split('moved ')[-1] if pl else '0.05 L'})")
        add("")

    # deposit --------------------------------------------------------------------------------------
    dl, de = rep["deposit"].get("lagrangian"), rep["deposit"].get("eulerian")
    if dl or de:
        ref = dl or de
        unit = "mm" if si else "L"
        scale = si["L_m"] * 1e3 if si else 1.0
        add(f"Deposit: fraction of the mass per {ref['width'] * scale:g} {unit}, from the start of the run-out zone"
            + ("" if sc.get("runout_zone_start") is not None else " (the top of the bed)"))
        # union of the bins
        keys = {}
        for d in (dl, de):
            for b in (d or {}).get("bins", []):
                keys[round(b["from"] / ref["width"])] = b
        rows = [[f"bin ({unit})", "Lagrangian", "Eulerian"]]
        for k in sorted(keys):
            a, b = k * ref["width"] * scale, (k + 1) * ref["width"] * scale
            vals = []
            for d in (dl, de):
                v = None
                for bb in (d or {}).get("bins", []):
                    if round(bb["from"] / ref["width"]) == k:
                        v = bb["fraction"]
                vals.append(_f(v, "{:.3f}"))
            rows.append([f"{a:g} to {b:g}"] + vals)
        L.extend(_table(rows))
        add("")

    # convergence ----------------------------------------------------------------------------------
    add("Convergence ladders (cells double from rung to rung)")
    for s in ("lagrangian", "eulerian"):
        rows_in = rep["convergence"][s]
        opts = _opts(rep["plan"][f"{s}_options"])
        add(f"  {s.capitalize()} ({opts})")
        rows = [["cells", "front at rest", "change", "order", "Richardson", "rear at rest", "change", "order",
                 "Richardson", "stop time", "seconds"]]
        for r in rows_in:
            if r["status"] in ("failed", "error"):
                rows.append([str(r["cells"]), r["status"] + ": " + _error_text(rep, r["error"])[:60]] + [""] * 8
                            + [f"{r['seconds']:.2f}"])
                continue
            rows.append([str(r["cells"]), _pos(rep, r["front"]), _mm(rep, r["change_front"]),
                         _f(r["order_front"], "{:.2f}"), _pos(rep, r["richardson_front"]),
                         _pos(rep, r["rear"]), _mm(rep, r["change_rear"]), _f(r["order_rear"], "{:.2f}"),
                         _pos(rep, r["richardson_rear"]), _time(rep, r["stop_time"]), f"{r['seconds']:.2f}"])
        L.extend(_table(rows, "    "))
        cs = rep["convergence_summary"][s]
        for q in ("front", "rear"):
            a = cs[q]
            if a["converged"] is None:
                add(f"    {q}: no estimate")
                continue
            L.extend(_summary_lines(rep, q, a))
    add("")

    for lab, ex in (rep.get("extra_ladders") or {}).items():
        add(f"  {lab.replace('_', ' ').capitalize()} ({_opts(ex['options'])})"
            + ("" if ex.get("crosscheck") else ", for the work-precision comparison"))
        rows = [["cells", "front at rest", "change", "order", "Richardson", "rear at rest", "change", "stop time",
                 "seconds"]]
        for r in ex["rows"]:
            if r["status"] in ("failed", "error", "timeout"):
                rows.append([str(r["cells"]), r["status"] + ": " + _error_text(rep, r["error"], short=True)]
                            + [""] * 6 + [f"{r['seconds']:.2f}"])
                continue
            rows.append([str(r["cells"]), _pos(rep, r["front"]), _mm(rep, r["change_front"]),
                         _f(r["order_front"], "{:.2f}"), _pos(rep, r["richardson_front"]), _pos(rep, r["rear"]),
                         _mm(rep, r["change_rear"]), _time(rep, r["stop_time"]), f"{r['seconds']:.2f}"])
        L.extend(_table(rows, "    "))
        a = ex["front"]
        if a["converged"] is not None:
            L.extend(_summary_lines(rep, "front", a))
    add("")

    # cross-check ----------------------------------------------------------------------------------
    cc = rep["crosscheck"]
    add("Cross-check verdict (converged runouts against their estimated discretization errors)")
    L.extend(_crosscheck_lines(rep, cc))
    mu = (rep.get("plan") or {}).get("lagrangian_options", {}).get("mu")
    if mu:
        # the viscosity is a term of the Lagrangian's equations, not an error that refinement removes
        add(f"  note: the Lagrangian ladder keeps its artificial viscosity fixed (mu = {mu:g}), a term of the "
            "equations it solves that refinement does not remove;")
        add("        the Eulerian solves them without it: a DISAGREE line can measure that term rather than a "
            "discretization error (the viscosity sweep below; README, \"Reading the cross-check\").")
    for lab, ex in (rep.get("extra_ladders") or {}).items():
        if ex.get("crosscheck"):
            add(f"  with the Lagrangian viscosity vanishing under refinement ({lab.replace('_', ' ')}: "
                f"{_opts(ex['options'])}: mu = {ex['options'].get('mu_times_cells', 1):g} / cells), the same "
                "equations as the Eulerian's:")
            L.extend(_crosscheck_lines(rep, ex["crosscheck"], "    "))
    add("")

    # work precision -------------------------------------------------------------------------------
    wp = rep["work_precision"]
    add("What accuracy costs (error in runout relative to the front's travel, against each solver's own "
        "estimate; the finest rung's is its error bar)")
    rows = [["", "error of finest rung"] + [f"seconds to {100 * t:g} %" for t in wp["tolerances"]]]
    names = [k for k in wp if isinstance(wp[k], dict) and "points" in wp[k]]
    for s in names:
        pts = wp[s]["points"]
        fin = wp[s].get("finest_error") if pts else None
        cells = [f"{100 * fin:.3g} % in {pts[-1]['seconds']:.2f} s" if fin is not None else "-"]
        for t in wp["tolerances"]:
            n = wp[s]["seconds_to"][f"{t:g}"]
            cells.append(f"{n['seconds']:.3g} s ({n['how']})" if n["seconds"] is not None else f"- ({n['how']})")
        rows.append([s.replace("_", " ").capitalize()] + cells)
    L.extend(_table(rows))
    add("")

    # viscosity ------------------------------------------------------------------------------------
    add("Artificial viscosity of the Lagrangian scheme (distance of its runout from the converged Eulerian runout)")
    rows = [["mu", "cells", "front at rest", "distance", "status"]]
    for r in rep["viscosity"]:
        st = r["status"] if not r["error"] else f"{r['status']}: {_error_text(rep, r['error'], short=True)}"
        if r.get("warnings"):
            st += "; " + "; ".join(r["warnings"])
        rows.append([f"{r['mu']:g}", str(r["cells"]), _pos(rep, r["front"]), _mm(rep, r["distance_from_eulerian"]), st])
    L.extend(_table(rows))
    add("")

    # variants -----------------------------------------------------------------------------------------
    if rep.get("variants"):
        add("What an option changes (beside the ladder run with the same cells)")
        rows = [["solver", "cells", "option", "front at rest", "change", "rear at rest", "change", "status"]]
        for v in rep["variants"]:
            rows.append([v["solver"], str(v["cells"]), _opts(v["changed"]), _pos(rep, v["front"]),
                         _mm(rep, v["front_change"]), _pos(rep, v["rear"]), _mm(rep, v["rear_change"]),
                         v["status"] + (": " + _error_text(rep, v["error"]) if v["error"] else "")])
        L.extend(_table(rows))
        add("")

    # mass audit -----------------------------------------------------------------------------------
    ma = rep["mass_audit"]
    add("Mass audit (fipy van Leer advection of h with each solver's velocities; L1 distance / volume)")
    for s in ("lagrangian", "eulerian"):
        for a in ma[s]:
            if "error" in a:
                add(f"  {s.capitalize()} {a['cells']} cells: not audited ({a['error']})")
                continue
            k = int(np.argmax(a["l1"]))
            add(f"  {s.capitalize()} {a['cells']} cells, audit grid {a.get('cells_per_length', 0):g}/L "
                f"({a['grid_cells']} cells): max {a['max_l1']:.2e} (at {_time(rep, a['t'][k])}), "
                f"final {a['final_l1']:.2e}; {a['steps']} steps, fipy volume drift {a['mass_drift']:.1e}, "
                f"{a['seconds']:.1f} s")
        ok = [a for a in ma[s] if "max_l1" in a]
        if len(ok) >= 2:
            r = ok[-1]["max_l1"] / ok[0]["max_l1"]
            verdict = ("shrinks with the audit grid: consistent with its velocities to the audit's resolution"
                       if r < 0.8 else "does not shrink with the audit grid: h moves where the solver's "
                                       "velocity does not carry it")
            add(f"    max L1 {ok[0]['max_l1']:.2e} -> {ok[-1]['max_l1']:.2e} (x {r:.2f}) as the audit grid is "
                f"refined from {ok[0].get('cells_per_length', 0):g} to {ok[-1].get('cells_per_length', 0):g} "
                f"cells per L: {verdict}")
    add("")
    L.extend(_summary(rep))
    if rep.get("figures"):
        add("Figures: " + ", ".join(rep["figures"]))
    tm = rep.get("timing", {})
    add(f"Total time: {tm.get('total_seconds', float('nan')):.1f} s (runs and audits "
        f"{tm.get('runs_and_audits_seconds', float('nan')):.1f} s wall on {rep['plan']['jobs']} worker(s))")
    return "\n".join(L) + "\n"
