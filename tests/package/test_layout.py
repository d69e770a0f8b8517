"""The layout declarations (hilbench.layout) against what is generated from them: the index
constants the kernels read, the named views and the docstring tables.

The offsets are recomputed here from the declared counts alone (no use of Block.offsets), and
the views are checked against plain indexing with the module's constants."""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import Any

import numpy as np
import pytest

from hilbench.control.layout import N_Y, Y_FAULTS, Y_TARGET_PA, bcu_output_view_jit
from hilbench.control.pack import NPC, P_BLOCKS, P_N_CARS, PC_MASS_AW3, car_params, pack_control
from hilbench.jit import njit
from hilbench.layout import MODULES, Block, Field, blocks_of, write_modules

DECLARED = [(name, block) for name in MODULES for block in blocks_of(importlib.import_module(name)).values()]
IDS = [f"{name.rsplit('.', 1)[-1]}.{block.name}" for name, block in DECLARED]


def _module(name: str) -> ModuleType:
    return importlib.import_module(name)


def test_generated_regions_are_up_to_date() -> None:
    """Constants, views and tables in every layout module are what the declarations render."""
    assert write_modules(check=True) == []


def test_every_module_declares_blocks() -> None:
    assert {name for name, _ in DECLARED} == set(MODULES)


@pytest.mark.parametrize(("module", "block"), DECLARED, ids=IDS)
def test_constants_are_contiguous_offsets_of_the_declaration(module: str, block: Block) -> None:
    m = _module(module)
    end = 0
    for f in block.fields:
        at = getattr(m, f.const)
        assert type(at) is int  # a plain module int: a compile-time constant in numba
        if f.at is None:
            assert at == end, f"{f.const} should follow the previous field directly"
        else:
            assert at == f.at and at >= end  # an explicit gap, never an overlap
        for alias in f.aliases:
            assert getattr(m, alias) == at
        for k, c in enumerate(f.elements, 1):
            assert getattr(m, c) == at + k
        end = at + f.count
    if block.size_const:
        assert getattr(m, block.size_const) == block.length >= end
    assert block.length == (block.size if block.size is not None else end)


@pytest.mark.parametrize(("module", "block"), DECLARED, ids=IDS)
def test_no_two_fields_share_a_slot(module: str, block: Block) -> None:
    m = _module(module)
    n = block.length + 3
    owner: dict[int, str] = {}
    for f in block.fields:
        at = getattr(m, f.const)
        for i in range(at, at + f.count if f.count else n):
            assert i not in owner, f"slot {i}: {f.name} and {owner[i]}"
            owner[i] = f.name


def _views(module: str, block: Block) -> list[tuple[str, object, object]]:
    """(field, view of it, the same elements by plain indexing) for a vector and for rows."""
    m = _module(module)
    make = getattr(m, str(block.view_function))
    out = []
    if block.repeated:
        base, n = 3, 4
        a = np.arange(base + n * block.length + 2, dtype=float)
        v = make(a, base, n)
        for f in block.fields:
            at = getattr(m, f.const)
            out.append((f.name, getattr(v, f.name), a[[base + k * block.length + at for k in range(n)]]))
        return out
    length = block.length + 5  # room for an open tail
    a = np.arange(length, dtype=float)
    rows = np.arange(2 * length, dtype=float).reshape(2, length)
    v, vr = make(a), make(rows)
    for f in block.fields:
        at = getattr(m, f.const)
        idx = at if f.count == 1 else slice(at, at + f.count if f.count else length)
        out.append((f.name, getattr(v, f.name), a[idx]))
        out.append((f.name + " (rows)", getattr(vr, f.name), rows[:, idx]))
    return out


VIEWED = [(n, b) for n, b in DECLARED if b.view]


@pytest.mark.parametrize(("module", "block"), VIEWED, ids=[i for i, (_, b) in zip(IDS, DECLARED) if b.view])
def test_named_views_read_the_elements_of_the_constants(module: str, block: Block) -> None:
    views = _views(module, block)
    assert [name for name, *_ in views if not name.endswith("(rows)")] == list(block.names)
    for name, view, expected in views:
        np.testing.assert_array_equal(view, expected, err_msg=name)


def test_views_write_through_to_the_vector() -> None:
    from hilbench.physics.pneumatics_layout import U_P2, UX_N, X_UNIT0, ep_unit_view

    n_units = 6
    x = np.zeros(X_UNIT0 + n_units * UX_N + 4)
    units = ep_unit_view(x, X_UNIT0, n_units)
    units.p2_pa[:] = np.arange(n_units) + 1e5
    assert [x[X_UNIT0 + i * UX_N + U_P2] for i in range(n_units)] == [1e5 + i for i in range(n_units)]
    assert np.count_nonzero(x) == n_units


@njit
def _jit_views(y: np.ndarray, p: np.ndarray) -> tuple[float, float, float]:
    rows = bcu_output_view_jit(y)
    return rows.target_pa[1], car_params(p).mass_aw3_kg[2], rows.faults.sum()


def test_jit_views_read_what_the_constants_index() -> None:
    y = np.arange(6 * N_Y, dtype=float).reshape(6, N_Y)
    p = np.arange(P_BLOCKS + 3 * NPC + 30, dtype=float)
    p[P_N_CARS] = 3
    target, mass, faults = _jit_views(y, p)
    assert target == y[1, Y_TARGET_PA]
    assert mass == p[P_BLOCKS + 2 * NPC + PC_MASS_AW3]
    assert faults == y[:, Y_FAULTS].sum()


def test_ep_star_export_has_every_declared_constant() -> None:
    """pneumatics.py star-imports the layout: every generated constant must be in __all__."""
    from hilbench.physics import pneumatics_layout as pl

    declared = set().union(*(b.constants() for b in blocks_of(pl).values()))
    assert declared <= set(pl.__all__)


def test_bcu_names_are_the_declared_fields() -> None:
    from hilbench.control import layout

    assert layout.U_NAMES == layout.BcuInputView._fields
    assert layout.Y_NAMES == layout.BcuOutputView._fields
    assert len(layout.U_NAMES) == layout.N_U and len(layout.Y_NAMES) == layout.N_Y


@pytest.mark.parametrize(
    ("fields", "kwargs", "message"),
    [
        ((Field("a", "A"), Field("a", "B")), {}, "declared twice"),
        ((Field("a", "A"), Field("b", "A")), {}, "declared twice"),
        ((Field("a", "A", 3), Field("b", "B", at=2)), {}, "overlaps"),
        ((Field("a", "A", 0), Field("b", "B")), {}, "open tail"),
        ((Field("a", "A", 2, elements=("A1", "A2")),), {}, "element names"),
        ((Field("a", "A", 3),), {"size": 2}, "size 2"),
        ((Field("a", "A", 2),), {"repeated": True}, "repeated"),
    ],
)
def test_bad_declarations_are_refused(fields: tuple[Field, ...], kwargs: dict[str, Any], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        Block("T", fields, **kwargs)


def test_write_by_field_name_fills_the_constants_slots() -> None:
    from hilbench.physics.train_layout import C_MC, C_MU0, C_MU_V0, P_CAR0, P_CAR_STRIDE, P_LEN, TRAIN_P_CAR

    p = np.zeros(P_LEN)
    c = P_CAR0 + 2 * P_CAR_STRIDE
    TRAIN_P_CAR.write(p, c, body_mass_kg=31e3, mu_speed_m_s=[0.0, 10.0], mu=(0.4, 0.3, 0.25))
    assert p[c + C_MC] == 31e3
    assert list(p[c + C_MU_V0 : c + C_MU_V0 + 3]) == [0.0, 10.0, 0.0]
    assert list(p[c + C_MU0 : c + C_MU0 + 3]) == [0.4, 0.3, 0.25]
    assert np.count_nonzero(p) == 5
    with pytest.raises(KeyError, match="no field 'body_mass'"):
        TRAIN_P_CAR.write(p, c, body_mass=1.0)
    with pytest.raises(ValueError, match="9 values for 8 slots"):
        TRAIN_P_CAR.write(p, c, mu=[0.3] * 9)


def test_bcu_wrapper_reads_and_writes_by_the_declared_names() -> None:
    from hilbench.control import layout
    from hilbench.control.wrapper import Bcu
    from hilbench.paths import DEFAULT_CONFIG
    from hilbench.system import brake_chain, load_system

    system = load_system(DEFAULT_CONFIG)
    bcu = Bcu(pack_control(system.control, brake_chain(system)), bogie_index=2)
    bcu.set_inputs(mode=2, demand_m_s2=0.8, axle_speed1_m_s=12.5)
    assert (bcu.u[layout.U_MODE], bcu.u[layout.U_DEMAND_M_S2], bcu.u[layout.U_AXLE_SPEED1_M_S]) == (2, 0.8, 12.5)
    before = bcu.u.copy()
    with pytest.raises(KeyError, match="unknown BCU input 'speed'"):
        bcu.set_inputs(mode=1, speed=3.0)
    np.testing.assert_array_equal(bcu.u, before)  # nothing set from a call with an unknown name
    bcu.y[:] = np.arange(layout.N_Y) * 1.5
    out = bcu.outputs()
    assert out["target_pa"] == bcu.y[layout.Y_TARGET_PA] and out["valve_state"] == bcu.y[layout.Y_VALVE_STATE]
    assert list(out) == list(layout.Y_NAMES)
