#!/usr/bin/python3
"""The DSM of umbra-make-pyramid's model, computed from its figures alone (no umbra code): a square pyramid with
sides along the local east and north at the apex's latitude and longitude, a flat top where the slope reaches
the height, on flat ground at the base height; heights above the WGS84 ellipsoid on a UTM grid (GeoTIFF).
For checking umbra's registration against GDAL (scripts/independent-rpc-shift.py).

  /usr/bin/python3 scripts/pyramid-dsm.py OUT.tif --lat 29.97917 --lon 31.13417 --base-height 75 --side 227.5 \
      --height 138.5 --slope-deg 51.84 --half-extent 300 --cell 0.25
"""
import argparse
import math

import numpy as np
from osgeo import gdal, osr

gdal.UseExceptions()


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out")
    for name in ("lat", "lon", "base-height", "side", "height", "slope-deg"):
        p.add_argument("--" + name, type=float, required=True)
    p.add_argument("--half-extent", type=float, default=300, help="metres either side of the apex")
    p.add_argument("--cell", type=float, default=0.25)
    a = p.parse_args()
    wgs = osr.SpatialReference()
    wgs.ImportFromEPSG(4326)
    wgs.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    zone = int((a.lon + 180) // 6) + 1
    utm = osr.SpatialReference()
    utm.ImportFromEPSG((32600 if a.lat >= 0 else 32700) + zone)
    utm.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    e0, n0, _ = osr.CoordinateTransformation(wgs, utm).TransformPoint(a.lon, a.lat, 0)
    x0 = math.floor((e0 - a.half_extent) / a.cell) * a.cell
    y1 = math.ceil((n0 + a.half_extent) / a.cell) * a.cell
    size = int(round(2 * a.half_extent / a.cell))
    cols, rows = np.meshgrid(np.arange(size), np.arange(size))
    east = x0 + (cols + 0.5) * a.cell
    north = y1 - (rows + 0.5) * a.cell
    pts = np.column_stack([east.ravel(), north.ravel()])
    to_geo = osr.CoordinateTransformation(utm, wgs)
    geo = np.array(to_geo.TransformPoints(pts.tolist()))
    lon, lat = geo[:, 0].reshape(east.shape), geo[:, 1].reshape(east.shape)
    # Local east and north at the apex (WGS84 radii of curvature there; metres over a few hundred metres).
    f = 1 / 298.257223563
    e2 = f * (2 - f)
    phi = math.radians(a.lat)
    w = math.sqrt(1 - e2 * math.sin(phi) ** 2)
    prime, meridian = 6378137 / w, 6378137 * (1 - e2) / w ** 3
    u = np.radians(lon - a.lon) * (prime + a.base_height) * math.cos(phi)
    v = np.radians(lat - a.lat) * (meridian + a.base_height)
    half = a.side / 2
    rise = (half - np.maximum(np.abs(u), np.abs(v))) * math.tan(math.radians(a.slope_deg))
    heights = a.base_height + np.clip(rise, 0, a.height)
    out = gdal.GetDriverByName("GTiff").Create(a.out, size, size, 1, gdal.GDT_Float32)
    out.SetGeoTransform((x0, a.cell, 0, y1, 0, -a.cell))
    out.SetProjection(utm.ExportToWkt())
    out.GetRasterBand(1).WriteArray(heights.astype(np.float32))
    out = None


if __name__ == "__main__":
    main()
