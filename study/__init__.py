"""study: multi-objective design of the double five-bar planting mechanism of a rapeseed
pot-seedling transplanter (Liao et al. 2015, Trans. CSAM 46(11):49-56)."""

import os

# Intel's SVML off before numba is imported (numba reads it once, at its import): where SVML is
# installed (``intel-cmplr-lib-rt``) and llvmlite supports it, numba vectorises the loops' sin,
# cos, atan2 ... through SVML, whose results differ in the last bits from the C library's and with
# the vector width numba generates for the CPU (``NUMBA_CPU_NAME``). The compiled kernels' results
# must not (docs/decisions.md, "Reproducibility"); a user's own setting wins.
os.environ.setdefault("NUMBA_DISABLE_INTEL_SVML", "1")

__version__ = "0.1.0"
