"""The ``eadfa`` command. Commands live one per file in ``commands/``; heavy imports (numpy,
numba, matplotlib) happen inside them, so ``eadfa --help`` stays fast.

Every error the user can cause is an ``EadfaError``: one line on stderr, the exit code it carries.
"""

from __future__ import annotations

import importlib
import os
import sys
import warnings

from . import _startguard  # first: Ctrl-C while the modules below import is one line

# isort: split
import typer

from . import __version__, interrupts
from .commands import metrics as metrics_cmd
from .commands import plan as plan_cmd
from .commands import plugins as plugins_cmd
from .commands import render as render_cmd
from .commands import report as report_cmd
from .commands import robots as robots_cmd
from .commands import scenes as scenes_cmd
from .commands import simulate as simulate_cmd
from .commands import sweep as sweep_cmd
from .commands import warm as warm_cmd
from .errors import EXIT_INPUT, EXIT_INTERNAL, EadfaError

_startguard.release()
HELP_OPTIONS = ["-h", "--help"]
app = typer.Typer(
    name="eadfa",
    help="Enhanced A*-DWA Fusion Algorithm (Bao et al., Biomimetics 2026): plan, simulate, sweep.\n\n"
    "Data (tables, JSON, CSV) goes to stdout; messages, progress and errors to stderr.\n\n"
    "Exit codes: 0 success, 2 usage/config/input error, 3 planned but failed (no path, run not reached), "
    "1 internal error.",
    add_completion=True,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": HELP_OPTIONS},
)


def _version(value: bool) -> None:
    if value:
        print(f"eadfa {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Print the version."),
) -> None:
    """Enhanced A*-DWA Fusion Algorithm: plan, simulate, sweep."""



def _summary(fn) -> str:
    """A command's one line in ``eadfa --help``: its function's docstring."""
    return (fn.__doc__ or "").strip().splitlines()[0]


for _name, _mod, _fn in (("plan", plan_cmd, plan_cmd.plan), ("simulate", simulate_cmd, simulate_cmd.simulate),
                         ("render", render_cmd, render_cmd.render), ("sweep", sweep_cmd, sweep_cmd.sweep),
                         ("report", report_cmd, report_cmd.report), ("metrics", metrics_cmd, metrics_cmd.metrics),
                         ("plugins", plugins_cmd, plugins_cmd.plugins), ("robots", robots_cmd, robots_cmd.robots),
                         ("warm", warm_cmd, warm_cmd.warm)):
    app.command(_name, help=_mod.__doc__, short_help=_summary(_fn))(_fn)
scenes_app = typer.Typer(help=scenes_cmd.__doc__, short_help=_summary(scenes_cmd.generate), no_args_is_help=True)
scenes_app.command("generate", help=scenes_cmd.__doc__, short_help=_summary(scenes_cmd.generate))(scenes_cmd.generate)
app.add_typer(scenes_app, name="scenes")


def _no_type(ctx) -> str:
    return ""


def _tidy(command) -> None:
    """Help that reads well at 80 columns: a flag (``--help`` too) shows no ``<bool>`` type, as
    it takes no value, and an argument no ``<str>``: its name says what it is."""
    help_option = command.get_help_option(command.context_class(command, help_option_names=HELP_OPTIONS))
    for param in [*getattr(command, "params", ()), *([help_option] if help_option is not None else [])]:
        if getattr(param, "is_flag", False) and param.metavar is None:
            param.metavar = ""
        elif param.param_type_name == "argument":
            param.display_type_rich = _no_type
    for sub in getattr(command, "commands", {}).values():
        _tidy(sub)


def command():
    """The click command of the app, tidied (built once per process)."""
    global _COMMAND
    if _COMMAND is None:
        _COMMAND = typer.main.get_command(app)
        _tidy(_COMMAND)
    return _COMMAND


_COMMAND = None


def error_line(msg: str) -> None:
    print(f"eadfa: error: {msg}", file=sys.stderr)


def _click_exceptions():
    """Newer typer vendors click as ``typer._click`` (and does not install click); older typer
    uses click itself. Catch whichever of the two is present."""
    mods = []
    for name in ("typer._click.exceptions", "click.exceptions"):
        try:
            mods.append(importlib.import_module(name))
        except ImportError:
            pass
    def pick(name):
        return tuple(getattr(m, name) for m in mods if hasattr(m, name))

    return pick("NoArgsIsHelpError"), pick("UsageError"), pick("Abort"), pick("ClickException"), pick("Exit")


def _caused_by(exc: BaseException, kind: type[BaseException]) -> bool:
    """``exc`` is a ``kind``, or was raised while handling one (its causes and contexts)."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, kind):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


def _interrupted(exc: BaseException) -> bool:
    return _caused_by(exc, KeyboardInterrupt)


def _broken_pipe(exc: BaseException) -> bool:
    """A BrokenPipeError, or an error raised while handling one (rich re-raises as it cleans up)."""
    return _caused_by(exc, BrokenPipeError)


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Warnings about the user's input as one line each; others as Python prints them."""
    from .errors import EadfaWarning

    if issubclass(category, EadfaWarning):
        print(f"eadfa: warning: {message}", file=sys.stderr)
    else:
        _python_showwarning(message, category, filename, lineno, file, line)


_python_showwarning = warnings.showwarning


def _stopped() -> None:
    """The line and the exit code of an interrupted command: 130 after Ctrl-C, 143 after SIGTERM
    (typer and click re-raise either as their own exceptions or return codes)."""
    if interrupts.terminated():
        error_line("terminated")
        sys.exit(143)
    error_line("interrupted")
    sys.exit(130)


def main(argv: list[str] | None = None) -> None:
    """Console entry point: runs the app, turns every known error into one line + exit code."""
    import signal

    interrupts.reset()
    old = None
    if _main_thread():  # handlers that also record the signal (interrupts.py: Python may drop one)
        old = (signal.signal(signal.SIGINT, interrupts.on_sigint), signal.signal(signal.SIGTERM, interrupts.on_sigterm))
    try:
        _main(argv)
    finally:
        if old is not None:
            signal.signal(signal.SIGINT, old[0])
            signal.signal(signal.SIGTERM, old[1])


def _main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


def _quiet_broken_pipe() -> None:
    """The reader of stdout has gone (``| head``, ``| true``): exit 0 and say nothing. What is
    still buffered for stdout goes into a pipe of our own (its read end stays open until we exit),
    so the interpreter's last flush neither fails nor prints a traceback."""
    try:
        r, w = os.pipe()
        os.dup2(w, sys.stdout.fileno())
        os.close(w)
        _KEEP.append(r)
    except (OSError, ValueError, AttributeError):
        pass
    sys.exit(0)


_KEEP: list[int] = []


def _main(argv: list[str] | None) -> None:
    warnings.showwarning = _show_warning
    no_args, usage, abort, click_exc, exit_exc = _click_exceptions()
    try:
        rv = command().main(args=argv, prog_name="eadfa", standalone_mode=False)
        if sys.stdout is not None:
            sys.stdout.flush()  # a closed pipe shows here, not in the interpreter's exit
    except no_args as exc:  # bare `eadfa`: show the help, not an error
        if exc.ctx is not None:
            print(exc.ctx.get_help())
        sys.exit(0)
    except usage as exc:
        cmd = exc.ctx.command_path if getattr(exc, "ctx", None) else "eadfa"
        where = cmd.partition(" ")[2]  # "plan" of "eadfa plan": the prefix already says eadfa
        error_line(f"{where + ': ' if where else ''}{exc.format_message()} (see {cmd} --help)")
        sys.exit(EXIT_INPUT)
    except BrokenPipeError:  # `eadfa ... | head`: before the generic handlers (click wraps nothing here)
        _quiet_broken_pipe()
    except SystemExit as exc:  # rich meets a closed pipe with SystemExit(1): a closed pipe is no error
        if _broken_pipe(exc):
            _quiet_broken_pipe()
        raise
    except (KeyboardInterrupt, *abort):  # Ctrl-C, or our SIGTERM (a KeyboardInterrupt too)
        _stopped()
    except EadfaError as exc:
        error_line(str(exc))
        sys.exit(exc.exit_code)
    except exit_exc as exc:
        if exc.exit_code == 130:  # typer turns Ctrl-C into Exit(130)
            _stopped()
        sys.exit(exc.exit_code)
    except click_exc as exc:
        error_line(exc.format_message())
        sys.exit(exc.exit_code)
    except Exception as exc:  # a bug: still one line, unless asked for the traceback
        if _broken_pipe(exc):
            _quiet_broken_pipe()
        if _interrupted(exc):  # Ctrl-C inside a library that wraps it (numba while compiling)
            _stopped()
        if os.environ.get("EADFA_DEBUG"):
            raise
        error_line(f"internal error: {type(exc).__name__}: {exc} (set EADFA_DEBUG=1 for the traceback)")
        sys.exit(EXIT_INTERNAL)
    if rv == 130:  # typer turns Ctrl-C into Exit(130), which click returns in non-standalone mode
        _stopped()
    if interrupts.pending():  # a Ctrl-C that Python dropped (interrupts.py) still ends as one
        _stopped()
    sys.exit(rv if isinstance(rv, int) else 0)


if __name__ == "__main__":  # pragma: no cover
    main()
