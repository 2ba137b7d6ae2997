"""The ``tamwg`` command line: one sub-command per module in ``tamwg_mj.commands``.

Each command module defines ``register(subparsers)``, which adds its parser and sets
``func`` to a callable taking the parsed arguments and returning an exit code.
User errors (``UserError``) print one line and exit with code 2, without a traceback.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import os
import signal
import sys

# Thread pools: numpy/opencv each load their own OpenBLAS and llvmpipe spawns render threads;
# on 2 cores, oversubscription made a model step 20x slower. Set before those imports.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("LP_NUM_THREADS", "0")
os.environ.setdefault("MUJOCO_GL", "egl")

from tamwg_mj.errors import UserError  # noqa: E402

COMMANDS = [
    "tamwg_mj.commands.build_assets",
    "tamwg_mj.commands.drive",
    "tamwg_mj.commands.run",
    "tamwg_mj.commands.sweep",
    "tamwg_mj.commands.agents",
    "tamwg_mj.commands.compare",
    "tamwg_mj.commands.config",
    "tamwg_mj.commands.bench",
    "tamwg_mj.commands.perception_bench",
    "tamwg_mj.commands.view",
]


PATH_ERRNOS = {errno.ENAMETOOLONG, errno.EACCES, errno.EPERM, errno.ENOTDIR, errno.EISDIR,
               errno.ELOOP, errno.EROFS, errno.ENOENT, errno.EEXIST, errno.ENOSPC,
               errno.EDQUOT, errno.EFBIG}


class Terminated(BaseException):
    """SIGTERM: unwind like an interrupt, so a sweep stops its workers and files close."""


def _on_sigterm(signum: int, frame: object) -> None:
    raise Terminated


def make_parser() -> argparse.ArgumentParser:
    from tamwg_mj.commands.args import OneLineParser

    from tamwg_mj import __version__

    parser = OneLineParser(
        prog="tamwg", description="TAM-WG rat navigation model on a MuJoCo wheeled robot.")
    parser.add_argument("--version", action="version", version=f"tamwg {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:          # not the main thread (an embedding program): leave it
        pass
    try:
        args = make_parser().parse_args(argv)
        return int(args.func(args) or 0)
    except UserError as exc:
        print(f"tamwg: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("tamwg: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print("tamwg: terminated", file=sys.stderr)
        return 143
    except BrokenPipeError:
        # The reader went away (e.g. `tamwg config | head`): stop quietly, as Unix tools do.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except OSError as exc:
        # A path the user gave that the system refuses (too long, not writable, ...): one
        # line naming it. Other system errors are bugs and keep their traceback.
        if exc.errno not in PATH_ERRNOS or exc.filename is None:
            raise
        print(f"tamwg: error: cannot use '{exc.filename}' ({exc.strerror}): give another "
              "path", file=sys.stderr)
        return 2


def entry() -> None:
    """The ``tamwg`` program: ``main()``, then the interpreter's exit with SIGINT ignored. In
    its shutdown Python puts its own SIGINT handler back to the system's default, so a Ctrl-C
    there killed the process without a word after the command had finished and written its
    files. (Ignored, not blocked: a blocked signal still reaches another thread, such as
    the recorder's, and its default action ends the process.)"""
    try:
        code = main()
    except KeyboardInterrupt:       # in the moment after main's own handler
        print("tamwg: interrupted", file=sys.stderr)
        code = 130
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    sys.exit(code)


if __name__ == "__main__":
    entry()
