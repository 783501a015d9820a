"""Hydra's own command line behind wfmon's Typer commands: its flags, shell completion of overrides, the help.

Typer owns ``wfmon``'s commands and their options (``-q``, ``--sweep``); everything else on a command line is
Hydra's: overrides (``key=value``, ``group=option``, ``+key=value``, ``~key``) and Hydra's flags, which
:func:`split_hydra_args` picks out so that ``wfmon evaluate --cfg job seeds=3`` prints the composed config as
``python app.py --cfg job seeds=3`` would. :func:`run_hydra` hands a command line to ``@hydra.main``;
:func:`complete_override` gives the shell the config groups, options and keys, from Hydra's own completion.

Hydra's public API does the composing (``hydra.compose``, also for ``--cfg``) and the running (``@hydra.main``,
with its launchers and sweepers). Three things have no public API and are done here as narrowly as can be:

- ``@hydra.main`` reads its command line from ``sys.argv`` only, so :func:`run_hydra` sets it for the call;
- ``--info`` is ``Hydra.show_info`` (``hydra._internal``), called directly so that a bad override is one line;
- the completion candidates are ``BashCompletion._query`` (``hydra._internal``), the code behind Hydra's own
  ``--shell-completion``, whose scripts call a ``python app.py`` that wfmon's Typer commands are not.
"""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib.resources import files

from wfmon.app.user_errors import stdout_closed
from wfmon.errors import UserError

CONFIG_PACKAGE = "pkg://wfmon.conf"

_WITH_VALUE = {"--cfg": "--cfg", "-c": "--cfg", "--package": "--package", "-p": "--package"}
_ALONE = {"--resolve": "--resolve", "--hydra-help": "--hydra-help", "--shell-completion": "--shell-completion",
          "-sc": "--shell-completion"}
_INFO = {"--info", "-i"}
INFO_TOPICS = ("all", "config", "defaults", "defaults-tree", "plugins", "searchpath")
CFG_CHOICES = ("job", "hydra", "all")
SHELLS = ("bash", "zsh", "fish")


@dataclass
class HydraArgs:
    """A command line's Hydra flags (in Hydra's spelling, ready for ``@hydra.main``) and its overrides."""

    flags: list[str] = field(default_factory=list)
    overrides: list[str] = field(default_factory=list)

    @property
    def shows(self) -> bool:
        """Whether Hydra prints something (a config, its info, its help) instead of running the command."""
        return any(f in ("--cfg", "--info", "--hydra-help") for f in self.flags)

    @property
    def completion(self) -> bool:
        return "--shell-completion" in self.flags

    def value(self, flag: str) -> str | None:
        """The value given to ``flag`` (``--cfg``, ``--package``, ``--info``); None if it is not there."""
        return self.flags[self.flags.index(flag) + 1] if flag in self.flags else None


def split_hydra_args(args: list[str]) -> HydraArgs:
    """Split Hydra's flags from the overrides; a one-line :class:`UserError` for an unknown option or a bad value."""
    out = HydraArgs()
    words = list(args)
    while words:
        word = words.pop(0)
        name, eq, inline = word.partition("=") if word.startswith("--") else (word, "", "")
        if name in _WITH_VALUE:
            value = inline if eq else (words.pop(0) if words and not words[0].startswith("-") else None)
            if value is None:
                raise UserError(f"{name} needs a value" + (f": one of {', '.join(CFG_CHOICES)}"
                                                           if _WITH_VALUE[name] == "--cfg" else ""))
            if _WITH_VALUE[name] == "--cfg" and value not in CFG_CHOICES:
                raise UserError(f"{name} {value!r}: choose one of {', '.join(CFG_CHOICES)}")
            out.flags += [_WITH_VALUE[name], value]
        elif name in _INFO:
            value = inline if eq else (words.pop(0) if words and words[0] in INFO_TOPICS else "all")
            if value not in INFO_TOPICS:
                raise UserError(f"{name} {value!r}: choose one of {', '.join(INFO_TOPICS)}")
            out.flags += ["--info", value]
        elif word in _ALONE:
            out.flags.append(_ALONE[word])
        elif word in ("-m", "--multirun"):  # wfmon evaluate's own option: here, on another command
            raise UserError(f"{word}: only `wfmon evaluate` and `wfmon train` sweep; run this command once per "
                            "config")
        elif word.startswith("-"):
            raise UserError(f"unknown option {word!r}; config overrides look like key=value "
                            "(Hydra's flags: --cfg, --package, --resolve, --info, --shell-completion)")
        else:
            check_override(word, words[0] if words else None)
            out.overrides.append(word)
    if ("--package" in out.flags or "--resolve" in out.flags) and "--cfg" not in out.flags:
        raise UserError("--package and --resolve only go with --cfg job|hydra|all")
    return out


def check_override(word: str, following: str | None) -> None:
    """Raise a one-line :class:`UserError` for a word that is not a Hydra override, answered with the
    ``key=value`` form it meant: ``seeds:2``, or ``seeds 2`` (``following``: the next word). ``~key`` deletes a
    key and needs no value."""
    if "=" in word or word.startswith("~"):
        return
    key, colon, value = word.partition(":")
    if colon and key and value and "//" not in value:
        raise UserError(f"{word!r} is not an override: write {key}={value} (Hydra's key=value)")
    if following is not None and "=" not in following and not following.startswith("-"):
        raise UserError(f"'{word} {following}' is not an override: write {word}={following} (Hydra's key=value)")
    raise UserError(f"{word!r} is not an override: write {word}=VALUE (Hydra's key=value; ~{word} removes it)")


def run_hydra(task: Callable, args: list[str], multirun: bool) -> None:
    """Call ``task`` as a ``@hydra.main`` app with ``args`` (flags and overrides) as its command line."""
    import hydra

    from wfmon.compose.config import did_you_mean, register_schemas

    register_schemas()
    main_fn = hydra.main(version_base="1.3", config_path=CONFIG_PACKAGE, config_name="config")(task)
    saved, full_error = sys.argv, os.environ.get("HYDRA_FULL_ERROR")
    sys.argv = ["wfmon", *(["--multirun"] if multirun else []), *args]
    # Hydra prints any exception as a traceback and exits 1; raised instead, an OSError (a full disk while Hydra
    # writes a job's .hydra files) reaches the command's one-line report, and a bug keeps its whole traceback.
    os.environ["HYDRA_FULL_ERROR"] = "1"
    try:
        main_fn()
    except Exception as exc:  # Hydra's and OmegaConf's own errors (a bad hydra.* override) stay one line
        from hydra.errors import HydraException
        from omegaconf.errors import OmegaConfBaseException

        if isinstance(exc, (HydraException, OmegaConfBaseException)):
            raise UserError(did_you_mean(" ".join(str(exc).split()) or type(exc).__name__)) from None
        raise
    finally:
        sys.argv = saved
        if full_error is None:
            os.environ.pop("HYDRA_FULL_ERROR", None)
        else:
            os.environ["HYDRA_FULL_ERROR"] = full_error


def show(args: HydraArgs) -> None:
    """Print what ``args.flags`` ask for (``--cfg``, ``--info``, ``--hydra-help``) as Hydra prints it; nothing runs.

    ``--cfg`` composes through Hydra's public API (``hydra.compose`` with the ``hydra`` node), here rather than
    under ``@hydra.main`` so that a failure (a key ``--package`` does not find, an interpolation ``--resolve``
    cannot resolve) is one line, not a traceback; ``--cfg hydra --resolve`` resolves the whole config before it
    picks the ``hydra`` node, so that ``hydra.run.dir: ${evaluate.dir}`` resolves (plain Hydra fails on it).
    ``--info`` has no public API: it calls ``Hydra.show_info``, with the same one-line errors."""
    if "--hydra-help" in args.flags:  # Hydra prints its help and exits (SystemExit 0)
        run_hydra(_never_called, ["--hydra-help", *args.overrides], multirun=False)
        return
    root = logging.getLogger()
    saved = root.handlers[:], root.level, logging.raiseExceptions  # --info sets up its own stdout logging
    try:
        if "--info" in args.flags:  # through Hydra's own logging: a closed stdout is dropped, not traced
            logging.raiseExceptions = False
            _show_info(args.value("--info"), args.overrides)
        else:
            _show_cfg(args.overrides, args.value("--cfg"), args.value("--package"), "--resolve" in args.flags)
    except Exception as exc:
        if isinstance(exc, UserError) or isinstance(exc, BrokenPipeError) and stdout_closed():
            raise  # a closed stdout ends the command line quietly (wfmon.cli.main)
        raise UserError(f"{' '.join(args.flags)}: {type(exc).__name__}: {exc}") from None
    finally:
        root.handlers[:] = saved[0]
        root.setLevel(saved[1])
        logging.raiseExceptions = saved[2]


def _show_info(topic: str, overrides: list[str]) -> None:
    from hydra._internal.hydra import Hydra
    from hydra._internal.utils import create_config_search_path
    from hydra.core.global_hydra import GlobalHydra

    from wfmon.compose.config import register_schemas

    register_schemas()
    GlobalHydra.instance().clear()
    try:
        hydra = Hydra.create_main_hydra2(task_name="wfmon",
                                         config_search_path=create_config_search_path(CONFIG_PACKAGE))
        hydra.show_info(topic, "config", overrides)
    finally:
        GlobalHydra.instance().clear()


def _show_cfg(overrides: list[str], part: str, package: str | None, resolve: bool) -> None:
    from hydra import compose, initialize_config_module
    from hydra.core.hydra_config import HydraConfig
    from omegaconf import Container, OmegaConf, open_dict

    from wfmon.compose.config import CONFIG_MODULE, register_schemas

    register_schemas()
    with initialize_config_module(CONFIG_MODULE, version_base="1.3", job_name="wfmon"):
        cfg = compose("config", overrides=overrides, return_hydra_config=True)
    HydraConfig.instance().set_config(cfg)  # ${hydra:...} resolves
    OmegaConf.set_readonly(cfg.hydra, None)
    if resolve:
        OmegaConf.set_readonly(cfg, False)
        cfg.hydra.runtime.output_dir = cfg.hydra.run.dir  # where the run would write; unset until it runs
        OmegaConf.resolve(cfg)
    if part == "job":
        with open_dict(cfg):
            del cfg["hydra"]
    elif part == "hydra":  # as Hydra's get_sanitized_hydra_cfg: without the help texts
        cfg = OmegaConf.create({"hydra": {k: v for k, v in cfg.hydra.items() if k not in ("help", "hydra_help")}})
    picked = cfg if package in (None, "_global_") else OmegaConf.select(cfg, package)
    if picked is None:
        raise UserError(f"--package {package}: no such key in the {part} config")
    if not isinstance(picked, Container):
        print(picked)
        return
    if package not in (None, "_global_"):
        print(f"# @package {package}")
    sys.stdout.write(OmegaConf.to_yaml(picked))


def _never_called(cfg) -> None:  # pragma: no cover - Hydra shows its help and exits before it calls the task
    raise AssertionError("a --hydra-help command line ran its task")


# --- shell completion -------------------------------------------------------------------------------------------

COMPLETE_VAR = "_WFMON_COMPLETE"


def completion_script(overrides: list[str]) -> str:
    """``-sc install=SHELL`` / ``-sc uninstall=SHELL``: the script to ``eval`` (Hydra's spelling, Typer's script)."""
    actions = [o.partition("=") for o in overrides]
    if len(actions) != 1 or actions[0][0] not in ("install", "uninstall") or actions[0][2] not in SHELLS:
        raise UserError(f"--shell-completion takes install=SHELL or uninstall=SHELL, SHELL one of {', '.join(SHELLS)}"
                        f" (got {' '.join(overrides) or 'nothing'})")
    action, _, shell = actions[0]
    if action == "uninstall":
        return {"bash": "complete -r wfmon", "zsh": "compdef -d wfmon", "fish": "complete -c wfmon -e"}[shell]
    from typer._completion_shared import get_completion_script

    keep_equals_in_bash_words()  # as wfmon.cli.main does at import, for a caller that did not import it
    return get_completion_script(prog_name="wfmon", complete_var=COMPLETE_VAR, shell=shell)


def keep_equals_in_bash_words() -> None:
    """Bash splits words at ``=``, so an override ``controller=heu`` would reach the completer as three words.
    Typer's bash script (``wfmon --install-completion``, ``-sc install=bash``) then takes ``=`` out of
    ``COMP_WORDBREAKS``, as Hydra's own bash script does. A Typer without that template keeps its own script."""
    try:
        from typer import _completion_shared as shared

        script = shared.COMPLETION_SCRIPT_BASH
        if "COMP_WORDBREAKS" not in script:
            shared._completion_scripts["bash"] = script.rstrip() + "\nCOMP_WORDBREAKS=${COMP_WORDBREAKS//=}\n"
    except (ImportError, AttributeError, KeyError, TypeError):
        pass


def complete_override(ctx, incomplete: str) -> list[str]:
    """The shell's candidates for the word being typed: config keys, groups and their options, as Hydra gives them
    (``controller=re`` -> ``controller=receding_horizon``, ``fire.`` -> ``fire.size=`` ...)."""
    try:
        from hydra._internal.config_loader_impl import ConfigLoaderImpl
        from hydra._internal.core_plugins.bash_completion import BashCompletion
        from hydra._internal.utils import create_config_search_path

        from wfmon.compose.config import register_schemas

        register_schemas()
        loader = ConfigLoaderImpl(config_search_path=create_config_search_path(CONFIG_PACKAGE))
        before = [w for w in (ctx.params.get("overrides") or []) if "=" in w and not w.startswith("-")]
        return BashCompletion(loader)._query(config_name="config", line=" ".join([*before, incomplete]))
    except Exception:  # a shell's Tab must never print a traceback into the command line
        return []


# --- help --------------------------------------------------------------------------------------------------------

def config_groups() -> dict[str, list[str]]:
    """Each config group of ``conf/`` and its options (file names), read from the package without Hydra."""
    groups = sorted((d for d in files("wfmon.conf").iterdir() if d.is_dir() and d.name not in ("hydra", "__pycache__")),
                    key=lambda d: d.name)
    return {d.name: sorted(f.name.removesuffix(".yaml") for f in d.iterdir() if f.name.endswith(".yaml"))
            for d in groups}


def overrides_help(examples: tuple[str, ...], keys: str = "", output: str = "") -> str:
    """The epilog of a command that takes overrides: its everyday keys, where its output goes, the syntax, the
    groups with their options, and examples."""
    groups = "\n".join(f"  {name:<11} {' | '.join(options)}" for name, options in config_groups().items())
    return (
        (f"Everyday keys: {keys}\n\n" if keys else "")
        + (f"Output: {output}\n\n" if output else "")
        + "Overrides (Hydra's syntax): key=value (seed=3, fire.wind_max=0.5), group=option (controller=heuristic), "
        "+key=value adds a key, ~key removes one. Hydra's flags: --cfg job|hydra|all [--package P] [--resolve] "
        "prints the composed config and runs nothing; --info TOPIC; --hydra-help; "
        "--shell-completion install=bash|zsh|fish.\n\n"
        f"Config groups and their options:\n{groups}\n\n"
        "Examples:\n" + "\n".join(f"  {example}" for example in examples)
    )
