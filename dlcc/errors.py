"""The exceptions dlcc raises. Every user-facing error derives from :class:`DlccError`."""


class DlccError(Exception):
    """Root of dlcc's errors; the message is one paragraph naming the problem and the fix."""


class InputError(DlccError):
    """Bad input: a malformed task or model, unknown names, unreachable or singular endpoints."""


class SolverError(DlccError):
    """The LP solver failed in a way the iteration cannot recover from."""


def require_file(path, kind: str, expected: str) -> None:
    """An :class:`InputError` unless ``path`` is a file: it does not exist, or it is a folder.

    Args:
        kind: What it is, for the message ("task", "model").
        expected: What to pass instead ("a task YAML file").
    """
    from pathlib import Path

    path = Path(path)
    if path.is_file():
        return
    why = "is a folder, not a file" if path.is_dir() else "does not exist"
    raise InputError(f'{kind} file "{path}" {why}; pass the path of {expected}.')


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
