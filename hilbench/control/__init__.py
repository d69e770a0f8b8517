"""Brake-control logic (BCU), pure: no clock, I/O, logging or CAN types.

Kernels (numba, flat float64 vectors; index constants in :mod:`hilbench.control.layout`):
``bcu_init``, ``bcu_demand``, ``blend_init``/``blend``, ``bcu_control``, ``control_cycle``; parameters
``ControlParams`` (config section ``control``; its ``bcu_sheet`` → ``BrakeChain``) → ``pack_control``.
"""

from hilbench.control.bcu import bcu_control, bcu_demand, bcu_init
from hilbench.control.blending import blend, blend_init
from hilbench.control.brake_chain import BogieRigging, BrakeChain, CarLoad
from hilbench.control.cycle import control_cycle
from hilbench.control.pack import pack_control, service_step_decel
from hilbench.control.params import ControlParams
from hilbench.control.sheet import BcuSheetParams
from hilbench.control.wrapper import Bcu

__all__ = [
    "Bcu",
    "BcuSheetParams",
    "BogieRigging",
    "BrakeChain",
    "CarLoad",
    "ControlParams",
    "bcu_control",
    "bcu_demand",
    "bcu_init",
    "blend",
    "blend_init",
    "control_cycle",
    "pack_control",
    "service_step_decel",
]
