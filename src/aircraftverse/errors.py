"""The project's exception types: every error a user can cause is an :class:`AircraftVerseError`."""

from __future__ import annotations


class AircraftVerseError(Exception):
    """Base of every user-facing error.

    Parameters
    ----------
    message
        What is wrong and what was expected.
    file
        The file the problem was found in, if any.
    path
        Where inside the file (a JSON path such as ``hub.mainSegment.motor.motorType``
        or ``entry 12``), if known.
    """

    def __init__(self, message: str, *, file: str | None = None, path: str | None = None):
        self.message = message
        self.file = None if file is None else str(file)
        self.path = path
        super().__init__(self.__str__())

    def with_file(self, file) -> "AircraftVerseError":
        """Return the same error with ``file`` filled in (if it was not set)."""
        if self.file is None:
            self.file = str(file)
            self.args = (self.__str__(),)
        return self

    def __str__(self) -> str:
        where = ""
        if self.file:
            where += f"{self.file}: "
        if self.path:
            where += f"at {self.path}: "
        return where + self.message


class CatalogError(AircraftVerseError):
    """Unknown component name or a malformed catalog file."""


class GrammarError(AircraftVerseError):
    """A design tree that does not follow the grammar (bad node type, field, value)."""


class SequenceError(GrammarError):
    """A ``design_seq.json`` sequence that cannot be parsed into a tree."""


class DesignValidationError(GrammarError):
    """A design that parses but breaks a rule (range, limit, unknown component); holds all problems."""

    def __init__(self, problems, *, file: str | None = None):
        self.problems = list(problems)
        first = self.problems[0] if self.problems else "invalid design"
        more = f" (and {len(self.problems) - 1} more)" if len(self.problems) > 1 else ""
        super().__init__(f"{first}{more}", file=file)


class NetlistError(AircraftVerseError):
    """A tree that cannot be compiled to a low-level netlist (IllegalDesign in the original)."""


class GeometryBuildError(AircraftVerseError):
    """A design whose geometry cannot be built."""


class PhysicsError(AircraftVerseError):
    """Bad flight-dynamics input (e.g. a malformed SwRI namelist)."""
