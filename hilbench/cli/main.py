"""``hilbench`` command line: argparse root, one module per verb.

Each verb module exposes ``add_parser(subparsers)`` and binds ``func`` with
``set_defaults``.  Errors derived from :class:`~hilbench.errors.HilbenchError`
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
    "calibrate",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hilbench",
        description="HIL bench runtime and virtual prototype for metro EP brakes.",
    )
    parser.add_argument("--version", action="version", version=f"hilbench {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks and debug logging")
    sub = parser.add_subparsers(dest="verb", metavar="VERB")
    sub.required = True
    for name in VERBS:
        importlib.import_module(f"hilbench.cli.{name}").add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    from hilbench import interrupt

    with interrupt.install():  # before anything slow: no Ctrl-C/SIGTERM is lost from here on
        try:
            rc = _main(argv)
        except KeyboardInterrupt as e:  # while parsing or importing (outside the verb's own handling)
            if "--debug" in (sys.argv[1:] if argv is None else argv):
                raise
            signum = getattr(e, "signum", signal.SIGINT)
            print(f"hilbench: interrupted by {signal.Signals(signum).name}", file=sys.stderr)
            rc = 128 + signum
        sig = interrupt.exit_code()
    if sig is not None and rc != sig:
        if rc < 128:
            print(f"hilbench: interrupted by {signal.Signals(sig - 128).name}", file=sys.stderr)
        return sig
    return rc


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
