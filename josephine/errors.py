"""The one exception type for mistakes a user can fix (bad input, missing files), its
`AgreedError` (raised on every rank of a decomposed run together), and `Terminated`, SIGTERM
as an exception.

Programs catch `JosephineError`, print its message and exit with status 1: a user never sees
a traceback for bad input. Anything else that escapes is a bug in josephine.
"""

from __future__ import annotations


class JosephineError(Exception):
    """A user-facing error that names where the problem is and what was expected.

    Parameters
    ----------
    message: what is wrong and what was expected, as one paragraph.
    file: the file concerned (path as the user would type it), if any.
    line, column: 1-based position in that file, if known.
    keyword: the dictionary keyword concerned, if any.
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        line: int | None = None,
        column: int | None = None,
        keyword: str | None = None,
    ):
        super().__init__(message)
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        self.keyword = keyword

    def __str__(self) -> str:
        where = ""
        if self.file is not None:
            where = str(self.file)
            if self.line is not None:
                where += f":{self.line}"
                if self.column is not None:
                    where += f":{self.column}"
            where += ": "
        if self.keyword is not None and f"'{self.keyword}'" not in self.message:
            return f"{where}keyword '{self.keyword}': {self.message}"
        return f"{where}{self.message}"


class AgreedError(JosephineError):
    """An error that every rank of a decomposed run raises together, after they agreed on it
    (`josephine.parallel.communicator`): rank 0 alone reports it, and no rank is left
    waiting. In a serial run it is a JosephineError like any other."""


class Terminated(KeyboardInterrupt):
    """The run was asked to stop by SIGTERM. The solver raises it between two steps as it
    raises KeyboardInterrupt for Ctrl-C, so that both end the same way (exit status 143)."""
