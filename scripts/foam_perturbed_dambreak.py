"""OpenFOAM's own laminar damBreak tutorial on a slightly non-orthogonal mesh.

Copies the v1912 tutorial (Debian's openfoam-examples), runs blockMesh, moves every
interior point IN THE PLANE by a random amount of up to `--move` of a cell in x and y
(the same move for both copies of a point in z, so the front/back empty patches stay
exactly planar; boundary points only along their boundary), then setFields and the
solver up to `--end` seconds. Prints checkMesh's non-orthogonality and how the run
ended. Measured 2026-12-15 (interFoam v1912, Debian 12, 2 shared cores): unmoved, the
tutorial runs its 0.05 s (1.7 s wall); moved by up to 1 % of the smallest cell
(non-orthogonality max 1.2, mean 0.24 degrees) it blows up at t = 0.008 s (floating
point exception in the p_rgh solve). By hand, with moves up to 1 % of the larger cell
(max 2.3 degrees): blown up at 0.0053 s, the same without surface tension and with
cAlpha 0, at 0.0165 s without gravity, at 0.046 s with air as dense as water (surface
tension alone), and interIsoFoam's own damBreak at 0.003 s; icoFoam's cavity with its
points moved by 5 % (non-orthogonality max 6.8 degrees) runs. That is: the installed
VOF solvers fail on non-orthogonal cells under a free surface, independently of
spillbench's set-up (docs/openfoam.md).

`--shear S` instead moves every point by x += S y (a uniform shear, every cell the same
parallelogram, non-orthogonality atan(S) everywhere). Measured 2026-12-24 (same build):
S = 0.05 (2.86 degrees) blows the tutorial up at t = 0.0032 s (max Co 0.11, 2.5, 1.6e7 in
its first three steps); by hand on the same sheared mesh, with the box closed (the
atmosphere a wall): water alone stays at rest (max Co 3e-17 after 26 steps), water under
air with a flat interface on a mesh line blows up in 4 steps (max Co 0.03, 1.2, 547;
after one step of 1 ms the first air row moves up at 15 m/s in every other cell, a
checkerboard), the same orthogonal stays at rest (max Co 3e-6), and so does neither
uncorrected schemes, CrankNicolson, outer correctors with the momentum predictor, nor
a 10 times smaller time step: the two-phase pressure-velocity coupling of this build is
unstable on any non-orthogonal cell at the interface.

    python scripts/foam_perturbed_dambreak.py --out /tmp/db --move 0.01
    python scripts/foam_perturbed_dambreak.py --out /tmp/db --move 0 --shear 0.05
"""
from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from foam_cases.env import foam_env  # noqa: E402
from foam_cases.foamio import read_foam_file  # noqa: E402

TUTORIAL = Path("/usr/share/doc/openfoam-examples/examples/multiphase/interFoam/laminar/"
                "damBreak/damBreak")


def read_points(case: Path) -> tuple[Path, np.ndarray]:
    """The polyMesh/points file of `case` and its points as an (n, 3) array."""
    path = case / "constant" / "polyMesh" / "points"
    return path, np.asarray(read_foam_file(path)[None], float).reshape(-1, 3)


def write_points(path: Path, pts: np.ndarray) -> None:
    """Replace the point list of an ASCII polyMesh/points file, keeping its header."""
    text = path.read_text()
    start = re.search(r"\n(\d+)\n\(", text)
    body = "\n".join(f"({x:.12g} {y:.12g} {z:.12g})" for x, y, z in pts)
    path.write_text(text[:start.start()] + f"\n{len(pts)}\n(\n{body}\n)\n")


def move_points(case: Path, fraction: float, seed: int = 1) -> None:
    """Move the interior points in x and y by up to `fraction` of the x cell size."""
    path, pts = read_points(case)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    dx = float(np.min(np.diff(np.unique(np.round(pts[:, 0], 9)))))
    rng = np.random.default_rng(seed)
    moves: dict[tuple[float, float], np.ndarray] = {}
    out = pts.copy()
    for p in out:
        key = (round(p[0], 9), round(p[1], 9))
        d = moves.setdefault(key, rng.uniform(-1.0, 1.0, 2) * fraction * dx)
        for axis in (0, 1):  # no move normal to the outer boundary
            if not (abs(p[axis] - lo[axis]) < 1e-9 or abs(p[axis] - hi[axis]) < 1e-9):
                p[axis] += d[axis]
    write_points(path, out)


def shear_points(case: Path, shear: float) -> None:
    """Move every point by x += shear * y (a uniform shear of the whole mesh)."""
    path, pts = read_points(case)
    pts[:, 0] += shear * pts[:, 1]
    write_points(path, pts)


def run(case: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(args, cwd=case, env=foam_env(), capture_output=True, text=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True, help="case folder (replaced)")
    ap.add_argument("--move", type=float, default=0.01, help="largest move / cell size")
    ap.add_argument("--shear", type=float, default=0.0, help="x += shear * y for every point")
    ap.add_argument("--end", type=float, default=0.05, help="end time [s]")
    a = ap.parse_args()
    if not TUTORIAL.is_dir():
        print(f"no tutorial at {TUTORIAL} (Debian package openfoam-examples)", file=sys.stderr)
        return 2
    shutil.rmtree(a.out, ignore_errors=True)
    shutil.copytree(TUTORIAL, a.out)
    run(a.out, "blockMesh")
    if a.move > 0:
        move_points(a.out, a.move)
    if a.shear:
        shear_points(a.out, a.shear)
    shutil.copy(a.out / "0" / "alpha.water.orig", a.out / "0" / "alpha.water")
    run(a.out, "setFields")
    run(a.out, "foamDictionary", "-entry", "endTime", "-set", str(a.end), "system/controlDict")
    mesh = run(a.out, "checkMesh").stdout
    print(next((ln.strip() for ln in mesh.splitlines() if "non-orthogonality Max" in ln), "?"))
    solver = run(a.out, "interFoam")
    (a.out / "log.interFoam").write_text(solver.stdout + solver.stderr)
    times = re.findall(r"^Time = (\S+)", solver.stdout, re.M)
    print(f"interFoam exit {solver.returncode}, last time {times[-1] if times else 'none'} "
          f"of {a.end} s")
    return 0 if solver.returncode == 0 else 3


if __name__ == "__main__":
    raise SystemExit(main())
