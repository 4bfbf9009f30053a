"""The exceptions dlcc raises. Every user-facing error derives from :class:`DlccError`."""


class DlccError(Exception):
    """Root of dlcc's errors; the message is one paragraph naming the problem and the fix."""


class InputError(DlccError):
    """Bad input: a malformed task or model, unknown names, unreachable or singular endpoints."""


class SolverError(DlccError):
    """The LP solver failed in a way the iteration cannot recover from."""
