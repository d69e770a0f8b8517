"""Vector BLF through python-can's parser, with the checks python-can leaves out.

python-can's ``BLFReader`` returns a silent partial result for a cut-off file (a
short read of the last container decompresses as far as it goes and the rest is
dropped) and dies with a bare ``BLFParseError`` on a bad object.  This reader
reuses its object parser (``_parse_container``) and adds: the byte offset of every
log container (``pos`` of its frames), and a report through :class:`BadInput` for
a cut-off object, corrupt zlib data, a bad signature and a last object left
incomplete.  After a bad container the next one is read; after a bad outer
signature there is no way to resynchronise, so the rest of the file is skipped
(counted once).
"""

from __future__ import annotations

import struct
import zlib
from collections.abc import Generator
from pathlib import Path
from typing import Any, BinaryIO

import can
from can.io.blf import (
    LOG_CONTAINER,
    LOG_CONTAINER_STRUCT,
    NO_COMPRESSION,
    OBJ_HEADER_BASE_STRUCT,
    ZLIB_DEFLATE,
    BLFParseError,
)

from hilbench.errors import ReplayError
from hilbench.replay.badinput import BadInput

_OBJ_HEADER_SIZE = OBJ_HEADER_BASE_STRUCT.size


class CheckedBLFReader(can.BLFReader):
    """``can.BLFReader`` that reports truncation/corruption with byte offsets."""

    def __init__(self, file: BinaryIO, *, path: Path, bad: BadInput, **kwargs: Any) -> None:
        self._path = path
        self._bad = bad
        try:
            super().__init__(file, **kwargs)
        except (BLFParseError, struct.error) as e:
            file.close()
            raise ReplayError(f"{path}: byte offset 0: not a BLF file (no valid 'LOGG' header: {e})") from e
        #: file offset of the log container the last yielded frame came from
        self.container_offset = 0
        self._offset = file.tell()

    def _report(self, offset: int, kind: str, detail: str) -> None:
        self._bad.bad(self._path, f"byte offset {offset}", kind, detail)

    def __iter__(self) -> Generator[can.Message, None, None]:
        read = self.file.read
        while True:
            offset = self._offset
            head = read(_OBJ_HEADER_SIZE)
            if not head:
                break
            if len(head) < _OBJ_HEADER_SIZE:
                self._report(offset, "truncated", "file ends inside an object header")
                break
            signature, _, _, obj_size, obj_type = OBJ_HEADER_BASE_STRUCT.unpack(head)
            if signature != b"LOBJ" or obj_size < _OBJ_HEADER_SIZE:
                self._report(offset, "corrupt", "expected an 'LOBJ' object header; rest of file skipped")
                break
            body = read(obj_size - _OBJ_HEADER_SIZE)
            if len(body) < obj_size - _OBJ_HEADER_SIZE:
                self._report(
                    offset,
                    "truncated",
                    f"object of {obj_size} bytes, file ends after {_OBJ_HEADER_SIZE + len(body)}",
                )
                break
            padding = read(obj_size % 4)
            self._offset = offset + obj_size + len(padding)
            if obj_type != LOG_CONTAINER:
                continue
            data = self._container_data(offset, body)
            if data is None:
                self._tail = b""
                continue
            self.container_offset = offset
            try:
                yield from self._parse_container(data)
            except BLFParseError as e:
                self._tail = b""
                self._report(offset, "corrupt", f"bad object in log container ({str(e) or 'no LOBJ'})")
        if b"LOBJ" in self._tail:
            self._report(self.container_offset, "truncated", "last object in the file is incomplete")
        self.stop()

    def _container_data(self, offset: int, body: bytes) -> bytes | None:
        method, size = LOG_CONTAINER_STRUCT.unpack_from(body)
        payload = body[LOG_CONTAINER_STRUCT.size :]
        if method == NO_COMPRESSION:
            return payload
        if method != ZLIB_DEFLATE:
            self._report(offset, "corrupt", f"unknown compression method {method}")
            return None
        inflater = zlib.decompressobj()
        try:
            data = inflater.decompress(payload)
        except zlib.error as e:
            self._report(offset, "corrupt", f"log container zlib data: {e}")
            return None
        if not inflater.eof or len(data) != size:
            self._report(offset, "truncated", f"log container inflates to {len(data)} of {size} bytes")
            return None
        return data
