"""Turning exceptions into messages for the page (never a traceback).

Policy: an :class:`rda_core.RDAError` is a message for the user (it names
the field and the reason).  Anything else is a bug: it is logged on the
server with its traceback and a short reference id, and the page says
"internal error (reference ...)", never that the user's input was wrong.
The app's own input checks raise :class:`InputError`, an ``RDAError``.
"""

import logging
import sys
import uuid

import rda_core as rda

LOG = logging.getLogger("rda_app")


class InputError(rda.RDAError, ValueError):
    """A field of the page holds an unusable value; the message names the field."""


#: Exceptions whose message is meant for the user.
USER_ERRORS = (rda.RDAError,)

class InternalError(Exception):
    """An unexpected failure already logged under ``reference`` (e.g. in a worker process)."""

    def __init__(self, reference, summary=""):
        super().__init__(summary or "internal error")
        self.reference = reference


def new_reference():
    """A short id quoted on the page and in the server log."""
    return uuid.uuid4().hex[:8]


def is_user_error(exc):
    """True when ``exc``'s message is meant for the user."""
    return isinstance(exc, USER_ERRORS)


def describe(field, exc):
    """``"field: reason"`` for a user error, else an internal-error message (logged with its traceback).

    Parameters
    ----------
    field : str
        What the user was editing or doing (``"Vehicle file"``, ``"PID gains"``).
    exc : Exception

    Returns
    -------
    str
    """
    if is_user_error(exc):
        return f"{field}: {exc}"
    if isinstance(exc, InternalError):
        ref = exc.reference  # the traceback is already in the log under this id
        LOG.error("internal error [%s] in %s: %s", ref, field, exc)
    else:
        ref = new_reference()
        LOG.error("internal error [%s] in %s", ref, field, exc_info=(type(exc), exc, exc.__traceback__))
    return (f"{field}: internal error (reference {ref}). This is a bug in RDA, not a problem with "
            f"your input; the details are in the server log under {ref}.")


def log_internal(where):
    """Log the exception being handled as an internal error; returns its reference id."""
    ref = new_reference()
    LOG.error("internal error [%s] in %s", ref, where, exc_info=sys.exc_info())
    return ref
