"""SAE J1939 on a trace: parameter-group numbers of 29-bit IDs, and transport-protocol reassembly.

A J1939 29-bit ID is ``priority (3) | EDP/DP (2) | PF (8) | PS (8) | SA (8)``.  The
parameter group (PGN) is EDP/DP/PF/PS when PF >= 240 (PDU2: PS is a group extension)
and EDP/DP/PF with PS = 0 when PF < 240 (PDU1: PS is the destination address).  A DBC
lists a PG with some priority and source address; a trace carries the ones the sending
ECU used, so J1939 messages are matched by PGN only (SAE J1939-21 §5.1).

Multi-packet PGs (more than 8 bytes) travel as a transport-protocol session: a
connection-management frame TP.CM (PGN 0xEC00: BAM 0x20 broadcast, or RTS 0x10 to a
destination) announcing size, packet count and PGN, then TP.DT frames (PGN 0xEB00)
carrying a sequence number and 7 bytes each.  :func:`reassemble` turns each completed
session into one frame of the announced PGN (time of the last TP.DT, priority of the
TP.CM, source address of the sender), so it decodes into one row.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from hilbench.transport.frames import FLAG_ERROR, FLAG_REMOTE, Frame

PF_TP_CM = 0xEC
PF_TP_DT = 0xEB
TP_BAM = 0x20
TP_RTS = 0x10
TP_ABORT = 0xFF
_MAX_SESSIONS = 1 << 16  # (source, destination) pairs: bounded by the address space


def pgn_of(frame_id: int) -> int:
    """The PGN of a 29-bit J1939 ID (destination address of PDU1 IDs dropped)."""
    if (frame_id >> 16) & 0xFF >= 240:
        return (frame_id >> 8) & 0x3FFFF
    return (frame_id >> 8) & 0x3FF00


def source_address(frame_id: int) -> int:
    return frame_id & 0xFF


def priority(frame_id: int) -> int:
    return (frame_id >> 26) & 0x7


@dataclass(slots=True)
class TpCounts:
    reassembled: int = 0  # PGs completed from TP sessions
    incomplete: int = 0  # sessions aborted, restarted, out of sequence or cut off by the trace's end


@dataclass(slots=True)
class _Session:
    pgn: int
    size: int
    packets: int
    prio: int
    da: int
    data: bytearray
    next_seq: int = 1


def reassemble(frames: Iterator[Frame], counts: TpCounts) -> Iterator[Frame]:
    """Every frame of ``frames``, plus one frame per completed TP session (after its last TP.DT)."""
    sessions: dict[tuple[int, int], _Session] = {}
    for frame in frames:
        yield frame
        if not frame.is_extended_id or frame.flags & (FLAG_REMOTE | FLAG_ERROR):
            continue
        aid = frame.arbitration_id
        pf = (aid >> 16) & 0xFF
        if pf != PF_TP_CM and pf != PF_TP_DT:
            continue
        data = frame.data
        key = (aid & 0xFF, (aid >> 8) & 0xFF)  # (sender, destination)
        if pf == PF_TP_CM:
            if len(data) < 8:
                continue
            if data[0] in (TP_BAM, TP_RTS):
                if key in sessions:
                    counts.incomplete += 1
                if len(sessions) >= _MAX_SESSIONS and key not in sessions:
                    continue
                size, n = data[1] | data[2] << 8, data[3]
                sessions[key] = _Session(
                    data[5] | data[6] << 8 | data[7] << 16, size, n, priority(aid), key[1], bytearray()
                )
            elif data[0] == TP_ABORT and sessions.pop(key, None) is not None:
                counts.incomplete += 1
            continue
        s = sessions.get(key)
        if s is None or not data:
            continue
        if data[0] != s.next_seq:
            del sessions[key]
            counts.incomplete += 1
            continue
        s.data += data[1:8]
        s.next_seq += 1
        if s.next_seq > s.packets:
            del sessions[key]
            if len(s.data) < s.size:
                counts.incomplete += 1
                continue
            pgn = s.pgn & 0x3FFFF
            ps = pgn & 0xFF if (pgn >> 8) & 0xFF >= 240 else s.da
            frame_id = s.prio << 26 | (pgn & 0x3FF00) << 8 | ps << 8 | key[0]
            payload = bytes(s.data[: s.size])
            counts.reassembled += 1
            yield Frame(frame.t_s, frame_id, True, frame.flags, payload, len(payload), frame.channel, frame.pos)
    counts.incomplete += len(sessions)
