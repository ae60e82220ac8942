"""Reading a user's text file (scenario, stance or plan) with one clear error for each way it can be unusable."""

from pathlib import Path


def read_user_text(path, error, expected):
    """The UTF-8 text of ``path``, or raise ``error`` (a ClimbError class) naming the file.

    ``expected`` says what the file should be, e.g. ``"a TOML document"``; it ends every message
    about a missing, empty, binary or unreadable file.
    """
    path = Path(path)
    if not path.exists():
        raise error(f"{path}: no such file, expected {expected}")
    if path.is_dir():
        raise error(f"{path}: is a directory, expected {expected}")
    try:
        raw = path.read_bytes()
    except OSError as failure:
        raise error(f"{path}: cannot be read ({failure.strerror}), expected {expected}") from None
    if not raw.strip():
        raise error(f"{path}: is empty, expected {expected}")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise error(f"{path}: is not UTF-8 text (a binary file?), expected {expected}") from None
    if "\x00" in text:
        raise error(f"{path}: contains NUL bytes (a binary file?), expected {expected}")
    return text
