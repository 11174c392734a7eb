"""One error type for every malformed input file, printed as ``path:line: what is wrong``."""

from pathlib import Path


class FormatError(ValueError):
    """A file that cannot be read as what it claims to be. ``line`` is 1-based, or None for the whole file."""

    def __init__(self, path, line: int | None, message: str):
        self.path = str(path)
        self.line = line
        self.message = message
        where = self.path if line is None else f"{self.path}:{line}"
        super().__init__(f"{where}: {message}")


def read_text(path) -> str:
    """The file's text; a missing or unreadable file is a FormatError naming it."""
    p = Path(path)
    if not p.is_file():
        raise FormatError(p, None, "no such file" if not p.exists() else "not a regular file")
    try:
        return p.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise FormatError(p, None, f"cannot be read as text ({exc})") from None
