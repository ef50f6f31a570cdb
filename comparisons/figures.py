"""The harness figures (matplotlib, Agg): trajectories as HSN89 Fig. 5, profiles on the bed, kymograph,
deposit, convergence, work-precision, viscosity sweep and mass audit.

Every figure takes the report dict of :mod:`comparisons.runout` (and, where it needs them, the finest
runs' results); axes are in SI units (m along the bed, s) when the scene has SI scales, dimensionless
otherwise; titles name the scene and the solver.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["draw_all", "trajectories", "profiles_on_bed", "kymograph", "deposit", "convergence",
           "work_precision", "viscosity", "mass_audit"]

COLORS = {"lagrangian": "#1f77b4", "eulerian": "#d62728"}
NAMES = {"lagrangian": "Lagrangian", "eulerian": "Eulerian"}


def _plt():
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "ps", "cairo"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


class _Units:
    """Conversions of a scene for axes: positions, times, velocities, thickness."""

    def __init__(self, scene):
        sc = scene.scales
        self.si = sc.has_si
        self.L = sc.length if self.si else 1.0
        self.H = sc.height if self.si else 1.0
        self.T = sc.time_scale if self.si else 1.0
        self.eps = scene.eps

    def x(self, xi):
        return np.asarray(xi) * self.L

    def t(self, t):
        return np.asarray(t) * self.T

    @property
    def xlabel(self):
        return "distance along the bed from its top (m)" if self.si else r"$\xi$ (units of L)"

    @property
    def tlabel(self):
        return "time (s)" if self.si else r"$t$ (units of $\sqrt{L/g}$)"

    @property
    def lunit(self):
        return "m" if self.si else "L"

    def mm(self, d):
        """A distance for a 'how far' axis: mm in SI, L otherwise."""
        return np.asarray(d, dtype=float) * (self.L * 1e3 if self.si else 1.0)

    @property
    def mmlabel(self):
        return "mm" if self.si else "L"


def _opts(d: dict) -> str:
    return ", ".join(f"{k}={v}" for k, v in d.items())


def _solver_label(rep, s):
    so = rep["solvers"][s]
    return f"{NAMES[s]} ({so['cells']} cells, {_opts(so['options'])})"


def _window(material) -> tuple[float, str]:
    """The time range worth drawing: to 1.25 x the latest stop time of the finest runs that came to rest.

    A run still creeping long after the others stopped would otherwise squeeze the motion into the
    first few percent of the axis; the note says where a run goes on.
    """
    res = [r for r in material["finest"].values() if r is not None]
    if not res:
        return 1.0, ""
    t_all = max(float(r.t[-1]) for r in res)
    stops = [r.stop_time for r in res if r.stop_time is not None]
    if not stops:
        return t_all, ""
    t_win = min(t_all, 1.25 * max(stops))
    going = [r for r in res if r.stop_time is None and float(r.t[-1]) > t_win]
    note = "; ".join(f"{NAMES.get(r.solver, r.solver)} not at rest, runs to {_Units(material['scene']).t(r.t[-1]):.3g}"
                     f"{' s' if material['scene'].scales.has_si else ''}" for r in going)
    return t_win, note


def _save(fig, out: Path, name: str, files: list) -> None:
    fig.savefig(out / name, dpi=110)
    _plt().close(fig)
    files.append(name)


def trajectories(rep, material, out: Path, files: list) -> None:
    """Front and rear against time, and length against time, both solvers (as HSN89 Fig. 5)."""
    plt = _plt()
    scene = material["scene"]
    u = _Units(scene)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.6))
    for s, res in material["finest"].items():
        if res is None:
            continue
        c = COLORS[s]
        ax1.plot(u.t(res.t), u.x(res.front), color=c, label=f"{_solver_label(rep, s)}: front")
        ax1.plot(u.t(res.t), u.x(res.rear), color=c, ls="--", label=f"{NAMES[s]}: rear")
        ax2.plot(u.t(res.t), u.x(res.front - res.rear), color=c, label=_solver_label(rep, s))
    rz = rep["scene"].get("runout_zone_start")
    if rz is not None:
        ax1.axhline(u.x(rz), color="0.5", lw=0.8, ls=":")
        ax1.annotate("start of the horizontal run-out zone", (0.01, u.x(rz)), xycoords=("axes fraction", "data"),
                     va="bottom", fontsize=8, color="0.35")
        bed = scene.bed
        ax1.axhline(u.x(bed.s[1]), color="0.7", lw=0.8, ls=":")
        ax1.annotate("end of the incline", (0.01, u.x(bed.s[1])), xycoords=("axes fraction", "data"),
                     va="top", fontsize=8, color="0.45")
    t_win, note = _window(material)
    ax1.set_xlabel(u.tlabel + (f"  ({note})" if note else ""))
    ax1.set_ylabel(f"front and rear position ({u.lunit} along the bed)")
    ax1.set_title(f"{scene.name}: front and rear against time, Lagrangian and Eulerian")
    ax1.legend(fontsize=8, loc="center right")
    ax2.set_xlabel(u.tlabel + (f"  ({note})" if note else ""))
    ax2.set_ylabel(f"pile length front - rear ({u.lunit})")
    ax2.set_title(f"{scene.name}: pile length against time, Lagrangian and Eulerian")
    ax2.legend(fontsize=8, loc="lower right")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
        ax.set_xlim(0, float(u.t(t_win)))
    fig.tight_layout()
    _save(fig, out, "trajectories.png", files)


def _pick_times(res, n: int, t_end: float | None = None):
    t = np.asarray(res.t)
    targets = np.linspace(t[0], min(t[-1], t_end) if t_end is not None else t[-1], n)
    return sorted({int(np.argmin(np.abs(t - x))) for x in targets})


def profiles_on_bed(rep, material, out: Path, files: list, n_times: int = 7, exaggeration: float = 3.0) -> None:
    """Thickness along the chute at several times, drawn normal to the bed in the (X, Y) plane.

    The thickness is drawn ``exaggeration`` times its true size (stated in the title) so that the thin
    deposit shows at the scale of the chute.
    """
    plt = _plt()
    scene = material["scene"]
    bed = scene.bed
    u = _Units(scene)
    avail = [(s, r) for s, r in material["finest"].items() if r is not None]
    if not avail:
        return
    lo = min(float(np.nanmin(r.rear)) for _, r in avail)
    hi = max(float(np.nanmax(r.front)) for _, r in avail)
    xs_bed = np.linspace(bed.start, min(bed.end, hi + 0.15 * (hi - lo)), 800)
    Xb, Zb = bed.xy(xs_bed)
    fig, axes = plt.subplots(len(avail), 1, figsize=(13, 3.9 * len(avail)), squeeze=False)
    cmap = plt.get_cmap("viridis")
    for ax, (s, res) in zip(axes[:, 0], avail):
        ax.plot(u.x(Xb), u.x(Zb), color="k", lw=1.2)
        ks = _pick_times(res, n_times, _window(material)[0] / 1.25 if res.stop_time is None else None)
        ks = [k for k in ks if np.isfinite(res.front[k]) and np.isfinite(res.rear[k])]
        for j, k in enumerate(ks):
            xsurf_xi, hh = _profile(res, k)
            X, Z = bed.xy(xsurf_xi)
            z = bed.zeta(xsurf_xi)
            d = exaggeration * hh * u.eps  # thickness in units of L, normal to the bed
            Xs, Zs = X + d * np.sin(z), Z + d * np.cos(z)
            col = cmap(j / max(1, len(ks) - 1))
            ax.fill(u.x(np.concatenate([X, Xs[::-1]])), u.x(np.concatenate([Z, Zs[::-1]])), color=col, alpha=0.35, lw=0)
            tt = u.t(res.t[k])
            ax.plot(u.x(Xs), u.x(Zs), color=col, lw=1.2, label=(f"t = {tt:.2f} s" if u.si else f"t = {tt:.2f}"))
        ax.set_aspect("equal")
        ax.set_xlabel("horizontal distance X (m)" if u.si else "X (units of L)")
        ax.set_ylabel("elevation Y (m)" if u.si else "Y (units of L)")
        scale = "true scale" if exaggeration == 1 else f"thickness x {exaggeration:g}"
        ax.set_title(f"{scene.name}: thickness normal to the bed, {_solver_label(rep, s)} ({scale})")
        ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.01, 0.5))
        ax.grid(alpha=0.25)
    fig.tight_layout()
    _save(fig, out, "profiles_on_bed.png", files)


def _profile(res, k):
    """The thickness of output k as a line from rear to front (zero at the margins)."""
    from .mass_audit import profile

    return profile(res.x[k], res.h[k], float(res.rear[k]), float(res.front[k]))


def kymograph(rep, material, out: Path, files: list) -> None:
    """The Eulerian thickness h(xi, t) as a colour map over distance and time."""
    res = material["finest"].get("eulerian")
    if res is None:
        return
    plt = _plt()
    scene = material["scene"]
    u = _Units(scene)
    lo = float(np.nanmin(res.rear)) - 0.3
    hi = float(np.nanmax(res.front)) + 0.3
    x = np.asarray(res.x[0]) if np.ndim(res.x) == 2 else np.asarray(res.x)
    sel = (x >= lo) & (x <= hi)
    t_win, note = _window(material)
    kt = np.asarray(res.t) <= t_win * (1 + 1e-12)
    h = np.asarray(res.h)[kt][:, sel] * u.H
    fig, ax = plt.subplots(figsize=(10, 5))
    pc = ax.pcolormesh(u.x(x[sel]), u.t(res.t[kt]), h, shading="nearest", cmap="magma_r")
    ax.plot(u.x(res.front[kt]), u.t(res.t[kt]), color="c", lw=0.8, label="front and rear")
    ax.plot(u.x(res.rear[kt]), u.t(res.t[kt]), color="c", lw=0.8)
    cb = fig.colorbar(pc, ax=ax)
    cb.set_label("thickness h (m)" if u.si else "h (units of H)")
    rz = rep["scene"].get("runout_zone_start")
    if rz is not None:
        ax.axvline(u.x(rz), color="0.4", lw=0.8, ls=":", label="start of the run-out zone")
    ax.set_xlabel(u.xlabel)
    ax.set_ylabel(u.tlabel + (f"\n({note}; cut here)" if note else ""))
    ax.set_title(f"{scene.name}: kymograph of the thickness, {_solver_label(rep, 'eulerian')}")
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    _save(fig, out, "kymograph_eulerian.png", files)


def deposit(rep, material, out: Path, files: list) -> None:
    """The deposit's mass fraction per bin (50 mm) along the run-out zone, both solvers."""
    deps = {s: d for s, d in rep["deposit"].items() if d}
    if not deps:
        return
    plt = _plt()
    scene = material["scene"]
    u = _Units(scene)
    fig, ax = plt.subplots(figsize=(10, 4.5))
    width = next(iter(deps.values()))["width"]
    k = 0
    for s, d in deps.items():
        left = u.mm(np.array([b["from"] for b in d["bins"]]))
        frac = np.array([b["fraction"] for b in d["bins"]])
        w = u.mm(width)
        ax.bar(left + w * (0.05 + 0.45 * k), frac, width=0.45 * w, align="edge", color=COLORS[s],
               label=_solver_label(rep, s))
        k += 1
    ax.axvline(0.0, color="0.4", lw=0.8, ls=":")
    where = "the start of the horizontal run-out zone" if rep["scene"].get("runout_zone_start") is not None \
        else "the top of the bed"
    ax.set_xlabel(f"distance from {where} ({u.mmlabel})")
    ax.set_ylabel(f"fraction of the mass per {u.mm(width):g} {u.mmlabel}")
    ax.set_title(f"{scene.name}: deposit distribution at rest, Lagrangian and Eulerian (finest runs)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    _save(fig, out, "deposit.png", files)


def convergence(rep, material, out: Path, files: list) -> None:
    """Ladders: runout against cells, and the size of the change from rung to rung (log-log)."""
    plt = _plt()
    scene = material["scene"]
    u = _Units(scene)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
    for s in ("lagrangian", "eulerian"):
        rows = [r for r in rep["convergence"][s] if r["front"] is not None]
        if not rows:
            continue
        n = np.array([r["cells"] for r in rows])
        f = np.array([r["front"] for r in rows])
        ax1.semilogx(n, u.x(f), "o-", color=COLORS[s], label=f"{NAMES[s]} front at rest")
        summ = rep["convergence_summary"][s]["front"]
        conv = summ["converged"]
        if conv is not None:
            src = "Richardson" if summ.get("order_source") in ("observed", "capped") else "no order: finest rung"
            ax1.axhline(u.x(conv), color=COLORS[s], ls=":", lw=1, label=f"{NAMES[s]} estimate ({src})")
            if summ.get("error"):
                ax1.axhspan(u.x(conv - summ["error"]), u.x(conv + summ["error"]), color=COLORS[s], alpha=0.12,
                            lw=0, label="+/- its error bar")
        ch = [(r["cells"], abs(r["change_front"])) for r in rows if r["change_front"]]
        if ch:
            c, d = zip(*ch)
            ax2.loglog(c, u.mm(d), "o-", color=COLORS[s], label=f"{NAMES[s]}: |change of front|")
        chr_ = [(r["cells"], abs(r["change_rear"])) for r in rows if r["change_rear"]]
        if chr_:
            c, d = zip(*chr_)
            ax2.loglog(c, u.mm(d), "s--", color=COLORS[s], alpha=0.7, label=f"{NAMES[s]}: |change of rear|")
    if ax2.lines:
        xs = np.array(ax2.get_xlim())
        y0 = max(line.get_ydata()[0] for line in ax2.lines)
        ax2.loglog(xs, y0 * (xs / xs[0]) ** -1, color="0.6", lw=0.8, ls="-.", label="slope -1")
    ticks = sorted({r["cells"] for s_ in ("lagrangian", "eulerian") for r in rep["convergence"][s_]})
    for ax in (ax1, ax2):
        _cell_ticks(ax, ticks)
    ax1.set_xlabel("cells across the released pile")
    ax1.set_ylabel(f"front at rest ({u.lunit} along the bed)")
    ax1.set_title(f"{scene.name}: runout on the ladders, Lagrangian and Eulerian")
    ax2.set_xlabel("cells across the released pile")
    ax2.set_ylabel(f"change from the previous rung ({u.mmlabel})")
    ax2.set_title(f"{scene.name}: change from rung to rung, both solvers")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, out, "convergence.png", files)


def _cell_ticks(ax, ticks) -> None:
    """Plain-number ticks at the ladder's cells on a log axis."""
    from matplotlib.ticker import FixedLocator, NullLocator, ScalarFormatter

    if not ticks:
        return
    ax.xaxis.set_major_locator(FixedLocator(ticks))
    ax.xaxis.set_minor_locator(NullLocator())
    ax.xaxis.set_major_formatter(ScalarFormatter())


def work_precision(rep, material, out: Path, files: list) -> None:
    """Error in runout against wall seconds for both solvers (work-precision diagram)."""
    plt = _plt()
    scene = material["scene"]
    wp = rep["work_precision"]
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    names = [k for k in wp if isinstance(wp[k], dict) and "points" in wp[k]]
    for s in names:
        pts = [p for p in wp[s]["points"] if p["error"] is not None and p["error"] > 0 and p["seconds"] > 0]
        if not pts:
            continue
        sec = [p["seconds"] for p in pts]
        err = [100 * p["error"] for p in pts]
        if s in COLORS:
            col, style = COLORS[s], "o-"
            label = _solver_label(rep, s).replace(f"{rep['solvers'][s]['cells']} cells, ", "")
        else:
            ex = (rep.get("extra_ladders") or {}).get(s, {})
            col = COLORS.get(ex.get("solver"), "0.3")
            style = "s--"
            label = f"{NAMES.get(ex.get('solver'), s)} ({_opts(ex.get('options', {}))})"
        ax.loglog(sec, err, style, color=col, label=label)
        for p, x, y in zip(pts, sec, err):
            ax.annotate(str(p["cells"]), (x, y), textcoords="offset points", xytext=(4, 4), fontsize=7,
                        color=col)
        for tol in wp["tolerances"]:
            need = wp[s]["seconds_to"][f"{tol:g}"]
            if need["seconds"] is not None and need["how"] in ("interpolated", "extrapolated"):
                ax.plot([need["seconds"]], [100 * tol], marker="x" if need["how"] == "extrapolated" else "+",
                        ms=9, color=col, ls="none")
    for tol in wp["tolerances"]:
        ax.axhline(100 * tol, color="0.5", lw=0.8, ls=":")
        ax.annotate(f"{100 * tol:g} %", (0.01, 100 * tol), xycoords=("axes fraction", "data"), ha="left",
                    va="bottom", fontsize=8, color="0.4")
    ax.set_xlabel("wall seconds per run")
    ax.set_ylabel("error in runout (% of the front's travel)")
    ax.set_title(f"{scene.name}: work-precision, Lagrangian and Eulerian (labels: cells;\n+/x: 1 % and 0.1 % "
                 "interpolated/extrapolated; errors against each solver's own estimate)", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, out, "work_precision.png", files)


def viscosity(rep, material, out: Path, files: list) -> None:
    """The viscosity sweep: runout distance from the converged Eulerian runout against mu; front against time."""
    plt = _plt()
    scene = material["scene"]
    u = _Units(scene)
    rows = rep["viscosity"]
    cells = sorted({r["cells"] for r in rows})
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.6))
    markers = ["o", "s", "^", "D"]
    notes = []
    for j, c in enumerate(cells):
        rs = [r for r in rows if r["cells"] == c]
        ok = [r for r in rs if r["distance_from_eulerian"] is not None and not r.get("warnings")]
        if ok:
            ax1.plot([r["mu"] for r in ok], u.mm([r["distance_from_eulerian"] for r in ok]),
                     marker=markers[j % 4], ls="-", label=f"Lagrangian, {c} cells")
        for r in rs:
            if r["distance_from_eulerian"] is not None and r.get("warnings"):
                ax1.plot([r["mu"]], [0.0], marker="^", mfc="none", mec="k", ms=9, ls="none")
                notes.append(f"^ mu = {r['mu']:g}, {c} cells: ends {u.mm(r['distance_from_eulerian']):+.0f} "
                             f"{u.mmlabel} away; {r['warnings'][0].split(' (')[0]}")
            if r["status"] in ("failed", "error", "timeout"):
                ax1.plot([r["mu"]], [0.0], marker="x", color="k", ms=9, ls="none")
                err = r["error"] or {}
                where = []
                if err.get("t") is not None:
                    where.append(f"t = {u.t(err['t']):.3g}{' s' if u.si else ''}")
                if err.get("xi") is not None:
                    where.append(f"xi = {u.x(err['xi']):.3g} {u.lunit}")
                what = "stopped after the run limit" if r["status"] == "timeout" else \
                    (err.get("reason") or "fails").split(" (")[0]
                notes.append(f"x mu = {r['mu']:g}, {c} cells: {what}" + (f" at {', '.join(where)}" if where else ""))
    ax1.axhline(0.0, color=COLORS["eulerian"], lw=1, ls=":", label="converged Eulerian runout")
    err_e = (rep.get("crosscheck") or {}).get("eulerian", {}).get("error")
    if err_e:
        ax1.axhspan(-float(u.mm(err_e)), float(u.mm(err_e)), color=COLORS["eulerian"], alpha=0.12,
                    label="+/- its estimated discretization error")
    ax1.set_xlabel(r"artificial viscosity $\mu$")
    ax1.set_ylabel(f"Lagrangian runout - converged Eulerian runout ({u.mmlabel})")
    ax1.set_title(f"{scene.name}: Lagrangian artificial viscosity (x: no result; ^: see note)")
    ax1.legend(fontsize=8)
    ax1.grid(alpha=0.3)
    # trajectories of the finer sweep
    fine = cells[-1] if cells else None
    cmap = plt.get_cmap("viridis")
    for r in material["viscosity"]:
        if r.task.cells != fine or r.result is None:
            continue
        mu = dict(r.task.options).get("mu")
        col = cmap(mu / max(max(v["mu"] for v in rows), 1e-12))
        ax2.plot(u.t(r.result.t), u.x(r.result.front), color=col, label=f"mu = {mu:g}")
        ax2.plot(u.t(r.result.t), u.x(r.result.rear), color=col, ls="--")
    e = material["finest"].get("eulerian")
    if e is not None:
        ax2.plot(u.t(e.t), u.x(e.front), color=COLORS["eulerian"], lw=0.8, ls=":", label="Eulerian (finest)")
        ax2.plot(u.t(e.t), u.x(e.rear), color=COLORS["eulerian"], lw=0.8, ls=":")
    ax2.set_xlim(0, float(u.t(_window(material)[0])))
    ax2.set_xlabel(u.tlabel)
    ax2.set_ylabel(f"front (solid) and rear (dashed) ({u.lunit})")
    ax2.set_title(f"{scene.name}: Lagrangian, {fine} cells, by mu")
    ax2.legend(fontsize=8, loc="lower right")
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    if notes:
        # the runs without a runout, as a caption under the panels
        fig.subplots_adjust(bottom=0.12 + 0.035 * len(notes))
        fig.text(0.01, 0.01, "\n".join(notes), fontsize=8, va="bottom", ha="left")
    _save(fig, out, "viscosity.png", files)


def mass_audit(rep, material, out: Path, files: list) -> None:
    """The fipy audit: L1 distance between fipy's advected h and each solver's own h against time."""
    plt = _plt()
    scene = material["scene"]
    u = _Units(scene)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    any_ = False
    for s in ("lagrangian", "eulerian"):
        for j, a in enumerate(rep["mass_audit"][s]):
            if "l1" not in a:
                continue
            any_ = True
            ax.semilogy(u.t(np.array(a["t"])), np.maximum(np.array(a["l1"]), 1e-16), color=COLORS[s],
                        ls=["--", "-", ":"][j % 3] if len(rep["mass_audit"][s]) > 1 else "-",
                        label=f"{NAMES[s]}, {a['cells']} cells; audit grid {a.get('cells_per_length', 0):g}/L")
    if not any_:
        plt.close(fig)
        return
    ax.set_xlabel(u.tlabel)
    ax.set_ylabel(r"$\int |h_{fipy} - h_{solver}|\,d\xi$ / volume")
    ax.set_title(f"{scene.name}: fipy mass audit of the Lagrangian and Eulerian runs\n"
                 "(h advected by van Leer with each solver's velocity, against the solver's own h)", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    _save(fig, out, "mass_audit.png", files)


def draw_all(rep: dict, material: dict, out) -> list[str]:
    """Draw every figure into directory ``out``; returns the file names written."""
    out = Path(out)
    files: list[str] = []
    for fn in (trajectories, profiles_on_bed, kymograph, deposit, convergence, work_precision, viscosity,
               mass_audit):
        fn(rep, material, out, files)
    return files
