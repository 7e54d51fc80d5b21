"""Which exceptions an operator shows to the user as a plain error report."""
from .. import core


def user_error_types():
    """The exceptions that mean "this input cannot be used", reported as they are.

    core.InfermodError is the native module's class, so it only exists once that module has
    loaded; when it has not, NativeModuleError is the error to report."""
    types = [core.NativeModuleError, ValueError]
    try:
        types.append(core.InfermodError)
    except core.NativeModuleError:
        pass
    return tuple(types)
