"""The ``rq4-verify`` command line.

Subcommands live in :mod:`rq4verify.compare.commands` (one module each). Errors a user
can cause (:class:`rq4verify.linear.errors.Rq4VerifyError`), and those of the
environment (``OSError``, ``MemoryError``), print one line to stderr and exit
with code 2; no traceback. SIGTERM, SIGHUP and Ctrl-C are recorded and acted on at the
next safe point, where they unwind like an exception (:mod:`rq4verify._shutdown`), and exit
128 + the signal number. The command line writes figures to files and never
shows them, so it selects matplotlib's Agg backend before any command runs (the
library itself never chooses a backend).
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys

from rq4verify._shutdown import Terminated, check_interrupt, terminating_signals
from rq4verify.linear.errors import Rq4VerifyError

from . import commands

#: Exit codes (README, "Exit codes"): 0 every check passed, 1 a check failed, 2 bad input or
#: environment (one line on stderr, no traceback), 128 + signal when interrupted (130 Ctrl-C,
#: 143 SIGTERM, 129 SIGHUP).
EXIT_OK, EXIT_CHECK_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: exit 2, one line plus usage
        self.print_usage(sys.stderr)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    # imported when the command runs, not at the top: keeps --help fast
    import rq4verify
    parser = _Parser(prog="rq4-verify",
                     description="JSBSim-backed verification of aircraft linear models.")
    parser.add_argument("--version", action="version", version=f"rq4-verify {rq4verify.__version__}",
                        help="print the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        if not hasattr(module, "NAME"):
            continue
        p = sub.add_parser(module.NAME, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def use_file_backend() -> None:
    """Select matplotlib's non-interactive Agg backend for this process and its worker processes.

    Through ``MPLBACKEND`` (read when matplotlib is first imported, and inherited by
    spawned workers), and directly if matplotlib is already imported.
    """
    os.environ["MPLBACKEND"] = "Agg"
    if "matplotlib" in sys.modules:
        sys.modules["matplotlib"].use("Agg")


def limit_blas_threads() -> None:
    """One BLAS/OpenMP thread per process, unless the environment says otherwise.

    The commands parallelize over worker processes (``--jobs``); a multithreaded BLAS in
    each of them only oversubscribes the CPUs. Measured on 2 shared vCPUs: the ERA fits'
    240 x 239 SVD takes 0.18 s with OpenBLAS's threads, 0.009 s with one. Read by the BLAS
    libraries when numpy is first imported, so it is set before any command imports it.
    """
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")


def one_line(text: str) -> str:
    """``text`` on one line: control characters (newlines included) shown as escapes."""
    return "".join(c if c.isprintable() or c == " " else repr(c)[1:-1] for c in str(text))


#: Options whose value may start with '-' (a negative altitude or range: ``--altitude-m -500:3000:500``).
NEGATIVE_VALUE_OPTIONS = ("--altitude-m", "--speed-kt")


def _join_negative_values(argv: list[str]) -> list[str]:
    """``--altitude-m -500:3000:500`` -> ``--altitude-m=-500:3000:500`` (argparse takes '-5...' for an option)."""
    out, i = [], 0
    while i < len(argv):
        a = argv[i]
        if (a in NEGATIVE_VALUE_OPTIONS and i + 1 < len(argv) and len(argv[i + 1]) > 1
                and argv[i + 1][0] == "-" and (argv[i + 1][1].isdigit() or argv[i + 1][1] == ".")):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def main(argv: list[str] | None = None) -> int:
    """Run one command; the exit code follows the rule of the README ("Exit codes").

    The signal handlers go in first (:func:`rq4verify._shutdown.terminating_signals`): a
    SIGTERM while the parser imports the commands is recorded like any other, and one that
    comes after the command's last safe point still ends it with 143 (its files are whole).
    """
    with terminating_signals() as shutdown:
        limit_blas_threads()
        use_file_backend()
        parser = build_parser()
        argv = _join_negative_values(list(sys.argv[1:] if argv is None else argv))
        args = parser.parse_args(argv)
        if not getattr(args, "_run", None):
            parser.print_help(sys.stderr)
            return EXIT_BAD_INPUT
        name = shutdown.label = f"rq4-verify {args.command}"
        try:
            code = int(args._run(args) or 0)
            check_interrupt()
            return code
        except Rq4VerifyError as exc:
            print(f"{name}: error: {one_line(exc)}", file=sys.stderr)
            return EXIT_BAD_INPUT
        except BrokenPipeError:   # output piped into head & co.
            sys.stderr.close()
            return EXIT_OK
        except KeyboardInterrupt:
            print(f"{name}: interrupted (SIGINT); nothing half-written is left", file=sys.stderr)
            return EXIT_INTERRUPTED
        except Terminated as exc:
            print(f"{name}: terminated ({exc.name}); nothing half-written is left", file=sys.stderr)
            return exc.exit_code
        except OSError as exc:   # the environment: a file system, a device
            where = f" '{exc.filename}'" if exc.filename else ""
            print(f"{name}: error: {one_line(exc.strerror or exc)}{one_line(where)}", file=sys.stderr)
            return EXIT_BAD_INPUT
        except MemoryError:
            print(f"{name}: error: out of memory; use a smaller grid, batch or --jobs", file=sys.stderr)
            return EXIT_BAD_INPUT
        except Exception as exc:  # noqa: BLE001 - a bug: one line (exit 1 means "a check failed")
            if os.environ.get("RQ4VERIFY_TRACEBACK"):
                raise
            print(f"{name}: internal error: {type(exc).__name__}: {one_line(exc)} (please report it; "
                  f"RQ4VERIFY_TRACEBACK=1 shows the traceback)", file=sys.stderr)
            return EXIT_BAD_INPUT


def _fast_exit_safe() -> bool:
    """True when nothing else runs in this process tree: no live child process, and no live
    non-daemon thread but this one (the interpreter would wait for those; daemon threads such as
    tqdm's monitor it abandons either way).

    A process pool's manager thread does not count once no child is alive: it only serves the
    workers. After :func:`rq4verify.compare.flying.executor.stop_workers` has killed them (SIGTERM
    or Ctrl-C during the records or the figures), it can wait forever on a result pipe a worker
    died writing into; the interpreter's ordinary exit joins it and hung (measured: ``run``
    terminated 4.1 s in, still alive 30 s later)."""
    import threading

    mp = sys.modules.get("multiprocessing")
    if mp is not None and mp.active_children():   # active_children() also reaps finished ones
        return False
    cf_process = sys.modules.get("concurrent.futures.process")
    manager = getattr(cf_process, "_ExecutorManagerThread", ())
    me = threading.current_thread()
    return not any(t is not me and t.is_alive() and not t.daemon and not isinstance(t, manager)
                   for t in threading.enumerate())


def exit_process(code: int) -> None:
    """End the process with ``code``, skipping the interpreter's teardown when that is safe.

    Python's finalization frees every module and object one by one; with numpy, SciPy,
    python-control, pandas, matplotlib and JSBSim loaded that takes 0.3-0.6 s after the main
    job (measured on 2 shared vCPUs; 0.04 s with ``os._exit``), paid at the end of every
    command. The exit handlers still run (``atexit``: the temporary directories' safety net,
    ``weakref.finalize``, logging) and the standard streams are flushed; then the process
    ends. When a non-daemon thread or a child process is still alive, the ordinary
    ``sys.exit`` path runs instead.
    """
    import atexit

    if not _fast_exit_safe():
        sys.exit(code)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            if stream is not None:
                stream.flush()
        except (OSError, ValueError):   # a closed pipe (output piped into head) or stream
            pass
    os._exit(code)


def console_main() -> None:
    """The ``rq4-verify`` console script: :func:`main`, then :func:`exit_process`.

    :func:`main` itself returns its exit code normally (tests and scripts call it in-process).
    """
    exit_process(main())


if __name__ == "__main__":
    console_main()
