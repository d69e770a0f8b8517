"""The parsed form of a trace DBC, cached in the user cache dir (start-up of big DBCs).

Parsing a production DBC of 2,000+ signals with cantools costs ~0.25 s at every start; loading
the pickled :class:`~cantools.database.can.Database` ~0.07 s.  The cache file's name is the
SHA-256 of the DBC's bytes, with its suffix (the parser), the cantools, Python and cache
versions: a changed file, parser or library is a different name, never a stale entry.  Only
DBCs that load strictly (no warning to repeat) are cached; a cache file that does not load is
parsed again and rewritten; a cache dir that cannot be written only costs the parse.

Location: ``$HILBENCH_DBC_CACHE`` (``off`` disables the cache), else
``$XDG_CACHE_HOME/hilbench/dbc``, else ``~/.cache/hilbench/dbc``.  The files are pickles, read
from the user's own cache dir as any other cache of the user's programs is.
"""

from __future__ import annotations

import hashlib
import logging
import os
import pickle
import sys
import tempfile
from importlib.metadata import version
from pathlib import Path

from cantools.database.can.database import Database

from hilbench.errors import DbcError
from hilbench.protocol.dbc import load_trace_dbc

_FORMAT = 1  # bump when what is cached or how it is loaded changes
LOG = logging.getLogger(__name__)


def cache_dir() -> Path | None:
    """The DBC cache directory, None when disabled."""
    env = os.environ.get("HILBENCH_DBC_CACHE")
    if env == "off":
        return None
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "hilbench" / "dbc"


def cache_file(path: Path, content: bytes, where: Path) -> Path:
    """The cache file of DBC ``content`` (read from ``path``) in ``where``."""
    digest = hashlib.sha256(content).hexdigest()
    py = f"{sys.version_info.major}.{sys.version_info.minor}"
    return where / f"{digest}{path.suffix.lower()}-cantools{version('cantools')}-py{py}-v{_FORMAT}.pickle"


class _Warnings(logging.Handler):
    """The warnings of a load (kept, passed on after it)."""

    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.records.append(record)


def _load_noting_warnings(p: Path) -> tuple[Database, bool]:
    """(``load_trace_dbc(p)``, whether it warned, e.g. loaded non-strictly); its warnings are logged
    as without this, whatever the log level (they are seen here even when not shown)."""
    dbc_log = logging.getLogger("hilbench.protocol.dbc")
    level, propagate = dbc_log.level, dbc_log.propagate
    shown = dbc_log.isEnabledFor(logging.WARNING)
    seen = _Warnings()
    dbc_log.addHandler(seen)
    dbc_log.setLevel(logging.WARNING)
    dbc_log.propagate = False
    try:
        db = load_trace_dbc(p)
    finally:
        dbc_log.removeHandler(seen)
        dbc_log.setLevel(level)
        dbc_log.propagate = propagate
        if shown:
            for record in seen.records:
                dbc_log.handle(record)
    return db, bool(seen.records)


def load_dbc(path: Path | str) -> Database:
    """:func:`~hilbench.protocol.dbc.load_trace_dbc` through the cache (same database, same errors).

    :raises DbcError: as ``load_trace_dbc``.
    """
    p = Path(path)
    where = cache_dir()
    try:
        content = p.read_bytes() if where is not None and p.is_file() else None
    except OSError:
        content = None
    if where is None or content is None:
        return load_trace_dbc(p)
    cached = cache_file(p, content, where)
    try:
        with open(cached, "rb") as f:
            db = pickle.load(f)  # the user's own cache dir
        if isinstance(db, Database):
            return db
    except FileNotFoundError:
        pass
    except Exception as e:  # a damaged or foreign file: parsed again and rewritten
        LOG.debug("%s: cache file not used: %s", cached, e)
    db, warned = _load_noting_warnings(p)
    try:
        unchanged = p.read_bytes() == content
    except OSError:
        unchanged = False
    if unchanged and not warned:  # not cached under the old content's name if it changed meanwhile
        _store(db, cached)
    return db


def _store(db: Database, cached: Path) -> None:
    try:
        cached.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=cached.parent, suffix=".partial")
        try:
            with os.fdopen(fd, "wb") as f:
                pickle.dump(db, f, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, cached)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    except (OSError, pickle.PicklingError, RecursionError) as e:
        LOG.debug("%s: not cached: %s", cached, e)


__all__ = ["DbcError", "cache_dir", "cache_file", "load_dbc"]
