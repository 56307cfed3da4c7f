"""The exception hierarchy, re-exported from its ground-floor home :mod:`rq4verify.errors`.

Kept so that ``rq4verify.linear.errors`` stays importable; new code imports
:mod:`rq4verify.errors`.
"""

from rq4verify.errors import (ConfigFileError, DataFileError, InputError, Rq4VerifyError,  # noqa: F401
                              TrimError)

__all__ = ["Rq4VerifyError", "DataFileError", "InputError", "ConfigFileError", "TrimError"]
