"""Which exceptions an operator shows to the user as a plain error report, and their text."""
from .. import core


def user_error_types():
    """The exceptions that mean "this input cannot be used", reported as they are.

    core.InfermodError is the native module's class, so it only exists once that module has
    loaded; when it has not, NativeModuleError is the error to report. TypeError and
    OverflowError are what pybind11 raises when an argument does not convert (a number too
    large for an index): the core's input as well, so reported the same way."""
    types = [core.NativeModuleError, ValueError, TypeError, OverflowError]
    try:
        types.append(core.InfermodError)
    except core.NativeModuleError:
        pass
    return tuple(types)


def error_text(e: BaseException) -> str:
    """What to report for e: its message, or its kind when the message is empty (a report of
    just "Error: " tells the user nothing)."""
    text = str(e).strip()
    return text if text else "%s (without a message)" % type(e).__name__
