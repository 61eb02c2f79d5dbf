#!/usr/bin/python3
"""How far each satellite image lies from where its RPC puts it, relative to a reference image, measured with
GDAL alone (no umbra code): both images orthorectified onto the DSM's grid by GDAL's RPC transformer through
the DSM (gdalwarp -rpc -to RPC_DEM=...), the second ortho correlated with the first (normalised cross-correlation
over integer ground shifts, then a parabola through the peak), and the ground shift taken into the image's
pixels through the RPC's own Jacobian there (GDAL's RPC transformer again).

The reference image's shift is taken as known (s2p-pair: s2p keeps its reference image and triangulates the DSM
from it, so its RPC agrees with the DSM by construction); the result is the other image's shift in umbra's
convention: where the model's projection must move, in image pixels (x across, y down), to meet the image.

  /usr/bin/python3 scripts/independent-rpc-shift.py DSM REFERENCE.tif OTHER.tif [--shift-other DX DY] [--work DIR]
  /usr/bin/python3 scripts/independent-rpc-shift.py DSM IMAGE.tif --utc 2013-06-29T06:37:14.4Z [--shift-other DX DY]

The second form measures one image's absolute shift against the DSM itself: GDAL's hillshade of the DSM under
the sun at that time (NOAA's solar position equations, below) against the image's ortho, by the correlation of
their gradients (signed), over ground shifts. The hillshade has no cast shadows: cells the DSM shades from the
sun (a ray march towards it) are left out of both.

--shift-other moves OTHER's RPC by DX, DY pixels first (a copy, through SAMP_OFF/LINE_OFF): the estimate must
then change by -DX, -DY, which checks the signs. Needs python3-gdal and python3-numpy (Debian).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
from osgeo import gdal

gdal.UseExceptions()


def ortho(image, dsm, out, grid):
    x0, y0, x1, y1, cell, srs = grid
    subprocess.run(["gdalwarp", "-q", "-overwrite", "-rpc", "-to", "RPC_DEM=" + dsm, "-to", "RPC_DEM_MISSING_VALUE=0",
                    "-t_srs", srs, "-te", str(x0), str(y0), str(x1), str(y1), "-tr", str(cell), str(cell),
                    "-r", "cubic", "-dstnodata", "0", "-ot", "Float32", image, out], check=True)
    return gdal.Open(out).ReadAsArray().astype(np.float64)


def dsm_grid(dsm):
    d = gdal.Open(dsm)
    gt = d.GetGeoTransform()
    x0, y1, cell = gt[0], gt[3], gt[1]
    return (x0, y1 - cell * d.RasterYSize, x0 + cell * d.RasterXSize, y1, cell, d.GetProjection()), d


def ncc_surface(a, b, valid, radius):
    """NCC of b shifted by (dx, dy) cells against a, over the valid cells: b(x + dx, y + dy) vs a(x, y)."""
    h, w = a.shape
    r = radius
    core = np.zeros_like(valid)
    core[r:h - r, r:w - r] = valid[r:h - r, r:w - r]
    out = np.full((2 * r + 1, 2 * r + 1), -1.0)
    av = a[core]
    av = (av - av.mean()) / av.std()
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            shifted = np.roll(np.roll(b, -dy, axis=0), -dx, axis=1)
            m = core & np.roll(np.roll(valid, -dy, axis=0), -dx, axis=1)
            bv = shifted[m]
            aa = a[m]
            aa = (aa - aa.mean()) / aa.std()
            bv = (bv - bv.mean()) / bv.std()
            out[dy + r, dx + r] = float(np.mean(aa * bv))
    return out


def peak(surface):
    r = surface.shape[0] // 2
    iy, ix = np.unravel_index(np.argmax(surface), surface.shape)
    def parabola(m, c, p):
        d = m - 2 * c + p
        return 0.5 * (m - p) / d if d < 0 else 0.0
    fx = parabola(surface[iy, ix - 1], surface[iy, ix], surface[iy, ix + 1]) if 0 < ix < 2 * r else 0.0
    fy = parabola(surface[iy - 1, ix], surface[iy, ix], surface[iy + 1, ix]) if 0 < iy < 2 * r else 0.0
    return ix - r + fx, iy - r + fy, float(surface[iy, ix]), (0 < ix < 2 * r and 0 < iy < 2 * r)


def ground_to_pixel_jacobian(image, dsm_ds, grid):
    """d(col, row)/d(E, N) of the image's RPC at the DSM's centre, at the DSM's height there."""
    x0, y0, x1, y1, cell, srs = grid
    e, n = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    band = dsm_ds.GetRasterBand(1).ReadAsArray()
    h = float(np.nanmedian(band))
    src = gdal.Open(image)
    transformer = gdal.Transformer(src, None, ["METHOD=RPC"])
    from osgeo import osr
    utm = osr.SpatialReference(wkt=srs)
    wgs = osr.SpatialReference()
    wgs.ImportFromEPSG(4326)
    wgs.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    utm.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    to_geo = osr.CoordinateTransformation(utm, wgs)

    def pixel(e_, n_):
        lon, lat, _ = to_geo.TransformPoint(e_, n_, h)
        ok, p = transformer.TransformPoint(1, lon, lat, h)
        return np.array(p[:2])
    step = 5.0
    p0 = pixel(e, n)
    return np.column_stack([(pixel(e + step, n) - p0) / step, (pixel(e, n + step) - p0) / step])


def with_geom(image, work):
    """`image` as a VRT carrying the RPC of the OSSIM keyword list beside it (IMAGE with .geom, polynomial
    format B: RPC00B's order), re-based to the crop: the crop's corner in its product is the TIFF's origin."""
    geom = os.path.splitext(image)[0] + ".geom"
    if not os.path.exists(geom):
        return image
    keys = {}
    for line in open(geom):
        if ":" in line:
            k, v = line.split(":", 1)
            keys[k.strip()] = v.strip()
    if keys.get("polynomial_format", "B") != "B":
        sys.exit(geom + ": only polynomial_format B (RPC00B's order) is read here")
    src = gdal.Open(image)
    gt = src.GetGeoTransform()
    crop_x, crop_y = gt[0], gt[3]  # the crop's corner in its product (ModelTransformation, unit pixels)
    rpc = {"LINE_OFF": str(float(keys["line_off"]) - crop_y), "SAMP_OFF": str(float(keys["samp_off"]) - crop_x)}
    for k in ("lat_off", "lat_scale", "height_off", "height_scale", "line_scale", "samp_scale"):
        rpc[k.upper()] = keys[k]
    rpc["LONG_OFF"], rpc["LONG_SCALE"] = keys["long_off"], keys["long_scale"]
    for part in ("line_num", "line_den", "samp_num", "samp_den"):
        rpc[part.upper() + "_COEFF"] = " ".join(keys["%s_coeff_%02d" % (part, i)] for i in range(20))
    out = os.path.join(work, os.path.basename(image) + ".rpc.vrt")
    gdal.Translate(out, image, format="VRT")
    ds = gdal.Open(out, gdal.GA_Update)
    ds.SetMetadata(rpc, "RPC")
    ds = None
    return out


def shifted_copy(image, dx, dy, work):
    """A VRT of `image` whose RPC puts every point dx, dy pixels further (the model moved by +dx, +dy)."""
    out = os.path.join(work, "shifted.vrt")
    gdal.Translate(out, image, format="VRT")
    ds = gdal.Open(out, gdal.GA_Update)
    rpc = ds.GetMetadata("RPC")
    rpc["SAMP_OFF"] = str(float(rpc["SAMP_OFF"]) + dx)
    rpc["LINE_OFF"] = str(float(rpc["LINE_OFF"]) + dy)
    ds.SetMetadata(rpc, "RPC")
    ds = None
    return out


def solar_direction(utc, lat, lon):
    """Sun azimuth (degrees clockwise from north) and elevation (degrees) by NOAA's general solar position
    equations (Spencer's series for the declination and the equation of time; about 0.1 degree)."""
    import datetime
    import math
    t = datetime.datetime.fromisoformat(utc.replace("Z", "+00:00")).astimezone(datetime.timezone.utc)
    day = t.timetuple().tm_yday
    hours = t.hour + t.minute / 60 + (t.second + t.microsecond / 1e6) / 3600
    g = 2 * math.pi / 365 * (day - 1 + (hours - 12) / 24)
    eqtime = 229.18 * (0.000075 + 0.001868 * math.cos(g) - 0.032077 * math.sin(g) - 0.014615 * math.cos(2 * g)
                       - 0.040849 * math.sin(2 * g))
    decl = (0.006918 - 0.399912 * math.cos(g) + 0.070257 * math.sin(g) - 0.006758 * math.cos(2 * g)
            + 0.000907 * math.sin(2 * g) - 0.002697 * math.cos(3 * g) + 0.00148 * math.sin(3 * g))
    true_solar_minutes = hours * 60 + eqtime + 4 * lon
    hour_angle = math.radians(true_solar_minutes / 4 - 180)
    phi = math.radians(lat)
    cos_zenith = math.sin(phi) * math.sin(decl) + math.cos(phi) * math.cos(decl) * math.cos(hour_angle)
    zenith = math.acos(max(-1, min(1, cos_zenith)))
    azimuth = math.degrees(math.atan2(math.sin(hour_angle),
                                      math.cos(hour_angle) * math.sin(phi) - math.tan(decl) * math.cos(phi))) + 180
    return azimuth % 360, 90 - math.degrees(zenith)


def cast_shadow(heights, cell, azimuth, elevation):
    """Cells some other cell hides from the sun: a march towards it over the DSM (nodata as -inf)."""
    import math
    h = np.where(np.isfinite(heights), heights, -np.inf)
    de, dn = math.sin(math.radians(azimuth)), math.cos(math.radians(azimuth))
    rise = math.tan(math.radians(elevation)) * cell
    shadow = np.zeros(h.shape, bool)
    for step in range(1, 400):
        sx, sy = int(round(step * de)), int(round(-step * dn))  # columns east, rows south
        shifted = np.full(h.shape, -np.inf)
        ys = slice(max(0, -sy), h.shape[0] - max(0, sy))
        xs = slice(max(0, -sx), h.shape[1] - max(0, sx))
        yd = slice(max(0, sy), h.shape[0] - max(0, -sy))
        xd = slice(max(0, sx), h.shape[1] - max(0, -sx))
        shifted[ys, xs] = h[yd, xd]
        shadow |= shifted > h + step * rise
    return shadow


def gradient_surface(a, b, valid, radius):
    """Σ ∇a·∇b(x + d) / sqrt(Σ|∇a|² Σ|∇b(x + d)|²) over the valid cells, for every integer shift d."""
    ay, ax = np.gradient(a)
    by, bx = np.gradient(b)
    h, w = a.shape
    r = radius
    core = np.zeros_like(valid)
    core[r:h - r, r:w - r] = valid[r:h - r, r:w - r]
    ea = float(np.sum(ax[core] ** 2 + ay[core] ** 2))
    out = np.zeros((2 * r + 1, 2 * r + 1))
    ys, xs = np.nonzero(core)
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            gx, gy = bx[ys + dy, xs + dx], by[ys + dy, xs + dx]
            out[dy + r, dx + r] = float(np.sum(ax[core] * gx + ay[core] * gy)) / np.sqrt(ea * float(np.sum(gx * gx + gy * gy)))
    return out


def absolute(a, work, grid, dsm_ds, heights_given):
    heights = dsm_ds.GetRasterBand(1).ReadAsArray().astype(np.float64)
    x0, y0, x1, y1, cell, srs = grid
    lon, lat = centre_lon_lat(grid)
    azimuth, elevation = solar_direction(a.utc, lat, lon)
    shade = os.path.join(work, "hillshade.tif")
    subprocess.run(["gdaldem", "hillshade", "-q", "-az", str(azimuth), "-alt", str(elevation), "-compute_edges",
                    a.dsm, shade], check=True)
    predicted = gdal.Open(shade).ReadAsArray().astype(np.float64)
    image = a.reference if not a.shift_other else shifted_copy(a.reference, a.shift_other[0], a.shift_other[1], work)
    seen = ortho(image, a.dsm, os.path.join(work, "ortho-image.tif"), grid)
    valid = np.isfinite(heights_given) & (seen > 0) & ~cast_shadow(heights, cell, azimuth, elevation)
    # The gradients reach a cell: a cell beside left-out ground is left out too (a 3 x 3 erosion).
    eroded = valid.copy()
    for dy in range(-1, 2):
        for dx in range(-1, 2):
            eroded &= np.roll(np.roll(valid, dy, axis=0), dx, axis=1)
    return predicted, seen, eroded, azimuth, elevation


def centre_lon_lat(grid):
    from osgeo import osr
    x0, y0, x1, y1, cell, srs = grid
    utm = osr.SpatialReference(wkt=srs)
    wgs = osr.SpatialReference()
    wgs.ImportFromEPSG(4326)
    wgs.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    utm.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    lon, lat, _ = osr.CoordinateTransformation(utm, wgs).TransformPoint(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0)
    return lon, lat


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("dsm")
    p.add_argument("reference")
    p.add_argument("other", nargs="?", help="the image measured against REFERENCE (without --utc)")
    p.add_argument("--utc", help="measure REFERENCE against the DSM's shading under the sun at this time")
    p.add_argument("--shift-other", nargs=2, type=float, default=None)
    p.add_argument("--radius", type=int, default=8, help="largest ground shift tried, DSM cells")
    p.add_argument("--work", default=None)
    p.add_argument("--cell", type=float, default=None,
                   help="resample the DSM to this cell (bilinear) first: finer sampling of the correlation peak")
    a = p.parse_args()
    work = a.work or tempfile.mkdtemp(prefix="rpc-shift-")
    os.makedirs(work, exist_ok=True)
    if a.cell:
        fine = os.path.join(work, "dsm-resampled.tif")
        subprocess.run(["gdalwarp", "-q", "-overwrite", "-tr", str(a.cell), str(a.cell), "-r", "bilinear", a.dsm, fine], check=True)
        a.dsm = fine
    a.reference = with_geom(a.reference, work)
    if a.other:
        a.other = with_geom(a.other, work)
    grid, dsm_ds = dsm_grid(a.dsm)
    cell = grid[4]
    # The DSM's small holes filled (GDAL's inverse-distance fill, up to 4 cells from data) for the RPC
    # transformer and the hillshade; the cells that were holes are still left out of every comparison.
    filled = os.path.join(work, "dsm-filled.tif")
    subprocess.run(["gdal_fillnodata.py", "-q", "-md", "4", a.dsm, filled], check=True)
    heights_given = dsm_ds.GetRasterBand(1).ReadAsArray()
    a.dsm_given, a.dsm = a.dsm, filled
    dsm_ds = gdal.Open(filled)
    if a.utc:
        predicted, seen, valid, azimuth, elevation = absolute(a, work, grid, dsm_ds, heights_given)
        # The image's ortho at x + g matches the prediction at x.
        surface = gradient_surface(predicted, seen, valid, a.radius)
        measured = a.reference
    else:
        other = a.other if not a.shift_other else shifted_copy(a.other, a.shift_other[0], a.shift_other[1], work)
        ref = ortho(a.reference, a.dsm, os.path.join(work, "ortho-ref.tif"), grid)
        oth = ortho(other, a.dsm, os.path.join(work, "ortho-other.tif"), grid)
        valid = np.isfinite(heights_given) & (ref > 0) & (oth > 0)
        surface = ncc_surface(ref, oth, valid, a.radius)
        measured = other
    gx, gy, score, inside = peak(surface)
    # The measured ortho shows a point g cells further along its columns and rows (east, south) than the
    # reference (or the prediction) does. Ground displacement in metres (east, north):
    g_en = np.array([gx * cell, -gy * cell])
    jac = ground_to_pixel_jacobian(measured, dsm_ds, grid)
    # An image whose content lies s px beyond its RPC puts every point at X + J⁻¹s in its ortho: g = J⁻¹ s.
    shift = jac @ g_en
    result = {"dsm": a.dsm_given, "measured": a.reference if a.utc else a.other, "against": "the DSM's hillshade" if a.utc else a.reference,
              "shift_applied_first": a.shift_other, "ground_shift_m": {"east": float(g_en[0]), "north": float(g_en[1])},
              "score": score, "peak_inside": bool(inside), "cells": int(valid.sum()), "shift_px": [float(shift[0]), float(shift[1])]}
    if a.utc:
        result["sun"] = {"azimuth_deg": azimuth, "elevation_deg": elevation, "utc": a.utc}
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    sys.exit(main())
