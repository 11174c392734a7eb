"""Parsing of whitespace- or comma-separated numeric tables with per-line error reports."""

import numpy as np

from ..geometry.np_se3 import orthonormality_error
from .errors import FormatError, read_text


def parse_table(
    path,
    allowed_columns: tuple[int, ...],
    *,
    comment: str | None = "#",
    delimiter: str | None = None,
    min_columns: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Read a numeric table: returns (values (N, C) float64, 1-based line numbers (N,)).

    Blank lines and ``comment`` lines are skipped. All rows must have the same number of columns,
    one of ``allowed_columns`` (or at least ``min_columns``); every value must be a finite number.
    """
    text = read_text(path)
    rows, numbers = [], []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or (comment and line.startswith(comment)):
            continue
        fields = [f for f in line.split(delimiter)] if delimiter else line.split()
        fields = [f.strip() for f in fields]
        n = len(fields)
        ok = n >= min_columns if min_columns is not None else n in allowed_columns
        if not ok:
            want = f"at least {min_columns}" if min_columns is not None else " or ".join(map(str, allowed_columns))
            hint = ""
            if delimiter is None and "," in line:
                hint = "; the numbers are separated by commas, but this format separates them by spaces (EuRoC CSV files: --format euroc)"
            elif allowed_columns == (12, 13) and n == 8:
                hint = "; 8 numbers a line look like a TUM file (t x y z qx qy qz qw): pass --format tum"
            raise FormatError(path, lineno, f"expected {want} numbers, found {n}{hint}")
        if rows and n != len(rows[0]):
            raise FormatError(path, lineno, f"{n} columns, but earlier lines have {len(rows[0])}")
        rows.append(fields)
        numbers.append(lineno)
    if not rows:
        raise FormatError(path, None, "holds no data lines")
    try:
        values = np.array(rows, dtype=np.float64)
    except ValueError:
        for fields, lineno in zip(rows, numbers):
            for col, f in enumerate(fields, start=1):
                try:
                    float(f)
                except ValueError:
                    raise FormatError(path, lineno, f"column {col}: {f!r} is not a number") from None
        raise
    bad = ~np.isfinite(values)
    if bad.any():
        i, col = np.argwhere(bad)[0]
        raise FormatError(path, int(numbers[i]), f"column {col + 1}: {rows[i][col]!r} is not finite")
    return values, np.asarray(numbers)


def check_rotations(path, R: np.ndarray, line_numbers: np.ndarray, tol: float = 1e-3) -> None:
    """Each (3, 3) must be a rotation: max |R^T R - I| <= tol and det > 0."""
    ortho = orthonormality_error(R)
    det = np.linalg.det(R)
    bad = np.flatnonzero((ortho > tol) | (det <= 0))
    if bad.size:
        i = bad[0]
        why = f"max |R^T R - I| = {ortho[i]:.3g} > {tol:g}" if ortho[i] > tol else f"det(R) = {det[i]:.3g} < 0"
        raise FormatError(path, int(line_numbers[i]), f"not a rotation: {why}")
