"""Shared fixtures."""
from __future__ import annotations

import pytest

from foam_cases import env

OPENFOAM_PROGRAMS = ("interFoam", "gmshToFoam", "topoSet", "setFields", "postProcess", "decomposePar", "mpirun")


@pytest.fixture(scope="session")
def openfoam():
    """OpenFOAM must be there: a missing install FAILS the test (CI installs it)."""
    missing = [p for p in OPENFOAM_PROGRAMS if env.which(p) is None]
    if missing:
        pytest.fail(f"OpenFOAM is not installed (missing {', '.join(missing)}): "
                    f"{env.INSTALL_HINT}", pytrace=False)
    return True
