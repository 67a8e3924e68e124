"""A strict parser and writer for OpenFOAM dictionary files.

The parser reads the OpenFOAM dictionary syntax (keyword/value entries ended by ``;``,
``{ }`` sub-dictionaries, ``( )`` lists, ``[ ]`` dimensions, ``//`` and ``/* */`` comments,
``#include``, ``#includeIfPresent``, ``#calc`` and ``$macro`` substitution) into a
:class:`Dictionary`, a read-only ordered mapping that remembers where every keyword was
written. It is deliberately stricter than OpenFOAM: the mistakes users make most often (a
forgotten ``;``, an unclosed bracket, a misspelt macro) are reported with file, line and
column instead of being silently swallowed.

Value model (what ``d[key]`` returns):

* one token: its value; several tokens (``nu [0 2 -1 0 0 0 0] 1e-6;``): a ``tuple``;
* ``10`` -> ``int``; ``1e-6``, ``0.5``, ``.5``, ``1.`` -> ``float``;
* words and quoted strings -> ``str``; ``true/false/yes/no/on/off`` -> ``bool``;
* ``[ ... ]`` -> :class:`Dimensions`; ``( ... )`` -> ``list``; ``{ ... }`` -> :class:`Dictionary`;
* sized lists ``3(1 2 3)`` and uniform lists ``4{0.5}`` -> ``list``; a type word before a list
  (``List<scalar>``, ``labelList``) is absorbed.

A sized list needs its size written right before the ``(`` (``3(1 2 3)``) or on the line
above it; ``(0 (1 0 0))`` with a space between is a number followed by a list, as in the
tables of OpenFOAM's ``Function1`` entries.

:func:`write_dictionary` and :func:`format_value` are the inverse: parsing what they write
gives back equal values.
"""

from __future__ import annotations

import ast
import collections
import difflib
import math
import os
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, NamedTuple

from josephine.errors import JosephineError

__all__ = [
    "Dictionary",
    "DictionaryError",
    "Dimensions",
    "Location",
    "format_value",
    "parse_file",
    "parse_string",
    "write_dictionary",
]


# ------------------------------------------------------------------------------------------
# Public value types
# ------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Location:
    """A position in a dictionary file: the path as given, 1-based line and column."""

    file: str
    line: int
    column: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


class DictionaryError(JosephineError):
    """A syntax or directive error in a dictionary file; carries file, line and column."""


@dataclass(frozen=True)
class Dimensions:
    """The dimension set ``[mass length time temperature moles current luminosity]``.

    OpenFOAM's short form with 5 exponents (no current, no luminous intensity) is accepted
    and padded with zeros, so `exponents` always holds 7 numbers. Integers stay ``int``.
    """

    exponents: tuple[float, ...]

    def __post_init__(self):
        exps = tuple(self.exponents)
        if len(exps) == 5:
            exps += (0, 0)
        if len(exps) != 7:
            raise ValueError(f"dimensions need 5 or 7 exponents, got {len(exps)}")
        for x in exps:
            if isinstance(x, bool) or not isinstance(x, (int, float)):
                raise ValueError(f"dimension exponents must be numbers, got {x!r}")
        object.__setattr__(self, "exponents", exps)

    def __str__(self) -> str:
        return "[" + " ".join(_format_number(x) for x in self.exponents) + "]"


class Dictionary(Mapping):
    """An ordered, read-only mapping of keyword to value, parsed from dictionary text.

    `name` is the file's object name for a top-level dictionary (e.g. ``controlDict``) and
    the keyword path for a sub-dictionary (e.g. ``functions/probes1``). `file` is the file
    the dictionary was read from, as given.
    """

    __slots__ = ("_name", "_file", "_where", "_parent", "_entries", "_locations", "_referenced")

    def __init__(
        self,
        name: str = "",
        file: str = "<string>",
        where: Location | None = None,
        parent: Dictionary | None = None,
    ):
        self._name = name
        self._file = file
        self._where = where if where is not None else Location(file, 1, 1)
        self._parent = parent
        self._entries: dict[str, Any] = {}
        self._locations: dict[str, Location] = {}
        self._referenced: set[str] = set()

    @property
    def name(self) -> str:
        """The object name (top level) or keyword path (sub-dictionary)."""
        return self._name

    @property
    def file(self) -> str:
        """The file this dictionary was read from, as given."""
        return self._file

    def location(self, key: str) -> Location:
        """Where keyword `key` was written (for macro or #include entries: their source)."""
        try:
            return self._locations[key]
        except KeyError:
            raise KeyError(key) from None

    def where(self) -> Location:
        """Where the dictionary opens: its ``{``, or the start of the file."""
        return self._where

    def is_macro_source(self, key: str) -> bool:
        """Whether a `$key` macro (or #calc) read this entry: a variable of the file, such as
        `H 0.6;` used as `$H`, which a strict reader then accepts as known."""
        return key in self._referenced

    def __getitem__(self, key: str) -> Any:
        return self._entries[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __contains__(self, key: object) -> bool:
        return key in self._entries

    def __repr__(self) -> str:
        return f"Dictionary({self._name!r}, {self._entries!r})"

    # -- construction (parser only) ---------------------------------------------------------
    def _set(self, key: str, value: Any, location: Location) -> None:
        """Add or override an entry; an overriding entry keeps the position of the first."""
        self._entries[key] = value
        self._locations[key] = location

    def _child_name(self, key: str) -> str:
        return key if self._parent is None else f"{self._name}/{key}"

    def _root(self) -> Dictionary:
        d = self
        while d._parent is not None:
            d = d._parent
        return d


# ------------------------------------------------------------------------------------------
# Lexer
# ------------------------------------------------------------------------------------------

_EOF, _WORD, _STRING, _NUMBER, _PUNCT, _DIRECTIVE, _MACRO = (
    "eof",
    "word",
    "string",
    "number",
    "punct",
    "directive",
    "macro",
)
_PUNCTUATION = frozenset(";{}()[]")
_TERMINATORS = frozenset(' \t\n\r\f\v;{}()[]"')
_SKIP = re.compile(r"(?:[ \t\r\n\f\v]+|//[^\n]*|/\*.*?\*/)*", re.S)
_COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
_NUMBER_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_WORD_RUN = re.compile(r'[^\s";{}\[\]()/]+')
_STRING_RE = re.compile(r'"((?:[^"\\\n]|\\[^\n])*)"')
_IDENT = re.compile(r"[A-Za-z]\w*")
_MACRO_NAME = re.compile(r'[^\s";{}\[\]()$]+')
_BOOLS = {"true": True, "false": False, "yes": True, "no": False, "on": True, "off": False}
_LIST_TYPE = re.compile(r"\w*List(?:<.*>)?|(?:Field|UList|FixedList|DynamicList|SubList)<.*>")
_DIGITS = "0123456789"


class _Tok(NamedTuple):
    """One token; tokens never span lines, so the end column is col + len(text) - 1."""

    kind: str
    value: Any
    text: str
    line: int
    col: int
    pos: int
    end: int

    @property
    def end_col(self) -> int:
        return self.col + max(len(self.text), 1) - 1


def _is_digit(ch: str) -> bool:
    return ch != "" and ch in _DIGITS


def _describe(tok: _Tok) -> str:
    if tok.kind == _EOF:
        return "end of file"
    if tok.kind == _NUMBER:
        return f"number '{tok.text}'"
    if tok.kind == _WORD:
        return f"word '{tok.text}'"
    if tok.kind == _STRING:
        return f"string {tok.text}"
    return f"'{tok.text}'"


class _Lexer:
    """Turns dictionary text into tokens on demand (so errors come in file order)."""

    def __init__(self, text: str, file: str, included: bool = False):
        self.text = text
        self.file = file
        self.included = included
        self.target: Dictionary | None = None  # for an included file: the dictionary it fills
        self.pos = 0
        self.line = 1
        self.line_start = 0
        self.last: _Tok | None = None
        self._buffer: collections.deque[_Tok] = collections.deque()

    # -- interface --------------------------------------------------------------------------
    def peek(self, k: int = 0) -> _Tok:
        while len(self._buffer) <= k:
            self._buffer.append(self._scan())
        return self._buffer[k]

    def next(self) -> _Tok:
        tok = self.peek()
        self._buffer.popleft()
        self.last = tok
        return tok

    def error(self, message: str, tok: _Tok, keyword: str | None = None) -> DictionaryError:
        return DictionaryError(
            message, file=self.file, line=tok.line, column=tok.col, keyword=keyword
        )

    def error_after(self, message: str, tok: _Tok) -> DictionaryError:
        """An error located just after `tok` (where a missing ';' would go)."""
        return DictionaryError(message, file=self.file, line=tok.line, column=tok.end_col + 1)

    def location(self, tok: _Tok) -> Location:
        return Location(self.file, tok.line, tok.col)

    def adjacent_or_next_line(self, a: _Tok, b: _Tok) -> bool:
        """True if `b` follows `a` with no gap, or with a line break between them."""
        return b.pos == a.end or "\n" in self.text[a.end : b.pos]

    # -- scanning ---------------------------------------------------------------------------
    def _advance(self, pos: int) -> None:
        newlines = self.text.count("\n", self.pos, pos)
        if newlines:
            self.line += newlines
            self.line_start = self.text.rfind("\n", self.pos, pos) + 1
        self.pos = pos

    def _fail(self, message: str, pos: int) -> DictionaryError:
        self._advance(pos)
        return DictionaryError(
            message, file=self.file, line=self.line, column=pos - self.line_start + 1
        )

    def _is_terminator(self, i: int) -> bool:
        text = self.text
        return i >= len(text) or text[i] in _TERMINATORS or text.startswith(("//", "/*"), i)

    def _word_end(self, start: int) -> int:
        """End of a word at `start`; parentheses are part of a word while balanced."""
        text, i, n = self.text, start, len(self.text)
        opens: list[int] = []
        while i < n:
            m = _WORD_RUN.match(text, i)
            if m:
                i = m.end()
                continue
            c = text[i]
            if c == "/" and not text.startswith(("//", "/*"), i):
                i += 1
            elif c == "(" and i > start:
                opens.append(i)
                i += 1
            elif c == ")" and opens:
                opens.pop()
                i += 1
            else:
                break
        return opens[0] if opens else i

    def _make(self, kind: str, value: Any, start: int, end: int) -> _Tok:
        tok = _Tok(
            kind, value, self.text[start:end], self.line, start - self.line_start + 1, start, end
        )
        self.pos = end
        return tok

    def _scan(self) -> _Tok:
        text = self.text
        self._advance(_SKIP.match(text, self.pos).end())
        p, n = self.pos, len(text)
        if p >= n:
            stripped = text.rstrip()
            line = stripped.count("\n") + 1
            col = len(stripped) - (stripped.rfind("\n") + 1) + 1
            return _Tok(_EOF, None, "", line, col, n, n)
        c = text[p]
        if text.startswith("/*", p):
            raise self._fail("unterminated comment: '/*' is never closed by '*/'", p)
        if c in _PUNCTUATION:
            return self._make(_PUNCT, c, p, p + 1)
        if c == '"':
            m = _STRING_RE.match(text, p)
            if not m:
                raise self._fail(
                    "unterminated string: the opening '\"' has no closing '\"' on its line", p
                )
            value = re.sub(r'\\(["\\])', r"\1", m.group(1))
            return self._make(_STRING, value, p, m.end())
        if c == "#":
            m = _IDENT.match(text, p + 1)
            end = m.end() if m else p + 1
            if not m or not self._is_terminator(end):
                end = max(self._word_end(p), p + 1)
                raise self._fail(f"unknown directive '{text[p:end]}'", p)
            return self._make(_DIRECTIVE, m.group(), p, end)
        if c == "$":
            if text.startswith("${", p):
                close = text.find("}", p)
                newline = text.find("\n", p)
                if close < 0 or (0 <= newline < close):
                    raise self._fail("unterminated macro: '${' has no closing '}'", p)
                name = text[p + 2 : close].strip()
                end = close + 1
            else:
                m = _MACRO_NAME.match(text, p + 1)
                name = m.group() if m else ""
                end = m.end() if m else p + 1
            if not name:
                raise self._fail("'$' must be followed by a macro name", p)
            return self._make(_MACRO, name, p, end)
        nxt = text[p + 1 : p + 2]
        if (
            _is_digit(c)
            or (c in "+-." and _is_digit(nxt))
            or (c in "+-" and nxt == "." and _is_digit(text[p + 2 : p + 3]))
        ):
            m = _NUMBER_RE.match(text, p)
            if m and self._is_terminator(m.end()):
                s = m.group()
                value = float(s) if any(ch in s for ch in ".eE") else int(s)
                return self._make(_NUMBER, value, p, m.end())
            end = max(self._word_end(p), p + 1)
            raise self._fail(f"invalid number '{text[p:end]}'", p)
        end = self._word_end(p)
        if end == p:  # a lone ')' etc. is punctuation; anything else reaching here is odd
            end = p + 1
        return self._make(_WORD, text[p:end], p, end)


# ------------------------------------------------------------------------------------------
# #calc: a safe arithmetic evaluator
# ------------------------------------------------------------------------------------------

_CALC_FUNCTIONS = {
    "sin": math.sin,
    "cos": math.cos,
    "tan": math.tan,
    "asin": math.asin,
    "acos": math.acos,
    "atan": math.atan,
    "atan2": math.atan2,
    "sinh": math.sinh,
    "cosh": math.cosh,
    "tanh": math.tanh,
    "exp": math.exp,
    "log": math.log,
    "log10": math.log10,
    "sqrt": math.sqrt,
    "pow": None,  # the guarded power below
    "abs": abs,
    "min": min,
    "max": max,
    "floor": math.floor,
    "ceil": math.ceil,
}
_CALC_CONSTANTS = {"pi": math.pi, "e": math.e}
_MAX_POWER_BITS = 4096


class _CalcError(Exception):
    """Raised inside the evaluator; turned into a DictionaryError at the directive."""


def _power(base, exponent):
    if isinstance(base, int) and isinstance(exponent, int) and exponent > 0 and abs(base) > 1:
        if exponent * math.log2(abs(base)) > _MAX_POWER_BITS:
            raise _CalcError("result too large")
    return base**exponent


_CALC_BINARY = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.FloorDiv: lambda a, b: a // b,
    ast.Mod: lambda a, b: a % b,
    ast.Pow: _power,
}
_CALC_UNARY = {ast.UAdd: lambda a: +a, ast.USub: lambda a: -a}


def _calc_eval(node: ast.AST):
    if isinstance(node, ast.Expression):
        return _calc_eval(node.body)
    if isinstance(node, ast.Constant):
        if type(node.value) in (int, float):
            return node.value
        raise _CalcError(f"the literal {node.value!r} is not allowed")
    if isinstance(node, ast.BinOp) and type(node.op) in _CALC_BINARY:
        return _CALC_BINARY[type(node.op)](_calc_eval(node.left), _calc_eval(node.right))
    if isinstance(node, ast.UnaryOp) and type(node.op) in _CALC_UNARY:
        return _CALC_UNARY[type(node.op)](_calc_eval(node.operand))
    if isinstance(node, ast.Name):
        if node.id in _CALC_CONSTANTS:
            return _CALC_CONSTANTS[node.id]
        raise _CalcError(f"the name '{node.id}' is not allowed")
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name) or node.func.id not in _CALC_FUNCTIONS:
            what = node.func.id if isinstance(node.func, ast.Name) else ast.unparse(node.func)
            raise _CalcError(f"calling '{what}' is not allowed")
        if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
            raise _CalcError(f"keyword or starred arguments to '{node.func.id}' are not allowed")
        args = [_calc_eval(a) for a in node.args]
        function = _CALC_FUNCTIONS[node.func.id] or _power
        try:
            return function(*args)
        except TypeError:
            raise _CalcError(
                f"wrong number of arguments ({len(args)}) to '{node.func.id}'"
            ) from None
    if isinstance(node, ast.BinOp):
        raise _CalcError(f"the operator '{type(node.op).__name__}' is not allowed")
    if isinstance(node, ast.Attribute):
        raise _CalcError(f"attribute access '.{node.attr}' is not allowed")
    if isinstance(node, ast.Subscript):
        raise _CalcError("subscripts are not allowed")
    if isinstance(node, ast.Lambda):
        raise _CalcError("lambda is not allowed")
    raise _CalcError(f"{type(node).__name__} expressions are not allowed")


def _calculate(expression: str):
    """Evaluate arithmetic `expression` with the whitelist above; raise _CalcError."""
    shown = expression if len(expression) <= 60 else expression[:57] + "..."
    try:
        tree = ast.parse(expression.strip(), mode="eval")
    except SyntaxError:
        raise _CalcError(f"'{shown}' is not a valid expression") from None
    except (RecursionError, MemoryError):
        raise _CalcError(f"'{shown}' is nested too deeply") from None
    try:
        value = _calc_eval(tree)
    except ZeroDivisionError:
        raise _CalcError(f"division by zero in '{shown}'") from None
    except ValueError:
        raise _CalcError(f"math domain error in '{shown}'") from None
    except OverflowError:
        raise _CalcError(f"result too large in '{shown}'") from None
    except RecursionError:
        raise _CalcError(f"'{shown}' is nested too deeply") from None
    except _CalcError as e:
        raise _CalcError(f"{e} (in '{shown}')") from None
    if isinstance(value, float) and not math.isfinite(value):
        raise _CalcError(f"'{shown}' does not give a finite number")
    return value


_CALC_MACRO = re.compile(
    r"\$(?:\{(?P<braced>[^}]*)\}|(?P<bare>(?:[:/]|(?:\.\./)+)?[A-Za-z_]\w*(?:/[A-Za-z_]\w*)*))"
)


# ------------------------------------------------------------------------------------------
# Parser
# ------------------------------------------------------------------------------------------


def _copy_value(value: Any, parent: Dictionary | None, name: str) -> Any:
    """A deep copy of a parsed value, with dictionaries re-parented under `parent`."""
    if isinstance(value, Dictionary):
        copy = Dictionary(name, value.file, value.where(), parent)
        for key, item in value._entries.items():
            copy._set(key, _copy_value(item, copy, copy._child_name(key)), value.location(key))
        return copy
    if isinstance(value, list):
        return [_copy_value(v, parent, f"{name}/{i}") for i, v in enumerate(value)]
    if isinstance(value, tuple):
        return tuple(_copy_value(v, parent, name) for v in value)
    return value


class _Parser:
    """Recursive-descent parser; one instance per top-level file (tracks the include stack)."""

    def __init__(self, include_stack: list[str]):
        self.include_stack = include_stack

    # -- dictionaries -----------------------------------------------------------------------
    def entries(self, lex: _Lexer, d: Dictionary, opener: _Tok | None) -> None:
        """Read entries into `d` up to the '}' matching `opener` (or end of file if None)."""
        while True:
            tok = lex.next()
            kind = tok.kind
            if kind in (_WORD, _STRING):
                self.entry(lex, d, tok)
            elif kind == _EOF:
                if opener is not None:
                    key = d._name.rsplit("/", 1)[-1]  # the sub-dictionary's keyword
                    raise lex.error(f"unclosed '{{' opened at line {opener.line}", tok, key)
                return
            elif kind == _PUNCT and tok.value == "}":
                if opener is None:
                    raise lex.error("unexpected '}' with no matching '{'", tok)
                return
            elif kind == _PUNCT and tok.value in ")]":
                if opener is not None:
                    raise lex.error(
                        f"'{{' opened at line {opener.line} closed by '{tok.value}'", tok
                    )
                opening = "(" if tok.value == ")" else "["
                raise lex.error(f"unexpected '{tok.value}' with no matching '{opening}'", tok)
            elif kind == _DIRECTIVE:
                self.directive_entry(lex, d, tok)
            elif kind == _MACRO:
                self.macro_entry(lex, d, tok)
            else:
                raise lex.error(f"expected a keyword, found {_describe(tok)}", tok)

    def entry(self, lex: _Lexer, d: Dictionary, ktok: _Tok) -> None:
        key = ktok.value
        nxt = lex.peek()
        if nxt.kind == _PUNCT and nxt.value == "{":
            lex.next()
            sub = Dictionary(d._child_name(key), lex.file, lex.location(nxt), d)
            self.entries(lex, sub, nxt)
            if lex.peek().kind == _PUNCT and lex.peek().value == ";":
                lex.next()  # a ';' after '}' is harmless
            if not (key == "FoamFile" and lex.included and d is lex.target):
                d._set(key, sub, lex.location(ktok))
            return
        values: list[Any] = []
        prev = ktok
        while True:
            nxt = lex.peek()
            if nxt.kind == _PUNCT and nxt.value == ";":
                lex.next()
                break
            if nxt.kind == _EOF or (nxt.kind == _PUNCT and nxt.value == "}"):
                if not values:
                    raise lex.error(f"keyword '{key}' has no value", ktok, key)
                suffix = " (end of file reached)" if nxt.kind == _EOF else ""
                raise lex.error_after(
                    f"missing ';' after '{self._snippet(lex, ktok, prev)}'?{suffix}", prev
                )
            if nxt.line > prev.line and self._starts_entry(nxt):
                raise lex.error_after(
                    f"missing ';' after '{self._snippet(lex, ktok, prev)}'?", prev
                )
            self.value(lex, d, lex.next(), values, key, d._child_name(key))
            prev = lex.last
        if not values:
            raise lex.error(f"keyword '{key}' has no value", ktok, key)
        d._set(key, values[0] if len(values) == 1 else tuple(values), lex.location(ktok))

    @staticmethod
    def _starts_entry(tok: _Tok) -> bool:
        return tok.kind == _WORD or (
            tok.kind == _DIRECTIVE and tok.value in ("include", "includeIfPresent")
        )

    @staticmethod
    def _snippet(lex: _Lexer, first: _Tok, last: _Tok, limit: int = 40) -> str:
        text = " ".join(_COMMENT.sub(" ", lex.text[first.pos : last.end]).split())
        return text if len(text) <= limit else text[: limit - 3] + "..."

    def directive_entry(self, lex: _Lexer, d: Dictionary, tok: _Tok) -> None:
        if tok.value not in ("include", "includeIfPresent"):
            if tok.value == "calc":
                raise lex.error("expected a keyword, found '#calc'", tok)
            raise self._unknown_directive(lex, tok)
        arg = lex.next()
        if arg.kind not in (_STRING, _WORD):
            raise lex.error(
                f"#{tok.value} must be followed by a quoted file name, found {_describe(arg)}",
                arg,
            )
        if lex.peek().kind == _PUNCT and lex.peek().value == ";" and lex.peek().line == arg.line:
            lex.next()
        path = os.path.normpath(os.path.join(os.path.dirname(lex.file), arg.value))
        real = os.path.realpath(path)
        if real in self.include_stack:
            chain = " -> ".join([*self.include_stack[self.include_stack.index(real) :], real])
            raise lex.error(f"#{tok.value} cycle: {chain}", tok)
        try:
            text = _read_text(path)
        except FileNotFoundError:
            if tok.value == "includeIfPresent":
                return
            raise lex.error(f"#include: cannot read file '{path}': no such file", tok) from None
        except _ReadError as e:
            raise lex.error(f"#{tok.value}: cannot read file '{path}': {e}", tok) from None
        sub_lex = _Lexer(text, path, included=True)
        sub_lex.target = d
        self.include_stack.append(real)
        try:
            self.entries(sub_lex, d, None)
        finally:
            self.include_stack.pop()

    @staticmethod
    def _unknown_directive(lex: _Lexer, tok: _Tok) -> DictionaryError:
        return lex.error(
            f"unknown directive '#{tok.value}'; known directives are "
            "#include, #includeIfPresent and #calc",
            tok,
        )

    def macro_entry(self, lex: _Lexer, d: Dictionary, tok: _Tok) -> None:
        value = self.resolve(lex, d, tok, tok.value)
        if not isinstance(value, Dictionary):
            raise lex.error(
                f"macro '{tok.text}' stands where a keyword is expected, so it must name a "
                "dictionary whose entries are merged here",
                tok,
            )
        for key, item in value._entries.items():
            d._set(key, _copy_value(item, d, d._child_name(key)), value.location(key))
        if lex.peek().kind == _PUNCT and lex.peek().value == ";":
            lex.next()

    # -- values -----------------------------------------------------------------------------
    def value(
        self, lex: _Lexer, scope: Dictionary, tok: _Tok, out: list, key: str | None, name: str
    ) -> None:
        """Parse the value starting at `tok` and append it (or a macro's tokens) to `out`."""
        kind = tok.kind
        if kind == _NUMBER:
            nxt = lex.peek()
            if (
                isinstance(tok.value, int)
                and tok.value >= 0
                and nxt.kind == _PUNCT
                and self._sized(lex, tok, nxt)
            ):
                out.append(self.sized_list(lex, scope, tok, key, name))
            else:
                out.append(tok.value)
        elif kind == _WORD:
            if _LIST_TYPE.fullmatch(tok.value) and self._list_follows(lex):
                self.value(lex, scope, lex.next(), out, key, name)
            else:
                out.append(_BOOLS.get(tok.value, tok.value))
        elif kind == _STRING:
            out.append(tok.value)
        elif kind == _PUNCT:
            if tok.value == "(":
                out.append(self.list(lex, scope, tok, key, name))
            elif tok.value == "[":
                out.append(self.dimensions(lex, tok, key))
            elif tok.value == "{":
                sub = Dictionary(name, lex.file, lex.location(tok), scope)
                self.entries(lex, sub, tok)
                out.append(sub)
            elif tok.value == ";":
                raise lex.error("unexpected ';'", tok, key)
            else:
                opening = {")": "(", "]": "[", "}": "{"}[tok.value]
                raise lex.error(f"unexpected '{tok.value}' with no matching '{opening}'", tok)
        elif kind == _MACRO:
            value = self.resolve(lex, scope, tok, tok.value, key)
            if isinstance(value, tuple):
                out.extend(_copy_value(v, scope, name) for v in value)
            else:
                out.append(_copy_value(value, scope, name))
        elif kind == _DIRECTIVE:
            if tok.value == "calc":
                out.append(self.calc(lex, scope, tok, key))
            elif tok.value in ("include", "includeIfPresent"):
                raise lex.error(
                    f"#{tok.value} must stand where a keyword is expected, not inside a value",
                    tok,
                    key,
                )
            else:
                raise self._unknown_directive(lex, tok)
        else:  # pragma: no cover - EOF is handled by the callers
            raise lex.error(f"unexpected {_describe(tok)}", tok, key)

    @staticmethod
    def _list_follows(lex: _Lexer) -> bool:
        nxt = lex.peek()
        if nxt.kind == _PUNCT and nxt.value == "(":
            return True
        if nxt.kind == _NUMBER and isinstance(nxt.value, int):
            after = lex.peek(1)
            return _Parser._sized(lex, nxt, after)
        return False

    @staticmethod
    def _sized(lex: _Lexer, size: _Tok, opener: _Tok) -> bool:
        """True if integer token `size` is the size of the list `opener` begins.

        ``3(1 2 3)`` and a size on the line above its ``(`` are sized lists; a uniform list
        ``4{0.5}`` needs the ``{`` right after the size. ``(0 (1 0 0))``, with a space on the
        same line, is a number followed by a list.
        """
        if opener.kind != _PUNCT or opener.value not in "({":
            return False
        if opener.value == "{":
            return opener.pos == size.end
        return lex.adjacent_or_next_line(size, opener)

    def list(self, lex: _Lexer, scope: Dictionary, opener: _Tok, key, name) -> list:
        items: list[Any] = []
        while True:
            tok = lex.next()
            if tok.kind == _PUNCT:
                if tok.value == ")":
                    return items
                if tok.value == ";":
                    raise lex.error(
                        f"';' inside the list opened at line {opener.line}; "
                        "list items are separated by spaces",
                        tok,
                        key,
                    )
                if tok.value in "}]":
                    raise lex.error(
                        f"'(' opened at line {opener.line} closed by '{tok.value}'", tok, key
                    )
            elif tok.kind == _EOF:
                raise lex.error(f"unclosed '(' opened at line {opener.line}", tok, key)
            self.value(lex, scope, tok, items, key, f"{name}/{len(items)}")

    def sized_list(self, lex: _Lexer, scope: Dictionary, size_tok: _Tok, key, name) -> list:
        size = size_tok.value
        opener = lex.next()
        if opener.value == "(":
            items = self.list(lex, scope, opener, key, name)
            if len(items) != size:
                raise lex.error(
                    f"list declares {size} elements but holds {len(items)}", size_tok, key
                )
            return items
        # uniform list N{value}
        tok = lex.next()
        if tok.kind == _EOF:
            raise lex.error(f"unclosed '{{' opened at line {opener.line}", tok, key)
        if tok.kind == _PUNCT and tok.value in "};)]":
            raise lex.error(
                f"uniform list '{size}{{...}}' must hold exactly one value, found {_describe(tok)}",
                tok,
                key,
            )
        held: list[Any] = []
        self.value(lex, scope, tok, held, key, name)
        close = lex.next()
        if len(held) != 1 or close.kind != _PUNCT or close.value != "}":
            raise lex.error(
                f"uniform list '{size}{{...}}' must hold exactly one value, "
                f"found {_describe(close)} after it",
                close,
                key,
            )
        return [_copy_value(held[0], scope, f"{name}/{i}") for i in range(size)]

    def dimensions(self, lex: _Lexer, opener: _Tok, key) -> Dimensions:
        exponents = []
        while True:
            tok = lex.next()
            if tok.kind == _NUMBER:
                exponents.append(tok.value)
                continue
            if tok.kind == _PUNCT and tok.value == "]":
                break
            if tok.kind == _EOF:
                raise lex.error(f"unclosed '[' opened at line {opener.line}", tok, key)
            if tok.kind == _PUNCT and tok.value in ")}":
                raise lex.error(
                    f"'[' opened at line {opener.line} closed by '{tok.value}'", tok, key
                )
            raise lex.error(
                f"dimensions [ ... ] hold exponents (numbers) only, found {_describe(tok)}",
                tok,
                key,
            )
        if len(exponents) not in (5, 7):
            raise lex.error(
                f"dimensions need 5 or 7 exponents, found {len(exponents)}", opener, key
            )
        return Dimensions(tuple(exponents))

    def calc(self, lex: _Lexer, scope: Dictionary, tok: _Tok, key):
        arg = lex.next()
        if arg.kind != _STRING:
            raise lex.error(
                f"#calc must be followed by a quoted expression, found {_describe(arg)}", arg, key
            )

        def substitute(m: re.Match) -> str:
            spec = (m.group("braced") or m.group("bare")).strip()
            value = self.resolve(lex, scope, arg, spec, key, text=m.group())
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                shown = "a dictionary" if isinstance(value, Mapping) else format_value(value)
                raise lex.error(f"#calc: macro '{m.group()}' is '{shown}', not a number", tok, key)
            return f"({value!r})"

        expression = _CALC_MACRO.sub(substitute, arg.value)
        try:
            return _calculate(expression)
        except _CalcError as e:
            raise lex.error(f"#calc: {e}", tok, key) from None

    # -- macros -----------------------------------------------------------------------------
    def resolve(
        self,
        lex: _Lexer,
        scope: Dictionary,
        tok: _Tok,
        spec: str,
        key: str | None = None,
        text: str | None = None,
    ) -> Any:
        """The value macro `spec` names, seen from `scope` (OpenFOAM scoping rules)."""
        text = text or tok.text
        if spec.startswith((":", "/")):
            d: Dictionary = scope._root()
            parts = spec.lstrip(":/").split("/")
            search_up = False
        else:
            d = scope
            parts = spec.split("/")
            while parts and parts[0] == "..":
                if d._parent is None:
                    raise lex.error(f"macro '{text}' goes above the top level", tok, key)
                d = d._parent
                parts.pop(0)
            search_up = True
        if not parts or any(p in ("", ".", "..") for p in parts):
            raise lex.error(f"malformed macro '{text}'", tok, key)
        value: Any = d
        for i, part in enumerate(parts):
            if not isinstance(value, Dictionary):
                path = "/".join(parts[:i])
                raise lex.error(
                    f"macro '{text}': '{path}' is not a dictionary, so it has no '{part}'",
                    tok,
                    key,
                )
            if i == 0 and search_up:
                found = value
                while found is not None and part not in found._entries:
                    found = found._parent
                if found is None:
                    candidates = []
                    walk: Dictionary | None = value
                    while walk is not None:
                        candidates.extend(walk._entries)
                        walk = walk._parent
                    raise self._unknown_macro(lex, tok, key, text, part, candidates)
                found._referenced.add(part)
                value = found._entries[part]
            elif part in value._entries:
                value._referenced.add(part)
                value = value._entries[part]
            else:
                raise self._unknown_macro(lex, tok, key, text, part, list(value._entries))
        return value

    @staticmethod
    def _unknown_macro(lex, tok, key, text, part, candidates) -> DictionaryError:
        close = difflib.get_close_matches(part, candidates, n=1)
        if close:
            hint = f"; did you mean '{text.replace(part, close[0], 1)}'?"
        else:
            hint = f" (no entry '{part}' is visible here)"
        return lex.error(f"unknown macro '{text}'{hint}", tok, key)


class _ReadError(Exception):
    """A file exists but cannot be read as text; the message says why."""


def _read_text(path: str) -> str:
    """The UTF-8 text of `path`; FileNotFoundError if missing, _ReadError otherwise."""
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise
    except IsADirectoryError:
        raise _ReadError("it is a directory") from None
    except PermissionError:
        raise _ReadError("permission denied") from None
    except OSError as e:
        raise _ReadError(e.strerror or str(e)) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise _ReadError(f"it is not UTF-8 text (bad byte on line {line})") from None
    return text.replace("\r\n", "\n")


def _parse(text: str, file: str, include_stack: list[str]) -> Dictionary:
    top = Dictionary("", file)
    lex = _Lexer(text, file)
    try:
        _Parser(include_stack).entries(lex, top, None)
    except RecursionError:
        raise DictionaryError(
            "brackets nested too deeply", file=file, line=lex.line, column=1
        ) from None
    header = top._entries.get("FoamFile")
    if isinstance(header, Dictionary) and isinstance(header._entries.get("object"), str):
        top._name = header._entries["object"]
    else:
        top._name = os.path.basename(file)
    return top


def parse_string(text: str, file: str = "<string>") -> Dictionary:
    """Parse dictionary `text`; `file` names it in messages and anchors relative #includes."""
    return _parse(text, file, [])


def parse_file(path: str | os.PathLike) -> Dictionary:
    """Read and parse the dictionary file at `path`.

    Raises DictionaryError (naming the file, line and column) for a missing or unreadable
    file and for every syntax problem.
    """
    file = os.fsdecode(path)
    try:
        text = _read_text(file)
    except FileNotFoundError:
        raise DictionaryError("cannot read file: no such file", file=file) from None
    except _ReadError as e:
        raise DictionaryError(f"cannot read file: {e}", file=file) from None
    return _parse(text, file, [os.path.realpath(file)])


# ------------------------------------------------------------------------------------------
# Writer
# ------------------------------------------------------------------------------------------

_BANNER = (
    "/*--------------------------------*- C++ -*----------------------------------*\\\n"
    "| josephine: weakly compressible SPH for water waves                          |\n"
    "\\*---------------------------------------------------------------------------*/\n"
)
_SEPARATOR = "// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n"
_FOOTER = "// ************************************************************************* //\n"
_INDENT = "    "
_HEADER_ORDER = ("version", "format", "arch", "class", "note", "location", "object")
_VALUE_COLUMN = 16
_INLINE_LIMIT = 72


def _format_number(x) -> str:
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    if not math.isfinite(x):
        raise ValueError(f"cannot write the non-finite number {x!r} in a dictionary")
    return repr(float(x))


@lru_cache(maxsize=4096)
def _is_bare_word(s: str) -> bool:
    """True if `s` reads back as the same word when written without quotes."""
    if not s or s in _BOOLS:
        return False
    try:
        lex = _Lexer(s, "<word>")
        tok, after = lex.next(), lex.next()
    except DictionaryError:
        return False
    return tok.kind == _WORD and tok.text == s and after.kind == _EOF


def _format_string(s: str) -> str:
    if _is_bare_word(s):
        return s
    if "\n" in s:
        raise ValueError(f"cannot write a string with a line break in a dictionary: {s!r}")
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _normalise(value: Any) -> Any:
    """numpy scalars and arrays become Python numbers and lists."""
    if hasattr(value, "dtype") and hasattr(value, "tolist") and not isinstance(value, Mapping):
        return value.tolist()
    return value


def _format(value: Any, indent: str, in_list: bool = False) -> str:
    """`value` as dictionary text; continuation lines are indented relative to `indent`."""
    value = _normalise(value)
    if isinstance(value, bool) or isinstance(value, (int, float)):
        return _format_number(value)
    if isinstance(value, str):
        return _format_string(value)
    if isinstance(value, Dimensions):
        return str(value)
    if isinstance(value, Mapping):
        lines = ["{"]
        _write_entries(value, indent + _INDENT, lines)
        lines.append(indent + "}")
        return "\n".join(lines)
    if isinstance(value, tuple) and not in_list:
        if not value:
            raise ValueError("cannot write an entry with no value (an empty tuple)")
        return " ".join(_format(v, indent, in_list=True) for v in value)
    if isinstance(value, (list, tuple)):
        items = [_format(v, indent + _INDENT, in_list=True) for v in value]
        inline = "(" + " ".join(i.strip() for i in items) + ")"
        if (
            not any(isinstance(_normalise(v), Mapping) for v in value)
            and "\n" not in inline
            and len(inline) + len(indent) <= _INLINE_LIMIT
        ):
            return inline
        body: list[str] = []
        for v, text in zip(value, items, strict=True):
            if body and _joins_previous(body[-1], v):
                body[-1] += " " + text  # keep `1 (2 3)` on one line: not a sized list
            else:
                body.append(indent + _INDENT + text)
        return "(\n" + "\n".join(body) + "\n" + indent + ")"
    raise TypeError(f"cannot write a value of type {type(value).__name__} in a dictionary")


def _joins_previous(previous_line: str, value: Any) -> bool:
    """True if a list item must share the line of the previous one: after a non-negative
    integer, a list or dictionary on the next line would read as a sized list."""
    value = _normalise(value)
    if not isinstance(value, (list, tuple, Mapping)):
        return False
    last = previous_line.rsplit(None, 1)[-1] if previous_line.strip() else ""
    return last.isdigit()


def _write_entries(d: Mapping, indent: str, lines: list[str]) -> None:
    for key, value in d.items():
        if not isinstance(key, str):
            raise TypeError(f"dictionary keywords must be strings, got {key!r}")
        kw = _format_string(key)
        value = _normalise(value)
        if isinstance(value, Mapping):
            lines.append(indent + kw)
            lines.append(indent + "{")
            _write_entries(value, indent + _INDENT, lines)
            lines.append(indent + "}")
            if not indent:
                lines.append("")
            continue
        text = _format(value, indent)
        if isinstance(value, list) and "\n" in text:
            lines.append(indent + kw)
            lines.append(indent + text + ";")
        else:
            pad = " " * max(1, _VALUE_COLUMN - len(indent) - len(kw))
            lines.append(indent + kw + pad + text + ";")


def format_value(value: Any) -> str:
    """The dictionary text for `value` (the inverse of parsing one entry's value).

    A tuple becomes several tokens (``[0 2 -1 0 0 0 0] 1e-06``); a list becomes ``( ... )``
    (a tuple nested inside a list is written as a list); a Mapping becomes a ``{ }`` block.
    """
    return _format(value, "")


def write_dictionary(d: Mapping, header: dict | None = None) -> str:
    """The full text of a dictionary file: banner, FoamFile header, then the entries of `d`.

    The header is ``version 2.0; format ascii; class dictionary;`` updated with `d`'s own
    ``FoamFile`` entry (if any) and then with `header`; ``object`` defaults to the name of
    a parsed Dictionary. Nested Mappings become ``{ }`` blocks.
    """
    fields: dict[str, Any] = {"version": 2.0, "format": "ascii", "class": "dictionary"}
    own = d.get("FoamFile")
    if isinstance(own, Mapping):
        fields.update(own)
    if header:
        fields.update(header)
    if "object" not in fields and isinstance(d, Dictionary) and d.name:
        if not d.name.startswith("<"):
            fields["object"] = d.name
    known = [k for k in _HEADER_ORDER if k in fields]
    fields = {k: fields[k] for k in known + [k for k in fields if k not in known]}
    lines = [_BANNER + "FoamFile", "{"]
    _write_entries(fields, _INDENT, lines)
    lines += ["}", _SEPARATOR]
    _write_entries({k: v for k, v in d.items() if k != "FoamFile"}, "", lines)
    if lines[-1] != "":
        lines.append("")
    lines.append("")
    return "\n".join(lines) + _FOOTER
