"""WGS84 latitude, longitude and altitude to local east-north-up metres (numpy only)."""

import numpy as np

WGS84_A = 6378137.0
WGS84_E2 = 6.69437999014e-3  # first eccentricity squared, f = 1 / 298.257223563


def geodetic_to_ecef(lat_deg: np.ndarray, lon_deg: np.ndarray, alt: np.ndarray) -> np.ndarray:
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    n = WGS84_A / np.sqrt(1 - WGS84_E2 * np.sin(lat) ** 2)
    return np.column_stack([(n + alt) * np.cos(lat) * np.cos(lon), (n + alt) * np.cos(lat) * np.sin(lon),
                            (n * (1 - WGS84_E2) + alt) * np.sin(lat)])


def geodetic_to_enu(lat_deg, lon_deg, alt, origin: tuple[float, float, float] | None = None) -> np.ndarray:
    """(N, 3) east, north, up in metres from ``origin`` (lat, lon, alt; default the first fix)."""
    lat_deg, lon_deg, alt = (np.atleast_1d(np.asarray(v, dtype=np.float64)) for v in (lat_deg, lon_deg, alt))
    lat0, lon0, alt0 = origin if origin is not None else (lat_deg[0], lon_deg[0], alt[0])
    d = geodetic_to_ecef(lat_deg, lon_deg, alt) - geodetic_to_ecef(np.array([lat0]), np.array([lon0]), np.array([alt0]))
    la, lo = np.radians(lat0), np.radians(lon0)
    R = np.array([[-np.sin(lo), np.cos(lo), 0.0],
                  [-np.sin(la) * np.cos(lo), -np.sin(la) * np.sin(lo), np.cos(la)],
                  [np.cos(la) * np.cos(lo), np.cos(la) * np.sin(lo), np.sin(la)]])
    return d @ R.T
