"""The runway frame: x along the runway, y to its right, h up, metres, origin at the threshold.

Positions come from JSBSim's geodetic position (WGS84). Horizontal position is a local
equirectangular projection about the threshold using the WGS84 radii of curvature there
(meridian M and prime vertical N), rotated by the runway heading; over the few kilometres
of an approach this differs from a tangent plane by millimetres, and it inverts exactly.
h is height above the runway elevation along the local vertical, i.e. JSBSim's own height
above its (flat-topped) ground, so h = 0 is where JSBSim's wheels touch. JSBSim's ground is kept
at its sea level and the runway's elevation is given to the air (the standard atmosphere's
pressure and temperature there, :func:`~ae2ctl.sim.fdm.standard_air_at`): JSBSim's turbulence
takes its scales from the altitude above sea level, which is then the height above the runway.
Gravity is that of sea level (3e-4 more than at 1000 m: negligible here).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)


@dataclass(frozen=True)
class Runway:
    """A runway threshold: geodetic latitude/longitude (deg), elevation (m), heading (deg true)."""

    lat_deg: float = 13.0
    lon_deg: float = 77.6
    elevation_m: float = 0.0
    heading_deg: float = 0.0

    def __post_init__(self) -> None:
        s = math.sin(math.radians(self.lat_deg))
        w = math.sqrt(1.0 - WGS84_E2 * s * s)
        object.__setattr__(self, "_M", WGS84_A * (1.0 - WGS84_E2) / w**3 + self.elevation_m)
        object.__setattr__(self, "_N", WGS84_A / w + self.elevation_m)
        object.__setattr__(self, "_cos_lat", math.cos(math.radians(self.lat_deg)))
        object.__setattr__(self, "_ch", math.cos(math.radians(self.heading_deg)))
        object.__setattr__(self, "_sh", math.sin(math.radians(self.heading_deg)))

    def frame_constants(self) -> tuple[float, float, float, float, float, float, float]:
        """(lat0, lon0 rad, M, N cos(lat0) m/rad, cos, sin of the heading, heading rad), for inlined conversions."""
        return (math.radians(self.lat_deg), math.radians(self.lon_deg), self._M,  # type: ignore[attr-defined]
                self._N * self._cos_lat, self._ch, self._sh,  # type: ignore[attr-defined]
                math.radians(self.heading_deg))

    def to_runway(self, lat_rad: float, lon_rad: float, alt_m: float) -> tuple[float, float, float]:
        """Geodetic latitude, longitude (rad) and altitude (m) -> runway x, y, h (m)."""
        north = (lat_rad - math.radians(self.lat_deg)) * self._M  # type: ignore[attr-defined]
        east = (lon_rad - math.radians(self.lon_deg)) * self._N * self._cos_lat  # type: ignore[attr-defined]
        ch, sh = self._ch, self._sh  # type: ignore[attr-defined]
        return north * ch + east * sh, -north * sh + east * ch, alt_m - self.elevation_m

    def to_geodetic(self, x_m: float, y_m: float, h_m: float) -> tuple[float, float, float]:
        """Runway x, y, h (m) -> geodetic latitude, longitude (rad) and altitude (m)."""
        ch, sh = self._ch, self._sh  # type: ignore[attr-defined]
        north, east = x_m * ch - y_m * sh, x_m * sh + y_m * ch
        lat = math.radians(self.lat_deg) + north / self._M  # type: ignore[attr-defined]
        lon = math.radians(self.lon_deg) + east / (self._N * self._cos_lat)  # type: ignore[attr-defined]
        return lat, lon, h_m + self.elevation_m

