"""Program arguments in OpenFOAM style, and the top-level error handling of a program.

OpenFOAM users type single-dash options: ``josephineSolver -case tutorials/damBreak -latestTime``.
`argparse` accepts abbreviations of single-dash options (``-cas`` for ``-case``) even with
``allow_abbrev=False``; here every option must be typed in full, so the command lines in scripts
and tutorials stay valid when options are added later.

Typical use::

    def main() -> int:
        args = ProgramArguments("josephineSolver", "Run the SPH solver on a case.")
        args.add_time_selection()
        opts = args.parse()
        ...

    if __name__ == "__main__":
        run_program(main, "josephineSolver")
"""

from __future__ import annotations

import argparse
import difflib
import os
import re
import shutil
import sys
import textwrap
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NoReturn

from josephine.errors import JosephineError, Terminated

_NAME = re.compile(r"-[A-Za-z][A-Za-z0-9]*\Z")
_HELP_NAMES = ("-help", "--help", "-h")


@dataclass(frozen=True)
class _Option:
    name: str
    help: str
    metavar: str | None  # None for a flag
    default: Any = None
    nargs: int = 1  # values an option takes (a list of strings when more than one)

    @property
    def dest(self) -> str:
        return self.name[1:]

    @property
    def synopsis(self) -> str:
        return self.name if self.metavar is None else f"{self.name} {self.metavar}"


def _width() -> int:
    return max(40, min(100, shutil.get_terminal_size((100, 24)).columns))


def _print_error(prog: str, message: str, *, protect: str = "") -> None:
    """Print ``<prog>: error: <message>`` on stderr as a wrapped paragraph.

    `protect` is a prefix of `message` (a ``file:line:`` location) kept on one line even if it
    holds spaces. Line breaks in `message` are kept.
    """
    protect = protect.rstrip()
    if protect and message.startswith(protect):
        message = protect.replace(" ", "\0") + message[len(protect) :]
    lines = []
    for i, paragraph in enumerate(message.split("\n")):
        text = f"{prog}: error: {paragraph}" if i == 0 else paragraph
        wrapped = textwrap.fill(
            text,
            _width(),
            subsequent_indent="    ",
            break_long_words=False,
            break_on_hyphens=False,
        )
        lines.append(wrapped or text)
    sys.stdout.flush()
    print("\n".join(lines).replace("\0", " "), file=sys.stderr)


class ProgramArguments:
    """The command-line options of one program, parsed the OpenFOAM way.

    Every program has ``-help`` and, unless made with ``case=False`` (a program that reads no
    case), ``-case DIR`` (default ``.``, must be an existing directory). Options are matched
    exactly: an abbreviated, misspelt or unknown option is an error (exit status 2) with a
    "did you mean" hint. `parse` returns an `argparse.Namespace` whose attribute names are the
    option names without the dash (``-latestTime`` -> ``latestTime``); ``case`` is a `Path`,
    option values are strings (lists of strings for ``nargs`` > 1), flags are booleans.
    """

    def __init__(self, prog: str, description: str, *, case: bool = True):
        self.prog = prog
        self.description = description
        self._options: dict[str, _Option] = {}
        self._case = case
        if case:
            self.add_option("-case", metavar="DIR", help="Case directory", default=".")

    def _add(self, option: _Option) -> None:
        if not _NAME.match(option.name) or option.name in _HELP_NAMES:
            raise ValueError(f"invalid option name {option.name!r}: expected '-name'")
        if option.name in self._options:
            raise ValueError(f"option {option.name!r} is already defined")
        self._options[option.name] = option

    def add_option(
        self, name: str, *, metavar: str, help: str, default: Any = None, nargs: int = 1
    ) -> None:
        """Add an option that takes one value, e.g. ``add_option("-fields", metavar="LIST")``,
        or `nargs` values, parsed as a list of strings (``-size NX NY``)."""
        if nargs < 1:
            raise ValueError(f"option {name!r}: nargs must be at least 1, not {nargs}")
        self._add(_Option(name, help, metavar, default, nargs))

    def add_flag(self, name: str, *, help: str) -> None:
        """Add an option without value, False unless given, e.g. ``add_flag("-parallel")``."""
        self._add(_Option(name, help, None, False))

    def add_time_selection(self) -> None:
        """Add OpenFOAM's time selection options: ``-time RANGES``, ``-latestTime``, ``-noZero``.

        Pass the parsed values to `josephine.io.timedirs.select_times`.
        """
        self.add_option(
            "-time",
            metavar="RANGES",
            help="Select times: values and inclusive ranges separated by commas, "
            "e.g. '0.1', '0.1,0.5', '0.1:0.5', ':0.5', '0.5:'",
        )
        self.add_flag("-latestTime", help="Select the latest time")
        self.add_flag("-noZero", help="Exclude the 0 time directory")

    # -- output ---------------------------------------------------------------------------------

    def usage(self) -> str:
        """The one-line usage: program name and every option."""
        parts = [f"[{o.synopsis}]" for o in self._options.values()]
        return " ".join(["Usage:", self.prog, *parts, "[-help]"])

    def format_help(self) -> str:
        """The full help text printed by ``-help``."""
        width = _width()
        rows = [(o.synopsis, o.help, o.default) for o in self._options.values()]
        rows.append(("-help", "Print this usage and exit", None))
        column = min(max(len(s) for s, _, _ in rows) + 4, 28)
        out = [f"Usage: {self.prog} [OPTIONS]", ""]
        if self.description:
            out += [textwrap.fill(self.description, width), ""]
        out.append("Options:")
        for synopsis, text, default in rows:
            if isinstance(default, list | tuple):
                default = " ".join(map(str, default))
            if default not in (None, False):
                text = f"{text} (default: {default})"
            head = f"  {synopsis}".ljust(column)
            if len(head) > column:
                out.append(head.rstrip())
                head = " " * column
            out.append(
                textwrap.fill(text, width, initial_indent=head, subsequent_indent=" " * column)
            )
        return "\n".join(out)

    def _usage_error(self, message: str) -> NoReturn:
        sys.stdout.flush()
        print(f"{self.prog}: {message}", file=sys.stderr)
        print(self.usage(), file=sys.stderr)
        sys.exit(2)

    def _suggest(self, token: str) -> str:
        """The '; did you mean ...?' hint for an unknown option, or ''."""
        names = [*self._options, "-help"]
        key = token.split("=", 1)[0].lstrip("-").lower()
        if not key:
            return ""
        prefixed = [n for n in names if n[1:].lower().startswith(key)]
        if prefixed:
            return f"; did you mean '{prefixed[0]}'?"
        by_key = {n[1:].lower(): n for n in names}
        close = difflib.get_close_matches(key, by_key, n=1, cutoff=0.6)
        return f"; did you mean '{by_key[close[0]]}'?" if close else ""

    # -- parsing --------------------------------------------------------------------------------

    def parse(self, argv: list[str] | None = None) -> argparse.Namespace:
        """Parse `argv` (default ``sys.argv[1:]``); exit on ``-help`` or on a usage error.

        Exit status 0 after ``-help``, 2 for an unknown option, a missing value or a stray
        argument, 1 when the case directory does not exist.
        """
        argv = sys.argv[1:] if argv is None else list(argv)
        values = {o.dest: o.default for o in self._options.values()}
        i = 0
        while i < len(argv):
            token = argv[i]
            if token in _HELP_NAMES:
                print(self.format_help())
                sys.exit(0)
            option = self._options.get(token)
            if option is None:
                if token.startswith("-") and len(token) > 1:
                    self._usage_error(f"unknown option '{token}'{self._suggest(token)}")
                self._usage_error(f"unexpected argument '{token}'")
            if option.metavar is None:
                values[option.dest] = True
                i += 1
                continue
            given = argv[i + 1 : i + 1 + option.nargs]
            if len(given) < option.nargs or any(
                v in self._options or v in _HELP_NAMES for v in given
            ):
                what = "a value" if option.nargs == 1 else f"{option.nargs} values"
                self._usage_error(f"option '{token}' needs {what}: {option.synopsis}")
            values[option.dest] = given[0] if option.nargs == 1 else given
            i += 1 + option.nargs
        if not self._case:
            return argparse.Namespace(**values)
        case = Path(values["case"])
        if not case.is_dir():
            problem = "does not exist" if not case.exists() else "is not a directory"
            _print_error(self.prog, f"case directory '{case}' {problem}")
            sys.exit(1)
        values["case"] = case
        return argparse.Namespace(**values)


def whole_number(value: str, option: str, minimum: int = 1) -> int:
    """The value of an option that takes a whole number of at least `minimum`; otherwise a
    JosephineError naming the option and what it found."""
    if not value.isdigit() or int(value) < minimum:
        raise JosephineError(
            f"option '{option}' expects a whole number ({minimum} or more), found '{value}'"
        )
    return int(value)


def real_number(value: str, option: str, what: str = "a number", *, positive=False) -> float:
    """The value of an option that takes a real number (`positive`: > 0); otherwise a
    JosephineError naming the option, `what` it expects and what it found."""
    try:
        number = float(value)
    except ValueError:
        number = float("nan")
    if not (number > 0.0 if positive else number == number):  # NaN fails both
        raise JosephineError(f"option '{option}' expects {what}, found '{value}'")
    return number


def _location(err: JosephineError) -> str:
    """The ``file:line:col: `` prefix of ``str(err)``, or ''."""
    if err.file is None:
        return ""
    where = str(err.file)
    if err.line is not None:
        where += f":{err.line}"
        if err.column is not None:
            where += f":{err.column}"
    return where + ": "


def run_program(main: Callable[[], int | None], prog: str) -> NoReturn:
    """Run a program's `main` and exit with its return code (None means 0).

    A `JosephineError` (a mistake the user can fix) is printed as
    ``<prog>: error: <message>`` on stderr, without traceback, exit status 1. Ctrl-C prints
    ``interrupted``, exit status 130; a `Terminated` run (SIGTERM) ``terminated``, 143. Output
    cut short by its reader (``| head -n 1``) ends the program quietly with a shell's SIGPIPE
    status, 141. Any other exception is a bug and propagates with its traceback.
    """
    try:
        code = main()
        sys.stdout.flush()  # a reader gone shows here, not in the interpreter's last flush
    except JosephineError as err:
        _print_error(prog, str(err), protect=_location(err))
        sys.exit(1)
    except KeyboardInterrupt as err:
        sys.stdout.flush()
        terminated = isinstance(err, Terminated)
        print("terminated" if terminated else "interrupted", file=sys.stderr)
        sys.exit(143 if terminated else 130)
    except BrokenPipeError:
        # The interpreter flushes stdout at exit: point it at /dev/null so that this flush
        # does not fail again (the recipe of the Python documentation, module signal).
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(141)
    sys.exit(0 if code is None else int(code))
