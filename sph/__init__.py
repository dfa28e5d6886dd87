"""sph: the numba weakly-compressible SPH solver (see README and DESIGN notes).

Threads wait passively (OMP_WAIT_POLICY=PASSIVE, unless the user set it): with the
default busy-wait, two runs sharing a 2-core machine (make -j2, or any other load)
slowed each other down about 45 times (a 0.5 s dam break: 11 s alone, 498 s beside a
second run); passive waiting costs about 9 % alone and keeps two runs at the speed of
one run each on a shared core (measured in this repository, numba's omp layer).
"""
import os

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
