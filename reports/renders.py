"""Free-surface snapshots of both solvers at the same times.

SPH: the frames ``vtk/particles_NNNNN.vtp`` listed in ``vtk/particles.pvd`` (fluid
particles, kind 0, coloured by speed; walls grey). OpenFOAM: the case's time folders,
read with VTK's OpenFOAM reader (``case/system/controlDict``), the cells with
alpha.water >= 0.5 coloured by speed. The times are those of the SPH frames (every
tenth output time; OpenFOAM writes every output time), and each panel names the time
it shows. One colour scale for every panel of a figure.

Rendered with pyvista off-screen. Whether off-screen rendering works here (EGL, OSMesa
or an X display) is probed once in a child process, because a missing GL library can
abort the process rather than raise; without it the snapshots are drawn with matplotlib
(particles as dots, OpenFOAM's alpha = 0.5 contour over its cell centres) and the
report says so.
"""
from __future__ import annotations

import functools
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from reports.collect import SOLVER_LABEL, Case, Run

PROBE = ("import pyvista as pv; p = pv.Plotter(off_screen=True, window_size=(64, 64)); "
         "p.add_mesh(pv.Sphere()); p.screenshot(None, return_img=True); "
         "print('ok', pv.__version__, p.render_window.GetClassName())")


@functools.lru_cache(maxsize=1)
def offscreen_ok() -> tuple[bool, str]:
    """(works, what) for pyvista off-screen rendering, probed in a child process: VTK's
    default window when there is a display, else EGL, then OSMesa
    (``VTK_DEFAULT_OPENGL_WINDOW``); the first that renders is used from then on."""
    choices = [None] if os.environ.get("DISPLAY") else []
    choices += ["vtkEGLRenderWindow", "vtkOSOpenGLRenderWindow"]
    if os.environ.get("VTK_DEFAULT_OPENGL_WINDOW"):
        choices = [os.environ["VTK_DEFAULT_OPENGL_WINDOW"]]
    why = "no backend tried"
    for window in choices:
        env = dict(os.environ)
        if window:
            env["VTK_DEFAULT_OPENGL_WINDOW"] = window
        try:
            res = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True,
                                 timeout=120, env=env)
        except (OSError, subprocess.TimeoutExpired) as err:
            why = f"probe failed: {err}"
            continue
        if res.returncode == 0 and res.stdout.startswith("ok"):
            if window:
                os.environ["VTK_DEFAULT_OPENGL_WINDOW"] = window
            words = res.stdout.split()
            return True, f"pyvista {words[1]} off-screen ({' '.join(words[2:])})"
        tail = (res.stderr or res.stdout).strip().splitlines()[-1:] or [f"exit {res.returncode}"]
        why = f"{window or 'default window'}: {tail[0][:160]}"
    return False, f"pyvista off-screen rendering unavailable ({why})"


def sph_frames(run: Run) -> list[tuple[float, Path]]:
    pvd = run.folder / "vtk" / "particles.pvd"
    try:
        root = ET.parse(pvd).getroot()
    except (OSError, ET.ParseError):
        return []
    out = []
    for ds in root.iter("DataSet"):
        f = pvd.parent / ds.get("file", "")
        if f.is_file():
            out.append((float(ds.get("timestep", "nan")), f))
    return sorted(out)


def foam_reader(run: Run):
    control = run.folder / "case" / "system" / "controlDict"
    if not control.is_file():
        return None
    import pyvista as pv  # noqa: PLC0415

    try:
        return pv.OpenFOAMReader(str(control))
    except Exception:  # noqa: BLE001
        return None


def foam_times(run: Run) -> list[float]:
    r = foam_reader(run)
    return list(r.time_values) if r is not None else []


def pick_times(case_runs: list[Run], n: int = 4) -> list[float]:
    """Up to n times spread over the run, from the SPH frames (else OpenFOAM's times)."""
    times = next((np.array([t for t, _ in sph_frames(r)]) for r in case_runs if r.solver == "sph"
                  and sph_frames(r)), None)
    if times is None:
        times = next((np.array(foam_times(r)) for r in case_runs if r.solver == "openfoam" and foam_times(r)), None)
    if times is None or times.size == 0:
        return []
    idx = np.unique(np.round(np.linspace(0, times.size - 1, min(n, times.size))).astype(int))
    return [float(times[i]) for i in idx]


def _sph_at(run: Run, t: float):
    import pyvista as pv  # noqa: PLC0415

    frames = sph_frames(run)
    tk, path = min(frames, key=lambda f: abs(f[0] - t))
    mesh = pv.read(str(path))
    kind = np.asarray(mesh.point_data["kind"])
    speed = np.linalg.norm(np.asarray(mesh.point_data["velocity"]), axis=1)
    pts = np.asarray(mesh.points)
    return tk, pts[kind == 0], speed[kind == 0], pts[kind != 0]


def _foam_at(run: Run, t: float):
    r = foam_reader(run)
    times = list(r.time_values)
    tk = min(times, key=lambda x: abs(x - t))
    r.set_active_time_value(tk)
    r.cell_to_point_creation = False
    mesh = r.read()["internalMesh"]
    mesh.cell_data["speed"] = np.linalg.norm(np.asarray(mesh.cell_data["U"]), axis=1)
    return tk, mesh


def choose_runs(case: Case) -> list[Run]:
    """The runs shown: both solvers at the finest resolution they share, else each
    solver's finest run."""
    res_order = case.resolutions()
    has = {(r.solver, r.resolution): r for r in case.runs if _renderable(r)}
    for res in reversed(res_order):
        if ("sph", res) in has and ("openfoam", res) in has:
            return [has[("sph", res)], has[("openfoam", res)]]
    out = []
    for solver in ("sph", "openfoam"):
        mine = [r for (s, _), r in has.items() if s == solver]
        if mine:
            out.append(max(mine, key=lambda r: res_order.index(r.resolution)))
    return out


def _renderable(run: Run) -> bool:
    if run.solver == "sph":
        return bool(sph_frames(run))
    return (run.folder / "case" / "system" / "controlDict").is_file()


def snapshot(case: Case, files_dir: Path):
    """(file name, caption) of the snapshot grid (rows: runs, columns: times), or None."""
    runs = choose_runs(case)
    times = pick_times(runs)
    if not runs or not times:
        return None
    files_dir.mkdir(parents=True, exist_ok=True)
    name = f"{case.key}-snapshots.png"
    ok, what = offscreen_ok()
    data = []
    for run in runs:
        row = []
        for t in times:
            row.append(_sph_at(run, t) if run.solver == "sph" else _foam_at(run, t))
        data.append((run, row))
    vmax = _speed_max(data)
    if ok:
        try:
            _pyvista_grid(data, files_dir / name, vmax)
            how = what
        except Exception as err:  # noqa: BLE001 - fall back, and say so
            _matplotlib_grid(data, files_dir / name, vmax)
            how = f"matplotlib fallback: pyvista rendering failed ({err})"
    else:
        _matplotlib_grid(data, files_dir / name, vmax)
        how = f"matplotlib fallback: {what}"
    labels = ", ".join(f"{SOLVER_LABEL.get(r.solver, r.solver)} {r.resolution}" for r in runs)
    caption = (f"Free surface of {labels} at t = {', '.join(f'{t:.3g}' for t in times)} s "
               f"(each panel names the output time it shows); colour: speed [m/s], 0 to {vmax:.3g}. "
               f"SPH: fluid particles; OpenFOAM: cells with alpha.water >= 0.5. Rendered with {how}.")
    return name, caption


def _speed_max(data) -> float:
    vmax = 0.0
    for run, row in data:
        for item in row:
            if run.solver == "sph":
                vmax = max(vmax, float(np.max(item[2], initial=0.0)))
            else:
                mesh = item[1]
                wet = np.asarray(mesh.cell_data["alpha.water"]) >= 0.5
                vmax = max(vmax, float(np.max(np.asarray(mesh.cell_data["speed"])[wet], initial=0.0)))
    return vmax or 1.0


def _bounds(data) -> tuple[float, float, float, float]:
    """(xmin, xmax, zmin, zmax) over every panel: walls, particles and meshes."""
    xs, zs = [], []
    for run, row in data:
        for item in row:
            if run.solver == "sph":
                pts = np.vstack([a for a in (item[1], item[3]) if len(a)])
                xs += [pts[:, 0].min(), pts[:, 0].max()]
                zs += [pts[:, 2].min(), pts[:, 2].max()]
            else:
                b = item[1].bounds
                xs += [b[0], b[1]]
                zs += [b[4], b[5]]
    return min(xs), max(xs), min(zs), max(zs)


def _half_height(bounds, aspect: float) -> float:
    """Parallel scale (half the visible height) that fits the bounds with a margin."""
    dx, dz = bounds[1] - bounds[0], bounds[3] - bounds[2]
    return 0.55 * max(dz, dx / aspect)


def _pyvista_grid(data, path: Path, vmax: float) -> None:
    import pyvista as pv  # noqa: PLC0415

    nrow, ncol = len(data), len(data[0][1])
    bounds = _bounds(data)
    p = pv.Plotter(off_screen=True, shape=(nrow, ncol), window_size=(360 * ncol, 240 * nrow), border=False)
    p.set_background("white")
    bar = dict(title="speed [m/s]", color="black", n_labels=3, fmt="%.2g")
    for i, (run, row) in enumerate(data):
        for j, item in enumerate(row):
            p.subplot(i, j)
            if run.solver == "sph":
                tk, fluid, speed, walls = item
                cloud = pv.PolyData(fluid)
                cloud["speed"] = speed
                p.add_mesh(cloud, scalars="speed", clim=(0, vmax), cmap="viridis", point_size=3,
                           render_points_as_spheres=False, show_scalar_bar=(i == 0 and j == ncol - 1),
                           scalar_bar_args=bar)
                if len(walls):
                    p.add_mesh(pv.PolyData(walls), color="grey", point_size=2)
            else:
                tk, mesh = item
                p.add_mesh(mesh.outline(), color="grey")
                water = mesh.threshold(0.5, scalars="alpha.water")
                if water.n_cells:
                    p.add_mesh(water, scalars="speed", clim=(0, vmax), cmap="viridis",
                               show_scalar_bar=False, preference="cell")
            p.add_text(f"{SOLVER_LABEL.get(run.solver, run.solver)} t = {tk:.3g} s", font_size=9, color="black")
            p.view_xz()
            p.enable_parallel_projection()
            p.reset_camera()
            p.camera.parallel_scale = _half_height(bounds, 360 / 240)
    p.screenshot(str(path))
    p.close()


def _matplotlib_grid(data, path: Path, vmax: float) -> None:
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    nrow, ncol = len(data), len(data[0][1])
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.6 * ncol, 2.4 * nrow), squeeze=False)
    for i, (run, row) in enumerate(data):
        for j, item in enumerate(row):
            ax = axes[i, j]
            if run.solver == "sph":
                tk, fluid, speed, walls = item
                ax.scatter(fluid[:, 0], fluid[:, -1], c=speed, s=1, vmin=0, vmax=vmax, cmap="viridis")
                if len(walls):
                    ax.scatter(walls[:, 0], walls[:, -1], c="grey", s=0.5)
            else:
                tk, mesh = item
                c = np.asarray(mesh.cell_centers().points)
                alpha = np.asarray(mesh.cell_data["alpha.water"])
                wet = alpha >= 0.5
                ax.scatter(c[wet, 0], c[wet, 2], c=np.asarray(mesh.cell_data["speed"])[wet], s=1,
                           vmin=0, vmax=vmax, cmap="viridis", marker="s")
                try:
                    ax.tricontour(c[:, 0], c[:, 2], alpha, levels=[0.5], colors="k", linewidths=0.6)
                except ValueError:
                    pass
            ax.set_title(f"{SOLVER_LABEL.get(run.solver, run.solver)} t = {tk:.3g} s", fontsize=8)
            ax.set_aspect("equal")
            ax.tick_params(labelsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
