"""The ``eadfa`` command. Commands live one per file in ``commands/``; heavy imports (numpy,
numba, matplotlib) happen inside them, so ``eadfa --help`` stays fast.

Every error the user can cause is an ``EadfaError``: one line on stderr, the exit code it carries.
"""

from __future__ import annotations

import importlib
import os
import sys
import warnings

import typer

from . import __version__
from .commands import metrics as metrics_cmd
from .commands import plan as plan_cmd
from .commands import plugins as plugins_cmd
from .commands import render as render_cmd
from .commands import report as report_cmd
from .commands import robots as robots_cmd
from .commands import scenes as scenes_cmd
from .commands import simulate as simulate_cmd
from .commands import sweep as sweep_cmd
from .errors import EXIT_INPUT, EXIT_INTERNAL, EadfaError

app = typer.Typer(
    name="eadfa",
    help="Enhanced A*-DWA Fusion Algorithm (Bao et al., Biomimetics 2026): plan, simulate, sweep.\n\n"
    "Exit codes: 0 success, 2 usage/config/input error, 3 planned but failed (no path, run not reached), "
    "1 internal error.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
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


app.command("plan", help=plan_cmd.__doc__)(plan_cmd.plan)
app.command("simulate", help=simulate_cmd.__doc__)(simulate_cmd.simulate)
app.command("render", help=render_cmd.__doc__)(render_cmd.render)
app.command("sweep", help=sweep_cmd.__doc__)(sweep_cmd.sweep)
app.command("report", help=report_cmd.__doc__)(report_cmd.report)
app.command("metrics", help=metrics_cmd.__doc__)(metrics_cmd.metrics)
app.command("plugins", help=plugins_cmd.__doc__)(plugins_cmd.plugins)
app.command("robots", help=robots_cmd.__doc__)(robots_cmd.robots)
scenes_app = typer.Typer(help=scenes_cmd.__doc__, no_args_is_help=True)
scenes_app.command("generate", help=scenes_cmd.__doc__)(scenes_cmd.generate)
app.add_typer(scenes_app, name="scenes")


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


def _interrupted(exc: BaseException) -> bool:
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Warnings about the user's input as one line each; others as Python prints them."""
    from .errors import EadfaWarning

    if issubclass(category, EadfaWarning):
        print(f"eadfa: warning: {message}", file=sys.stderr)
    else:
        _python_showwarning(message, category, filename, lineno, file, line)


_python_showwarning = warnings.showwarning


def main(argv: list[str] | None = None) -> None:
    """Console entry point: runs the app, turns every known error into one line + exit code."""
    warnings.showwarning = _show_warning
    no_args, usage, abort, click_exc, exit_exc = _click_exceptions()
    try:
        rv = app(args=argv, prog_name="eadfa", standalone_mode=False)
    except no_args as exc:  # bare `eadfa`: show the help, not an error
        if exc.ctx is not None:
            print(exc.ctx.get_help())
        sys.exit(0)
    except usage as exc:
        cmd = exc.ctx.command_path if getattr(exc, "ctx", None) else "eadfa"
        error_line(f"{cmd}: {exc.format_message()} (see {cmd} --help)")
        sys.exit(EXIT_INPUT)
    except (KeyboardInterrupt, *abort):
        error_line("interrupted")
        sys.exit(130)
    except EadfaError as exc:
        error_line(str(exc))
        sys.exit(exc.exit_code)
    except exit_exc as exc:
        if exc.exit_code == 130:  # typer turns Ctrl-C into Exit(130)
            error_line("interrupted")
        sys.exit(exc.exit_code)
    except click_exc as exc:
        error_line(exc.format_message())
        sys.exit(exc.exit_code)
    except BrokenPipeError:  # `eadfa ... | head`
        sys.stderr.close()
        sys.exit(0)
    except Exception as exc:  # a bug: still one line, unless asked for the traceback
        if _interrupted(exc):  # Ctrl-C inside a library that wraps it (numba while compiling)
            error_line("interrupted")
            sys.exit(130)
        if os.environ.get("EADFA_DEBUG"):
            raise
        error_line(f"internal error: {type(exc).__name__}: {exc} (set EADFA_DEBUG=1 for the traceback)")
        sys.exit(EXIT_INTERNAL)
    if rv == 130:  # typer turns Ctrl-C into Exit(130), which click returns in non-standalone mode
        error_line("interrupted")
    sys.exit(rv if isinstance(rv, int) else 0)


if __name__ == "__main__":  # pragma: no cover
    main()
