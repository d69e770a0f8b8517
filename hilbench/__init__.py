"""hilbench: HIL bench runtime and virtual prototype for metro EP brakes.

Importing the package configures nothing (no environment change, no numba import); the
numba JIT cache is set up by :mod:`hilbench.jit` when the first kernel module is imported.
"""

from __future__ import annotations

__version__ = "0.1.0"
__all__ = ["__version__"]
