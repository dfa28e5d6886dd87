"""sph: the numba weakly-compressible SPH solver (see README and DESIGN notes).

Threads wait passively (OMP_WAIT_POLICY=PASSIVE, unless the user set it): with the
default busy-wait, two runs sharing a 2-core machine (make -j2, or any other load)
slowed each other down about 45 times (a 0.5 s dam break: 11 s alone, 498 s beside a
second run); passive waiting costs about 9 % alone and keeps two runs at the speed of
one run each on a shared core (measured in this repository, numba's omp layer). Any spin
is as bad: with GOMP_SPINCOUNT 2e4-1e7 two concurrent 2-thread ci jumps took 130-150 s
each against 42 s passive (2026-12-15). What passive waiting costs instead -- waking the
worker, 70-80 us per threaded loop on this VM -- the step avoids: only the neighbour
loops are threaded (`sph.config.LIGHT_PARALLEL`), and they hand out chunks of iterations
(`sph.step.dynamic_chunks`) so the main thread works while the worker wakes.
On a machine to oneself, OMP_WAIT_POLICY=ACTIVE (workers spin) is faster, and then the
light passes are threaded too.
"""
import os

os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
