"""Generated per-message decoders against cantools, for every DBC at hand.

Two independent references per signal: cantools' scaled value (floats, to 1e-12)
and the exact decimal ``raw * scale + offset`` from cantools' raw value and the
DBC's scale/offset in ``decimal.Decimal`` (cells printed at the signal's
resolution must equal it exactly).
"""

from __future__ import annotations

import random
from decimal import Decimal
from pathlib import Path

import cantools
import pytest

from hilbench.replay.fastdecode import cells_function, decimals, format_spec

from .helpers import BENCH_DBC, FIXTURE_DBC, or_skip, third_party_dbcs

DBCS = [FIXTURE_DBC, *or_skip(third_party_dbcs()), *([BENCH_DBC] if BENCH_DBC.is_file() else [])]


@pytest.mark.parametrize("dbc", DBCS, ids=lambda p: p.name)
def test_cells_equal_cantools_for_random_payloads(dbc: Path) -> None:
    db = cantools.database.load_file(dbc)
    rng = random.Random(dbc.name)
    checked = 0
    for msg in (m for m in db.messages if m.signals):  # the decoder skips signal-less messages
        cells = cells_function(msg)
        for _ in range(200):
            data = rng.randbytes(msg.length)
            try:
                scaled = msg.decode(data, decode_choices=False)
                raw = msg.decode(data, decode_choices=False, scaling=False)
            except cantools.database.DecodeError:
                with pytest.raises(cantools.database.DecodeError):
                    cells(data)
                continue
            got = cells(data).split(",")
            assert len(got) == len(msg.signals)
            for text, sig in zip(got, msg.signals, strict=True):
                if sig.name not in scaled:
                    assert text == ""  # other multiplexer branch
                    continue
                assert float(text) == pytest.approx(float(scaled[sig.name]), rel=1e-12, abs=1e-12, nan_ok=True)
                if format_spec(sig):
                    exact = Decimal(raw[sig.name]) * Decimal(repr(sig.scale)) + Decimal(repr(sig.offset))
                    assert Decimal(text) == exact, (msg.name, sig.name, text, exact)
            checked += 1
    assert checked > 0


@pytest.mark.parametrize(
    ("value", "digits"), [(1, 0), (0.5, 1), (0.25, 2), (0.001, 3), (-100.0, 0), (1 / 3, None), (0.1 + 0.2, None)]
)
def test_decimals_of_a_scale(value: float, digits: int | None) -> None:
    assert decimals(value) == digits
