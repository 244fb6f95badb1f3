"""gustenv: a very flexible aircraft in low-altitude atmospheric turbulence.

Subpackages
-----------
wind       turbulence sources (von Kármán, Kaimal–IEC, discrete gusts, 3D/4D fields)
structure  geometrically-exact beam
aero       unsteady vortex lattice
errors     the project's exceptions
"""

__version__ = "0.1.0"      # before the imports: cache keys read it (gustenv.diskcache)

from gustenv import errors  # noqa: E402
from gustenv import envs  # noqa: E402,F401  registers gustenv/HALE-v0

__all__ = ["errors", "__version__"]
