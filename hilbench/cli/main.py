"""``hilbench`` command line: argparse root, one module per verb.

Each verb module exposes ``add_parser(subparsers)`` and binds ``func`` with
``set_defaults``.  Start-up cost: a verb module imports only argparse (and the
standard library) at module level; its machinery (numpy, numba, python-can,
cantools, matplotlib ...) is imported inside ``func``, so ``hilbench --help`` and
every verb's ``--help`` stay fast (tests/cli/test_startup.py checks the import set).  Errors derived from :class:`~hilbench.errors.HilbenchError`
print one line (``hilbench: error: ...``) and exit non-zero; ``--debug`` shows the
traceback instead.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import signal
import sys
from collections.abc import Sequence

from hilbench import __version__
from hilbench.errors import HilbenchError

# Explicit verb list (module names under hilbench.cli); no directory scanning.
VERBS: tuple[str, ...] = (
    "sim",
    "benchmark",
    "valve_test",  # verb "valve-test"
    "replay",
    "report",
    "check",
    "run",
    "emulate",
    "sweep",
    "study",
    "campaign",
    "calibrate",
)


class HelpFormatter(argparse.HelpFormatter):
    """argparse's formatter without breaking words: a path in a help text wraps as a whole."""

    def _split_lines(self, text: str, width: int) -> list[str]:
        import textwrap

        return textwrap.wrap(
            self._whitespace_matcher.sub(" ", text).strip(), width, break_long_words=False, break_on_hyphens=False
        )

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        import textwrap

        return textwrap.fill(
            self._whitespace_matcher.sub(" ", text).strip(),
            width,
            initial_indent=indent,
            subsequent_indent=indent,
            break_long_words=False,
            break_on_hyphens=False,
        )


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        formatter_class=HelpFormatter,
        prog="hilbench",
        description="HIL bench runtime and virtual prototype for metro EP brakes.",
    )
    parser.add_argument("--version", action="version", version=f"hilbench {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks and debug logging")
    sub = parser.add_subparsers(dest="verb", metavar="VERB")
    sub.required = True
    for name in VERBS:
        importlib.import_module(f"hilbench.cli.{name}").add_parser(sub)
    for p in sub.choices.values():
        p.formatter_class = HelpFormatter
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    from hilbench import interrupt

    # before anything slow: no Ctrl-C/SIGTERM is lost from here on; as the process entry point
    # (argv None) the handlers are not restored at the end but ignored (the exit code is decided)
    with interrupt.install(restore=argv is not None):
        try:
            rc = _main(argv)
        except KeyboardInterrupt as e:  # while parsing or importing (outside the verb's own handling)
            if "--debug" in (sys.argv[1:] if argv is None else argv):
                raise
            signum = getattr(e, "signum", signal.SIGINT)
            print(f"hilbench: interrupted by {signal.Signals(signum).name}", file=sys.stderr)
            rc = 128 + signum
        except Exception:
            # a signal that landed inside a library (numba's compiler catches and wraps what its
            # callbacks raise) surfaces as that library's error: it is still the interrupt
            if interrupt.exit_code() is None or "--debug" in (sys.argv[1:] if argv is None else argv):
                raise
            rc = 1
        sig = interrupt.exit_code()
    if sig is not None and rc != sig:
        if rc < 128:
            print(f"hilbench: interrupted by {signal.Signals(sig - 128).name}", file=sys.stderr)
        return sig
    return rc


def entry() -> None:
    """Process entry point (``hilbench`` console script, ``python -m hilbench``).

    Outside :func:`main`'s own handling (before it installs it, and after it has returned with
    every file written and closed), a SIGINT/SIGTERM ends the process at once with 128 + signal,
    never by the signal's default action, which reports no exit code.
    """
    import os

    def _exit_now(signum: int, _frame: object) -> None:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(128 + signum)

    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, _exit_now)  # main's handler replaces it and puts it back when it returns
    sys.exit(main())


def _main(argv: Sequence[str] | None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    logging.basicConfig(
        level=logging.DEBUG if debug else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        rc = args.func(args)
    except HilbenchError as e:
        if debug:
            raise
        print(f"hilbench: error: {e}", file=sys.stderr)
        return e.exit_code
    except KeyboardInterrupt as e:
        if debug:
            raise
        signum = getattr(e, "signum", signal.SIGINT)
        print(f"hilbench: interrupted by {signal.Signals(signum).name}", file=sys.stderr)
        return 128 + signum
    except BrokenPipeError:
        return 141
    return int(rc or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
