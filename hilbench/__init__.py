"""hilbench: HIL bench runtime and virtual prototype for metro EP brakes."""

__version__ = "0.1.0"
__all__ = ["__version__"]
