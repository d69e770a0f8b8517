"""Vector ASC, PEAK TRC and python-can CSV through python-can's parsers, with line numbers.

python-can's text readers drop lines they cannot parse with at most a log
warning (TRC), or die on them without saying where (ASC, CSV).  These subclasses
keep python-can's parsing (so frame counts match its reader) and route every
failure through :class:`BadInput` with the line number; the line number comes
from :class:`CountingLines`, the file object the readers iterate.
"""

from __future__ import annotations

from base64 import b64decode
from collections.abc import Generator
from pathlib import Path
from typing import Any, TextIO

import can

from hilbench.errors import ReplayError
from hilbench.replay.badinput import BadInput
from hilbench.replay.candump import MAX_LINE_CHARS


class CountingLines:
    """Line iterator over a text file that counts lines and notes a cut-off last line."""

    def __init__(self, file: TextIO, path: Path | str = "") -> None:
        self._file = file
        self._path = path
        self.lineno = 0
        #: line number of a line without end of line (only the last can be), else 0
        self.cut_line = 0
        self.saw_begin_block = False
        self.saw_end_block = False

    def __iter__(self) -> CountingLines:
        return self

    def __next__(self) -> str:
        line = self._file.readline(MAX_LINE_CHARS)  # bounded memory on binary data
        if not line:
            raise StopIteration
        self.lineno += 1
        if line[-1:] != "\n":
            if len(line) >= MAX_LINE_CHARS:
                raise ReplayError(
                    f"{self._path}: line {self.lineno}: longer than {MAX_LINE_CHARS} characters: "
                    "not a text trace (binary data?)"
                )
            self.cut_line = self.lineno
        head = line.lstrip()[:20].lower()
        if head.startswith(("begin triggerblock", ";begin triggerblock")):
            self.saw_begin_block = True
        elif head.startswith(("end triggerblock", ";end triggerblock")):
            self.saw_end_block = True
        return line

    def close(self) -> None:
        self._file.close()


class _LineErrors:
    """Mixin: report a parse failure of the current line."""

    file: CountingLines
    _path: Path
    _bad: BadInput

    def _line_failed(self, line: str, error: Exception) -> None:
        detail = f"{type(error).__name__}: {error}" if str(error) else type(error).__name__
        self._bad.bad(self._path, f"line {self.file.lineno}", "malformed line", f"{detail}: {line.strip()[:80]!r}")


class CheckedASCReader(_LineErrors, can.ASCReader):  # type: ignore[misc]  # file: our CountingLines, a TextIO
    def __init__(self, file: CountingLines, *, path: Path, bad: BadInput, **kwargs: Any) -> None:
        super().__init__(file, **kwargs)  # type: ignore[arg-type]  # CountingLines is a line iterator, not a TextIO
        self._path, self._bad = path, bad

    def _process_classic_can_frame(self, line: str, msg_kwargs: dict[str, Any]) -> can.Message:
        try:
            return super()._process_classic_can_frame(line, msg_kwargs)
        except (ValueError, IndexError) as e:
            self._line_failed(line, e)
            return None  # type: ignore[return-value]  # ASCReader skips None

    def _process_fd_can_frame(self, line: str, msg_kwargs: dict[str, Any]) -> can.Message:
        try:
            return super()._process_fd_can_frame(line, msg_kwargs)
        except (ValueError, IndexError) as e:
            self._line_failed(line, e)
            return None  # type: ignore[return-value]  # the reader skips None


class CheckedTRCReader(_LineErrors, can.TRCReader):  # type: ignore[misc]  # file: our CountingLines, a TextIO
    def __init__(self, file: CountingLines, *, path: Path, bad: BadInput, **kwargs: Any) -> None:
        super().__init__(file, **kwargs)  # type: ignore[arg-type]  # CountingLines is a line iterator, not a TextIO
        self._path, self._bad = path, bad

    def _parse_line(self, line: str) -> can.Message | None:
        try:
            cols = tuple(line.split(maxsplit=self._num_columns))
            return self._parse_cols(cols)
        except (ValueError, IndexError, KeyError) as e:
            self._line_failed(line, e)
            return None


class CheckedCSVReader(_LineErrors, can.CSVReader):  # type: ignore[misc]  # file: our CountingLines, a TextIO
    """python-can's CSV format (header + ``timestamp,arbitration_id,extended,remote,error,dlc,data``).

    The format has no CAN FD flag: frames with more than 8 data bytes are marked FD.
    """

    def __init__(self, file: CountingLines, *, path: Path, bad: BadInput, **kwargs: Any) -> None:
        super().__init__(file, **kwargs)  # type: ignore[arg-type]  # CountingLines is a line iterator, not a TextIO
        self._path, self._bad = path, bad

    def __iter__(self) -> Generator[can.Message, None, None]:
        header = next(self.file, None)
        if header is None:
            return
        if not header.startswith("timestamp,"):
            self._line_failed(header, ValueError("expected the python-can CSV header 'timestamp,...'"))
        for line in self.file:
            if not line.strip():
                continue
            try:
                timestamp, arbitration_id, extended, remote, error, dlc, data = line.split(",")
                payload = b64decode(data.strip(), validate=True)
                msg = can.Message(
                    timestamp=float(timestamp),
                    is_remote_frame=(remote == "1"),
                    is_extended_id=(extended == "1"),
                    is_error_frame=(error == "1"),
                    arbitration_id=int(arbitration_id, base=16),
                    dlc=int(dlc),
                    data=payload,
                    is_fd=len(payload) > 8,  # the format has no FD flag; only FD frames are longer
                )
            except (ValueError, IndexError) as e:
                self._line_failed(line, e)
                continue
            yield msg
        self.stop()
