"""python-can internals the trace readers build on (issue 15 item 8), and the pinned version range.

``hilbench.replay.blf`` reuses ``BLFReader._parse_container``/``_tail`` and ``can.io.blf``'s
object constants; ``hilbench.replay.textformats`` overrides ``ASCReader._process_classic_can_frame``
/ ``_process_fd_can_frame`` and overrides ``TRCReader._parse_line`` and calls its per-version ``_parse_cols`` with ``_num_columns``.  None of
that is public API, so pyproject.toml pins python-can to the minor range these were tested with
(4.6.0 and 4.6.1, both ends: the lowest by running tests/replay with python-can 4.6.0 on the
path, see README).  This test fails first, naming the member, when an installed python-can
differs; the format tests then show what changed.
"""

from __future__ import annotations

import inspect
import re
import tomllib

import can
import can.io.blf
from packaging.requirements import Requirement
from packaging.version import Version

from .helpers import DATA, ROOT


def test_installed_python_can_is_in_the_pinned_range() -> None:
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    req = next(Requirement(d) for d in deps if re.match(r"python-can\b", d))
    assert Version(can.__version__) in req.specifier, (can.__version__, str(req.specifier))
    # the pin is one minor release wide: a new minor needs a deliberate test and widening
    assert Version("4.6.0") in req.specifier and Version("4.7.0") not in req.specifier


def test_private_members_the_readers_use_exist_with_their_signatures() -> None:
    for name in (
        "LOG_CONTAINER",
        "LOG_CONTAINER_STRUCT",
        "NO_COMPRESSION",
        "OBJ_HEADER_BASE_STRUCT",
        "ZLIB_DEFLATE",
        "BLFParseError",
    ):
        assert hasattr(can.io.blf, name), f"can.io.blf.{name} is gone"
    assert list(inspect.signature(can.BLFReader._parse_container).parameters) == ["self", "data"]
    assert list(inspect.signature(can.ASCReader._process_classic_can_frame).parameters) == [
        "self",
        "line",
        "msg_kwargs",
    ]
    assert list(inspect.signature(can.ASCReader._process_fd_can_frame).parameters) == ["self", "line", "msg_kwargs"]
    assert list(inspect.signature(can.TRCReader._parse_line).parameters) == ["self", "line"]
    with can.BLFReader(DATA / "trace.blf") as blf:
        assert blf._tail == b""
    with open(DATA / "trace.trc") as f, can.TRCReader(f) as trc:
        next(iter(trc))
        assert isinstance(trc._num_columns, int) and trc._num_columns > 0
        assert list(inspect.signature(trc._parse_cols).parameters) == ["cols"]  # set per file version
