"""One error root for everything hilbench raises to users.

Each subclass also inherits the matching builtin, so callers may catch either.
The CLI maps these to one line on stderr and a non-zero exit code (traceback only
with ``--debug``).
"""

from __future__ import annotations


class HilbenchError(Exception):
    """Root of every error hilbench raises to its users."""

    exit_code = 1


class ConfigError(HilbenchError, ValueError):
    """Bad YAML, schema violation, unphysical parameter, bad cross-reference."""

    exit_code = 2


class DbcError(HilbenchError):
    """DBC load failure or DBC/config mismatch."""

    exit_code = 2


class CodecError(HilbenchError):
    """Frame encode/decode failure."""


class TransportError(HilbenchError):
    """A bus could not be opened or used (wraps ``can.CanError``)."""

    exit_code = 3


class BusInUseError(TransportError):
    """Another node already sends an ID this process is about to send (live-bus guard)."""

    exit_code = 3


class RealtimeError(HilbenchError):
    """Real-time loop failure (e.g. overrun under ``overrun_policy: abort``)."""


class ReplayError(HilbenchError):
    """Malformed or unreadable trace."""

    exit_code = 2


class SessionFault(HilbenchError):
    """A session ended in its safe state because of a supervised fault."""

    exit_code = 4


class FolderLocked(HilbenchError):
    """Another session holds the output folder's lock (``DIR/.lock``)."""

    exit_code = 3
