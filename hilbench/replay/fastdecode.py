"""Per-message decode callables for any DBC: payload bytes -> ``"v1,v2,..."`` CSV cells.

cantools' ``Message.decode`` costs ~2 µs per frame and returns a dict; the trace
decoder wants the values of one message as CSV text, 10^5 times per second.  For
every plain (non-multiplexed) message this module generates, once, a small
Python function with the bit positions, masks, sign bits and scale/offset
constants inlined (the technique of ``collections.namedtuple``): one
``int.from_bytes`` per byte order, shifts and masks, the same ``raw * scale +
offset`` arithmetic as cantools (the same floats as
``decode(decode_choices=False)``), and one f-string.  Only numbers are inlined;
names never enter the generated source.  Multiplexed messages (and anything
unusual) use cantools' ``decode_simple``; signals absent in a multiplexer branch
give empty cells.

Number text: a scaled signal whose scale and offset are short decimals is printed
with their number of decimals (``0.01`` -> ``12.34``), which is the exact decimal
value of ``raw * scale + offset`` (cantools' float ``12.340000000000002`` has
rounding noise below the signal's resolution, and its shortest repr costs ~1 µs);
integer conversions print as integers; IEEE float signals and other scales in
shortest repr.  Value tables (choices) are not applied: cells hold numbers;
with ``choices=True`` messages with value tables use cantools' decode with
``decode_choices=True`` and cells hold the names (numbers where the table has none).
"""

from __future__ import annotations

import math
import struct
from collections.abc import Callable
from typing import Any

from cantools.database.can.message import Message as DbcMessage
from cantools.database.can.signal import Signal
from cantools.database.conversion import (
    IdentityConversion,
    LinearConversion,
    LinearIntegerConversion,
)
from cantools.database.errors import DecodeError
from cantools.database.namedsignalvalue import NamedSignalValue

CellsFn = Callable[[bytes], str]

_FLOAT32 = struct.Struct(">f").unpack
_FLOAT64 = struct.Struct(">d").unpack


def cells_function(msg: DbcMessage, *, choices: bool = False) -> CellsFn:
    """A callable ``f(data) -> "v1,...,vk"`` for the signals of ``msg`` in ``msg.signals`` order.

    ``data`` must be exactly ``msg.length`` bytes (the caller trims longer payloads,
    as cantools does, and rejects shorter ones).  Raises cantools' ``DecodeError``
    for a multiplexer value the DBC does not define.
    """
    if choices and any(sig.choices for sig in msg.signals):
        return _generic(msg, choices=True)
    if not msg.is_multiplexed() and not msg.is_container and refusal(msg) is None:
        fn = _generated(msg)
        if fn is not None:
            return fn
    return _generic(msg)


def refusal(msg: DbcMessage) -> str | None:
    """cantools' reason when it cannot decode any frame of a plain message, else None.

    A production DBC may carry a multiplexer switch written ``m`` instead of ``M``: cantools
    (non-strict) then reads the switch and every branch signal as plain signals that overlap,
    and refuses to decode the message.  The fast path would fill every branch from the same
    bits; decoding as cantools does means refusing it too (the generic path raises cantools'
    ``DecodeError``).  A plain message's decoding does not depend on the payload's values, so one
    probe with zero bytes tells.
    """
    if msg.is_multiplexed() or msg.is_container:
        return None
    try:
        msg.decode_simple(bytes(msg.length), decode_choices=False)
    except DecodeError as e:
        return " ".join(str(e).split()) or type(e).__name__
    return None


def _generic(msg: DbcMessage, *, allow_truncated: bool = False, choices: bool = False) -> CellsFn:
    fields = [(s.name, format_spec(s)) for s in msg.signals]
    decode = msg.decode_simple

    def cells(data: bytes) -> str:
        values = decode(data, decode_choices=False, allow_truncated=allow_truncated)
        return ",".join([format(values[n], spec) if n in values else "" for n, spec in fields])

    def named_cells(data: bytes) -> str:
        values = decode(data, decode_choices=True, allow_truncated=allow_truncated)
        return ",".join([_cell(values[n], spec) if n in values else "" for n, spec in fields])

    return named_cells if choices else cells


def _cell(value: Any, spec: str) -> str:
    return csv_text(str(value)) if isinstance(value, NamedSignalValue) else format(value, spec)


def csv_text(text: str) -> str:
    """A CSV cell for a value-table name (quoted when it holds a comma, quote or line break)."""
    if any(c in text for c in ',"\r\n'):
        return '"' + text.replace('"', '""') + '"'
    return text


def truncated_cells_function(msg: DbcMessage, *, choices: bool = False) -> CellsFn:
    """``f(data) -> cells`` for a payload shorter than ``msg.length``, as cantools'
    ``decode(..., allow_truncated=True)`` decodes it: the signals that lie wholly within the
    received bytes get values, the others empty cells (rare frames: the generic path)."""
    return _generic(msg, allow_truncated=True, choices=choices and any(sig.choices for sig in msg.signals))


def column_type(signal: Signal, *, choices: bool = False) -> str:
    """Arrow type name of a signal's cells: ``int64``/``uint64`` for integer conversions, ``float64``
    for scaled and IEEE float signals, ``string`` for value-table names (``choices``)."""
    if choices and signal.choices:
        return "string"
    base = getattr(signal.conversion, "_conversion", signal.conversion)
    if signal.is_float or not isinstance(base, (IdentityConversion, LinearIntegerConversion)):
        return "float64"
    return "uint64" if not signal.is_signed and signal.length >= 64 else "int64"


def _const(value: Any, name: str, namespace: dict[str, Any]) -> str:
    """Source text for a constant: inlined repr for plain finite numbers, else a name."""
    if type(value) in (int, float) and math.isfinite(value):
        return repr(value)
    namespace[name] = value
    return name


def decimals(value: float) -> int | None:
    """Digits after the point that write ``value`` exactly (0..9), None if it is no short decimal."""
    for d in range(10):
        if float(f"{value:.{d}f}") == value:
            return d
    return None


def format_spec(signal: Signal) -> str:
    """Format spec of the signal's cells: ``.Nf`` for short-decimal scaled values, else ``""``."""
    base = getattr(signal.conversion, "_conversion", signal.conversion)  # NamedSignalConversion wraps one
    if signal.is_float or not isinstance(base, LinearConversion):
        return ""
    d_scale, d_offset = decimals(float(base.scale)), decimals(float(base.offset))
    if d_scale is None or d_offset is None:
        return ""
    return f".{max(d_scale, d_offset)}f"


def _scaled(signal: Signal, raw: str, i: int, namespace: dict[str, Any]) -> str | None:
    """f-string field for the physical value, or None when the conversion is unknown here."""
    base = getattr(signal.conversion, "_conversion", signal.conversion)
    if isinstance(base, IdentityConversion):
        return "{" + raw + "}"
    if not isinstance(base, (LinearIntegerConversion, LinearConversion)):
        return None
    scale = _const(base.scale, f"S{i}", namespace)
    offset = _const(base.offset, f"O{i}", namespace)
    spec = format_spec(signal)
    return "{" + f"{raw} * {scale} + {offset}" + (f":{spec}" if spec else "") + "}"


def _generated(msg: DbcMessage) -> CellsFn | None:
    n_bits = 8 * msg.length
    namespace: dict[str, Any] = {"_from_bytes": int.from_bytes, "_f32": _FLOAT32, "_f64": _FLOAT64}
    body: list[str] = []
    uses_le = uses_be = False
    cells: list[str] = []
    for i, sig in enumerate(msg.signals):
        if sig.byte_order == "little_endian":
            shift, src = sig.start, "le"
            uses_le = True
        else:
            msb = 8 * (sig.start // 8) + (7 - sig.start % 8)  # network bit number of the MSB
            shift, src = n_bits - msb - sig.length, "be"
            uses_be = True
        if shift < 0 or shift + sig.length > n_bits:
            return None
        mask = (1 << sig.length) - 1
        extract = f"({src} >> {shift}) & {mask}" if shift else f"{src} & {mask}"
        if sig.is_float:
            if sig.length not in (32, 64):
                return None
            unpack = "_f32" if sig.length == 32 else "_f64"
            body.append(f"    v{i} = {unpack}(({extract}).to_bytes({sig.length // 8}, 'big'))[0]")
        else:
            body.append(f"    v{i} = {extract}")
            if sig.is_signed:
                body.append(f"    if v{i} & {1 << (sig.length - 1)}: v{i} -= {1 << sig.length}")
        scaled = _scaled(sig, f"v{i}", i, namespace)
        if scaled is None:
            return None
        cells.append(scaled)
    head = ["def cells(data):"]
    if uses_le:
        head.append("    le = _from_bytes(data, 'little')")
    if uses_be:
        head.append("    be = _from_bytes(data, 'big')")
    source = "\n".join([*head, *body, '    return f"' + ",".join(cells) + '"', ""])
    exec(compile(source, f"<hilbench cells {msg.frame_id:#x}>", "exec"), namespace)  # noqa: S102
    fn: CellsFn = namespace["cells"]
    return fn
