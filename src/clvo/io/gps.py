"""GPS tracks: the Malaga data set's ``*_all-sensors_GPS.txt`` and plain ``t east north up`` rows."""

from pathlib import Path

import numpy as np

from ..geometry.geodetic import geodetic_to_enu
from ._table import parse_table
from .errors import FormatError, read_text


def read_gps_track(path) -> np.ndarray:
    """(M, 4) ``t east north up``: a Malaga GPS file (its '%' header) or plain rows of four numbers
    (what ``clvo convert`` writes as ``gps/NN.txt``)."""
    first = next((ln for ln in read_text(path).splitlines() if ln.strip()), "")
    if first.lstrip().startswith("%"):
        return read_malaga_gps(Path(path))
    values, lines = parse_table(path, (4,))
    back = np.flatnonzero(np.diff(values[:, 0]) <= 0)
    if back.size:
        raise FormatError(path, int(lines[back[0] + 1]), "time stamps must increase")
    return values


def read_malaga_gps(path: Path) -> np.ndarray:
    """(M, 4) ``t east north up`` in metres from the first fix. Columns are found by the ``%`` header's
    names: the file's own ``Local_X/Y/Z`` where present, else ``Lat``/``Lon``/``Alt`` (radians in the
    published files; degrees are recognised by their range) through WGS84."""
    header, rows, lines = None, [], []
    for lineno, raw in enumerate(read_text(path).splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("%"):
            header = [h.lower() for h in line.lstrip("%").split()]
            continue
        try:
            rows.append([float(v) for v in line.split()])
        except ValueError:
            raise FormatError(path, lineno, "not a row of numbers") from None
        if len(rows[-1]) != len(rows[0]):
            raise FormatError(path, lineno, f"{len(rows[-1])} columns, but earlier lines have {len(rows[0])}")
        lines.append(lineno)
    if header is None or not rows:
        raise FormatError(path, None, "needs a '%' header line naming its columns and at least one fix")
    v = np.array(rows)
    col = {name: i for i, name in enumerate(header[: v.shape[1]])}
    if "time" not in col:
        raise FormatError(path, None, f"header has no Time column ({' '.join(header)})")
    t = v[:, col["time"]]
    if "fix" in col:
        ok = v[:, col["fix"]] > 0
        v, t = v[ok], t[ok]
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        raise FormatError(path, int(lines[back[0] + 1]), "time stamps must increase")
    local = [next((col[k] for k in (f"local_{a}", f"local{a}") if k in col), None) for a in "xyz"]
    if all(c is not None for c in local):
        xyz = v[:, local] - v[0, local]
    elif all(k in col for k in ("lat", "lon", "alt")):
        lat, lon, alt = v[:, col["lat"]], v[:, col["lon"]], v[:, col["alt"]]
        if np.abs(lat).max() <= np.pi / 2 and np.abs(lon).max() <= np.pi:
            lat, lon = np.degrees(lat), np.degrees(lon)
        xyz = geodetic_to_enu(lat, lon, alt)
    else:
        raise FormatError(path, None, f"header names neither Local_X/Y/Z nor Lat/Lon/Alt ({' '.join(header)})")
    return np.column_stack([t, xyz])
