"""Where OpenFOAM is and how its programs are started (Debian's ``openfoam`` v1912).

Debian installs the binaries (interFoam, gmshToFoam, setFields, decomposePar, ...) in
/usr/bin and the etc files in /usr/share/openfoam; the packaged bashrc is noisy and is
not needed: ``WM_PROJECT_DIR=/usr/share/openfoam`` in the environment is enough for the
utilities to find their etc files (DESIGN.md). `foam_env` builds that environment,
`require` finds a program or raises `OpenFOAMMissing` with the install hint, and
`mpirun_command` builds the Open MPI prefix (``--allow-run-as-root`` when root,
``--oversubscribe`` because the CI machine has fewer cores than a case may ask for).
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path

DEFAULT_PROJECT_DIR = Path("/usr/share/openfoam")
INSTALL_HINT = ("install OpenFOAM v1912 with `bash scripts/install_openfoam.sh` "
                "(`make setup` runs it; needs root and apt)")


class OpenFOAMMissing(RuntimeError):
    """An OpenFOAM program (or mpirun) is not on PATH."""


def foam_env(base: dict[str, str] | None = None) -> dict[str, str]:
    """The environment for OpenFOAM programs: `base` (default os.environ) plus
    WM_PROJECT_DIR (when unset and /usr/share/openfoam exists) and a C locale for
    numbers; nothing else of the packaged bashrc is needed."""
    env = dict(os.environ if base is None else base)
    if "WM_PROJECT_DIR" not in env and DEFAULT_PROJECT_DIR.is_dir():
        env["WM_PROJECT_DIR"] = str(DEFAULT_PROJECT_DIR)
    env.setdefault("LC_ALL", "C")
    return env


def which(program: str, env: dict[str, str] | None = None) -> str | None:
    """Full path of `program` on the PATH of `env` (default `foam_env()`), or None."""
    env = foam_env() if env is None else env
    return shutil.which(program, path=env.get("PATH"))


def require(program: str, env: dict[str, str] | None = None) -> str:
    """Full path of `program`; OpenFOAMMissing with the install hint if absent."""
    path = which(program, env)
    if path is None:
        raise OpenFOAMMissing(f"{program} not found on PATH: {INSTALL_HINT}")
    return path


def is_root() -> bool:
    return hasattr(os, "geteuid") and os.geteuid() == 0


def mpirun_command(n_procs: int, env: dict[str, str] | None = None) -> list[str]:
    """``mpirun [--allow-run-as-root] --oversubscribe -np N`` (Open MPI 4)."""
    cmd = [require("mpirun", env)]
    if is_root():
        cmd.append("--allow-run-as-root")
    return cmd + ["--oversubscribe", "-np", str(int(n_procs))]


def openfoam_version(env: dict[str, str] | None = None) -> str:
    """``v1912`` style version read from $WM_PROJECT_DIR/etc/bashrc ('' if unknown)."""
    env = foam_env() if env is None else env
    bashrc = Path(env.get("WM_PROJECT_DIR", DEFAULT_PROJECT_DIR)) / "etc" / "bashrc"
    try:
        for line in bashrc.read_text(errors="replace").splitlines():
            if line.startswith("export WM_PROJECT_VERSION="):
                return line.split("=", 1)[1].strip()
    except OSError:
        pass
    return ""


def programs_needed(n_procs: int = 1) -> list[str]:
    """The OpenFOAM programs `foam_cases.run_case` starts (topoSet for a scene with a
    lifting gate, mpirun and decomposePar only for a parallel run)."""
    progs = ["gmshToFoam", "topoSet", "setFields", "postProcess", "interFoam"]
    return progs + (["decomposePar", "mpirun"] if n_procs > 1 else [])


def missing_programs(n_procs: int = 1, env: dict[str, str] | None = None) -> list[str]:
    """Those of `programs_needed` that are not on the PATH of `env` (default `foam_env()`)."""
    env = foam_env() if env is None else env
    return [p for p in programs_needed(n_procs) if which(p, env) is None]
