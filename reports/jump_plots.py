"""Figures of the hydraulic-jump scene (issue 4 and 5), one line per run: the flow rate
through the two sections, the jump-toe position, the free-surface fluctuation profile
eta'/d1, the free-surface spectrum and the decay of the wall jet's maximum velocity,
against the references.

Every curve comes from the run's ``probes.csv`` through the scene's own code
(`HydraulicJump.toe_track` for the toe, `HydraulicJump.fluctuations` for eta' and the
station of its peak, `benchmarks.metrics.amplitude_spectrum` for the spectrum,
`benchmarks.scenes.hydraulic_jump.velocity_stations` for Vmax), with the
toe, roller length, d1 and Fr1 the run's summary reports: the figures show what the
metrics judged. Style as `reports.plots`: colour = resolution, line = solver.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from benchmarks.analytic import CHANSON_VMAX_DECAY, chanson_vmax_decay
from benchmarks.metrics import amplitude_spectrum
from benchmarks.scenes import SCENES, Series
from benchmarks.scenes.hydraulic_jump import TOE_TOLERANCE, VMAX_FIT, velocity_stations
from reports.collect import Case, Run
from reports.plots import _save, load_series, style  # (sets matplotlib's Agg backend)

import matplotlib.pyplot as plt  # noqa: E402  isort: skip

SCENE = "hydraulic-jump"
MARKER = {"sph": "o", "openfoam": "s"}


def _value(run: Run, name: str) -> float:
    m = (run.summary.get("metrics") or {}).get(name) or {}
    v = m.get("value")
    return float("nan") if v is None else float(v)


def _loaded(case: Case) -> list[tuple[Run, np.ndarray, dict, dict]]:
    """(run, t, columns, derived geometry parameters) of every run with a series; the
    run's probes are in ``derived["probes"]`` of this copy (the geometry is built once)."""
    scene = SCENES.get(SCENE)
    out = []
    for run in case.runs:
        s = load_series(run)
        if s is None or not run.params:
            continue
        _, t, cols = s
        try:
            geometry = scene.build_geometry(run.params, None)
        except Exception:  # noqa: BLE001 - a run whose parameters no longer build: no figure
            continue
        out.append((run, t, cols, {**geometry.parameters["derived"], "probes": geometry.probes}))
    return out


def _finish(case: Case, fig, ax, xlabel: str, ylabel: str, title: str, files_dir: Path, name: str,
            caption: str, legend_size: int = 7) -> tuple[str, str]:
    """Labels, grid, legend and title of a one-axes figure, saved as CASE-jump-NAME.png."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=legend_size)
    ax.set_title(f"{case.title}: {title}", fontsize=10)
    return _save(fig, files_dir, f"{case.key}-jump-{name}.png"), caption


def flow_plot(case: Case, loaded, files_dir: Path):
    runs = [(r, t, c, d) for r, t, c, d in loaded if "Q_up" in c and "Q_down" in c]
    if not runs:
        return None
    fig, axes = plt.subplots(2, 1, figsize=(7, 5.2), sharex=True)
    for ax, name in zip(axes, ("Q_up", "Q_down")):
        for run, t, cols, _ in runs:
            ax.plot(t, cols[name], **style(run))
        ax.axhline(runs[0][3]["q"], color="k", linestyle="--", lw=1.0, label=f"q = {runs[0][3]['q']:.4g} m2/s")
        ax.set_ylabel(f"{name} [m2/s]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"{case.title}: flow rate per unit width through the sections", fontsize=10)
    fig.tight_layout()
    return (_save(fig, files_dir, f"{case.key}-jump-flow.png"),
            "Q_up near the inlet (0.1 of the toe distance), Q_down before the outlet; dashed: the "
            "prescribed q = Q / B. The metrics are the time means over each run's last `window` seconds.")


def toe_plot(case: Case, loaded, files_dir: Path):
    scene = SCENES[SCENE]
    fig, ax = plt.subplots(figsize=(7, 4))
    drawn = 0
    for run, t, cols, _ in loaded:
        try:
            _, _, toe = scene.toe_track(run.params, Series(t, cols))
        except KeyError:  # no toe profile
            continue
        ax.plot(t, toe, **style(run))
        drawn += 1
    if not drawn:
        plt.close(fig)
        return None
    xt = loaded[0][3]["toe_x"]
    ax.axhspan((1 - TOE_TOLERANCE) * xt, (1 + TOE_TOLERANCE) * xt, color="k", alpha=0.08,
               label=f"+-{TOE_TOLERANCE:.0%}")
    ax.axhline(xt, color="k", linestyle=":", label=f"toe in the flume, {xt:g} m")
    return _finish(case, fig, ax, "t [s]", "jump toe x [m]", "jump-toe position", files_dir, "toe",
                   "Toe: the first station of the depth profile above (d1 + d2) / 2. toe_mean is judged "
                   "within the band over the last `window` seconds.", legend_size=8)


def _fluctuations(loaded):
    """(run, JumpFluctuations) of every run whose summary has the toe, roller and Fr1."""
    scene = SCENES[SCENE]
    out = []
    for run, t, cols, _ in loaded:
        series = Series(t, cols)
        try:
            x, profile, _ = scene.toe_track(run.params, series)
        except KeyError:
            continue
        toe, d1, fr1 = _value(run, "toe_mean"), _value(run, "d1_at_toe"), _value(run, "fr1")
        if not (np.isfinite(toe) and np.isfinite(d1) and d1 > 0):
            continue
        out.append((run, scene.fluctuations(run.params, t, x, profile, toe, _value(run, "roller_length"),
                                            d1, fr1)))
    return out


def fluctuation_plot(case: Case, flucts, files_dir: Path):
    if not flucts:
        return None
    fig, ax = plt.subplots(figsize=(7, 4))
    for run, fl in flucts:
        ax.plot(fl.x, fl.eta / fl.d1, **style(run))
        if fl.station is not None:
            ax.plot([fl.x[fl.station]], [fl.eta_max_ref], linestyle="none", marker=MARKER.get(run.solver, "^"),
                    mfc="none", mec=style(run)["color"], mew=1.5, ms=8,
                    label=f"Murzyn & Chanson (2009) at Fr1 = {_value(run, 'fr1'):.3g} ({run.label})")
    return _finish(
        case, fig, ax, "x [m]", "eta' / d1", "free-surface fluctuation (standard deviation of the depth)",
        files_dir, "fluctuation",
        "eta': standard deviation of each station's clear-water depth over the run's last `window` "
        "seconds, over the run's own d1 at the toe. Open markers: (eta'/d1)max = 0.116 (Fr1 - 1)^1.235 "
        "at the run's Fr1, placed at the station of its largest eta' in the roller (eta_max). A toe "
        "that moves during the window adds its travel to eta'.")


def spectrum_plot(case: Case, flucts, files_dir: Path):
    spectra = []
    for run, fl in flucts:
        if fl.signal is None:
            continue
        try:
            f, amp = amplitude_spectrum(fl.t, fl.signal)
        except ValueError:
            continue
        spectra.append((run, fl, f, amp))
    if not spectra:
        return None
    fig, ax = plt.subplots(figsize=(7, 4))
    for run, fl, f, amp in spectra:
        kw = style(run)
        ax.plot(f[1:], amp[1:] / fl.d1, **kw | {"label": f"{run.label} at x = {fl.x[fl.station]:.3g} m"})
        if np.isfinite(fl.frequency_ref):
            ax.axvline(fl.frequency_ref, color=kw["color"], linestyle=":", lw=1.2)
            ax.plot([fl.frequency_ref], [float(np.max(amp[1:])) / fl.d1], linestyle="none",
                    marker=MARKER.get(run.solver, "^"), mfc="none", mec=kw["color"], mew=1.5, ms=8,
                    label=f"Chachereau & Chanson F = {fl.frequency_ref:.3g} Hz ({run.label})")
    return _finish(
        case, fig, ax, "f [Hz]", "amplitude / d1", "free-surface spectrum at the station of largest eta'",
        files_dir, "spectrum",
        "One-sided amplitude spectrum (least-squares line removed, Hann window) of the depth over the "
        "last `window` seconds at the station of eta_max; resolution 1 / window. Dotted: F = St_fs v1 / d1 "
        "with St_fs = 0.143 exp(-0.27 Fr1) at the run's Fr1 and v1 = q / d1. st_fs is the peak's F d1 / v1.")


def vmax_plot(case: Case, loaded, files_dir: Path):
    fig, ax = plt.subplots(figsize=(7, 4))
    xi_max = 0.0
    for run, t, cols, derived in loaded:
        toe, d1, q = _value(run, "toe_mean"), _value(run, "d1_at_toe"), _value(run, "Q_up")
        if not (np.isfinite(toe) and d1 > 0 and q > 0):
            continue
        x, ratio = velocity_stations(Series(t, cols), derived["probes"], toe, q / d1,
                                     t[-1] - run.params["window"])
        if not x.size:
            continue
        ax.plot(x / d1, ratio, **style(run) | {"marker": MARKER.get(run.solver, "^")})
        xi_max = max(xi_max, float(np.max(x / d1)))
    if xi_max <= 0.0:
        plt.close(fig)
        return None
    xi = np.linspace(0.0, xi_max, 100)
    ax.plot(xi, chanson_vmax_decay(xi, 0.0, 1.0), color="k", linestyle="--", lw=1.0,
            label=f"Chanson (2010): exp(-{CHANSON_VMAX_DECAY:g} (x - x1) / d1)")
    ax.axvspan(0.0, VMAX_FIT, color="k", alpha=0.05, label=f"fit range of vmax_decay (<= {VMAX_FIT:g} d1)")
    return _finish(
        case, fig, ax, "(x - x1) / d1", "Vmax / v1", "maximum velocity of the wall jet", files_dir, "vmax",
        "Vmax: the largest time-mean water velocity <a u> / <a> over each velocity station's profile "
        "(points below the mean surface, <a> >= 1/2) over the last `window` seconds; x1 the run's mean "
        "toe, d1 its depth at the toe, v1 = Q_up / d1. vmax_decay is the constant k of exp(-k (x - x1) / d1) "
        "fitted in the shaded range.")


def jump_plots(case: Case, files_dir: Path) -> list[tuple[str | None, str]]:
    """[(image, caption)] of the jump's figures; [] for another scene or without runs."""
    if case.scene != SCENE or not case.runs or SCENE not in SCENES:
        return []
    loaded = _loaded(case)
    if not loaded:
        return []
    flucts = _fluctuations(loaded)
    out = [flow_plot(case, loaded, files_dir), toe_plot(case, loaded, files_dir),
           fluctuation_plot(case, flucts, files_dir), spectrum_plot(case, flucts, files_dir),
           vmax_plot(case, loaded, files_dir)]
    return [r for r in out if r is not None]
