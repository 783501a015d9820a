"""What every command shares: the Typer app, the options and overrides argument, Hydra's flags split from the
overrides, and what a running command keeps if it is stopped (:data:`RESUME`)."""

from __future__ import annotations

from typing import Annotated

import typer

from wfmon.app.hydra_cli import (
    HydraArgs,
    complete_override,
    completion_script,
    keep_equals_in_bash_words,
    split_hydra_args,
)
from wfmon.app.user_errors import fail
from wfmon.errors import UserError

app = typer.Typer(
    add_completion=True,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Image-based guidance of aircraft for wildfire surveillance: simulate, train, evaluate, export, plot "
    "and benchmark. Config overrides use Hydra's syntax, e.g. `wfmon simulate seed=3 profile=reference`, and "
    "Hydra's flags work after simulate, train and evaluate: `wfmon evaluate --cfg job controller=heuristic` "
    "prints the composed config and runs nothing. `wfmon COMMAND --help` lists every config group's options.",
)
keep_equals_in_bash_words()
Quiet = Annotated[bool, typer.Option("--quiet", "-q", help="No progress bars; log warnings only.")]
Verbose = Annotated[bool, typer.Option("--verbose", "-v", help="Log debug records too.")]
OVERRIDES = {"ignore_unknown_options": True}  # Hydra's flags (--cfg job) reach the overrides as words
Overrides = Annotated[list[str] | None, typer.Argument(
    metavar="OVERRIDES", show_default=False, autocompletion=complete_override,
    help="Config overrides and Hydra flags (see below).")]


RESUME = {"hint": ""}
"""What the running command keeps if interrupted, and how to go on (printed on Ctrl-C)."""


def hydra_args_of(overrides: list[str] | None) -> HydraArgs:
    """Hydra's flags and the overrides of a command line; ``-sc install=bash`` prints its script and exits."""
    try:
        args = split_hydra_args(list(overrides or []))
        if args.completion:
            typer.echo(completion_script(args.overrides))
            raise typer.Exit(0)
    except UserError as exc:
        fail(str(exc))
    return args
