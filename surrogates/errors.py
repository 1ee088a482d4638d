"""Exceptions and warnings of the :mod:`surrogates` package.

Every invalid input raises :class:`SurrogateError`, a :class:`ValueError` whose message names the
argument and the rejected value (``"x = [...] is invalid: must ..."``), so that ``except ValueError``
keeps working for callers that do not know this package.

Surrogates are only valid on the domain they were fitted on: evaluating one outside it warns with
:class:`SurrogateDomainWarning` (a :class:`UserWarning`, filterable with :mod:`warnings`) or, in strict
mode, raises :class:`SurrogateDomainError`.
"""

from __future__ import annotations


class SurrogateError(ValueError):
    """Invalid input to a surrogate, design-of-experiments or sensitivity routine.

    The message names the offending argument and its value, e.g.
    ``"n = 3 is invalid: must exceed the number of coefficients p = 3"``.
    """


class SurrogateDomainError(SurrogateError):
    """A surrogate evaluated outside its validity domain with ``strict=True``."""


class SurrogateDomainWarning(UserWarning):
    """A surrogate evaluated outside its validity domain (extrapolation): the result is not backed by data."""
