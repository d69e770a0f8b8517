"""One session per output folder: an exclusive ``DIR/.lock`` holding the owner's PID.

``fcntl.flock`` on ``DIR/.lock`` (exclusive, non-blocking); the file holds the owner's PID
and command line.  The kernel releases a flock when its owner dies (also on SIGKILL), so a
lock file left behind by a dead process is simply taken over.  A second session on the
folder refuses with one line naming the owner (:class:`FolderLocked`, exit 3).  The lock
is re-entrant within a process (``hilbench run`` writes its report while holding it); the
file is removed on release (after checking it is still the one locked, so a racing taker
never holds a lock on an unlinked file); a folder the lock created stays only if
something was written into it.
"""

from __future__ import annotations

import fcntl
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from hilbench.errors import FolderLocked, HilbenchError

__all__ = ["LOCK_NAME", "FolderLocked", "lock_folder", "owner_of"]

LOCK_NAME = ".lock"

_held: dict[Path, int] = {}  # resolved folder -> nesting depth (this process)
_fds: dict[Path, int] = {}


def owner_of(folder: str | Path) -> str:
    """The PID text in ``folder/.lock`` ('' if none)."""
    try:
        return (Path(folder) / LOCK_NAME).read_text(encoding="utf-8", errors="replace").strip()
    except OSError:
        return ""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _refusal(folder: Path) -> FolderLocked:
    text = owner_of(folder)
    pid_s = text.split()[0] if text else ""
    who = f"PID {pid_s}" if pid_s.isdigit() else "another process"
    if pid_s.isdigit() and not _alive(int(pid_s)):
        who += " (exited; a child process of it still holds the lock)"
    cmd = text.split(None, 1)[1] if len(text.split(None, 1)) > 1 else ""
    return FolderLocked(
        f"{folder}: in use by {who}{' (' + cmd + ')' if cmd else ''}; wait for it to end or choose another --out"
    )


def _acquire(folder: Path) -> int:
    path = folder / LOCK_NAME
    for _ in range(8):
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise _refusal(folder) from None
        except BaseException:
            os.close(fd)
            raise
        try:
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if not same:  # the previous owner removed it between our open and flock: retry
            os.close(fd)
            continue
        cmd = " ".join(os.path.basename(a) if i == 0 else a for i, a in enumerate(sys.argv))[:200]
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()} {cmd}\n".encode("utf-8", "replace"))
        return fd
    raise FolderLocked(f"{folder}: {LOCK_NAME} keeps changing (another session starting?)")


@contextmanager
def lock_folder(folder: str | Path) -> Iterator[Path]:
    """Create ``folder`` and hold its lock for the block.

    :raises FolderLocked: another process holds it.
    :raises HilbenchError: the folder cannot be created.
    """
    folder = Path(folder)
    created = not folder.exists()
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise HilbenchError(f"{folder}: cannot create the output folder ({e.strerror})") from None
    key = folder.resolve()
    if key in _held:
        _held[key] += 1
    else:
        try:
            _fds[key] = _acquire(folder)
        except OSError as e:
            raise HilbenchError(f"{folder / LOCK_NAME}: cannot lock ({e.strerror})") from None
        _held[key] = 1
    try:
        yield folder
    finally:
        _held[key] -= 1
        if _held[key] == 0:
            del _held[key]
            fd = _fds.pop(key)
            try:
                if os.fstat(fd).st_ino == os.stat(folder / LOCK_NAME).st_ino:
                    os.unlink(folder / LOCK_NAME)
            except OSError:
                pass
            os.close(fd)
            if created:  # nothing was written (e.g. the bus could not be opened): leave no empty folder
                try:
                    folder.rmdir()
                except OSError:
                    pass
