"""The project's exception hierarchy (built-in bases, so callers may catch either).

Every error a user can cause subclasses :class:`Rq4VerifyError`; the CLI turns
it into a one-line message and exit code 2. Messages say what was expected and
how to fix it.
"""


class Rq4VerifyError(Exception):
    """Base class of the errors a user can cause (bad data, bad input, no trim)."""


class _FieldLocated:
    """Mixin: a message prefixed with the file path and the offending field."""

    def __init__(self, message: str, field_name: str | None = None, path: str | None = None):
        self.field_name = field_name
        self.path = path
        where = f"{path}: " if path else ""
        what = f"field '{field_name}': " if field_name else ""
        super().__init__(f"{where}{what}{message}")


class DataFileError(_FieldLocated, Rq4VerifyError, ValueError):
    """An aircraft data file is missing, malformed or physically implausible.

    Parameters
    ----------
    message : str
        What is wrong and how to fix it.
    field_name : str, optional
        The dotted field of the file (``"mass.Ixx_kg_m2"``), put before the message.
    path : str, optional
        The file, put first.

    Examples
    --------
    >>> from rq4verify import DataFileError
    >>> str(DataFileError("must be positive", field_name="mass.mass_kg", path="my.toml"))
    "my.toml: field 'mass.mass_kg': must be positive"
    """


class InputError(Rq4VerifyError, ValueError):
    """A command-line or API argument is out of range or inconsistent."""


class ConfigFileError(_FieldLocated, InputError):
    """A configuration file (batch cases, tolerances) names a bad field; says which and where.

    Parameters
    ----------
    message : str
        What is wrong and how to fix it.
    field_name : str, optional
        The dotted key of the file (``"cases.0.condition"``), put before the message.
    path : str, optional
        The file, put first.
    """



class TrimError(Rq4VerifyError, RuntimeError):
    """No level-flight trim exists (or the solver did not converge) at a condition."""
