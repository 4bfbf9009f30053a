"""The exceptions dlcc raises. Every user-facing error derives from :class:`DlccError`."""


class DlccError(Exception):
    """Root of dlcc's errors; the message is one paragraph naming the problem and the fix."""


class InputError(DlccError):
    """Bad input: a malformed task or model, unknown names, unreachable or singular endpoints."""


class SolverError(DlccError):
    """The LP solver failed in a way the iteration cannot recover from."""


def read_user_text(path, kind: str, form: str) -> str:
    """The UTF-8 text of a file the user named, or an :class:`InputError` saying why it cannot be read.

    Args:
        path: The file.
        kind: What it is, for the message ("task", "model").
        form: What it should hold ("YAML", "URDF").
    """
    from pathlib import Path

    try:
        return Path(path).read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f'{kind} file "{path}" is not UTF-8 text (byte {exc.start} cannot be read); save it as '
                         f"UTF-8 {form}.") from None
    except OSError as exc:
        raise InputError(f'cannot read {kind} file "{path}" ({exc.strerror}); pass a {form} file you can '
                         "read.") from None
