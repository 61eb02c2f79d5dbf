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


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("dsm")
    p.add_argument("reference")
    p.add_argument("other")
    p.add_argument("--shift-other", nargs=2, type=float, default=None)
    p.add_argument("--radius", type=int, default=8, help="largest ground shift tried, DSM cells")
    p.add_argument("--work", default=None)
    a = p.parse_args()
    work = a.work or tempfile.mkdtemp(prefix="rpc-shift-")
    os.makedirs(work, exist_ok=True)
    grid, dsm_ds = dsm_grid(a.dsm)
    other = a.other
    if a.shift_other:
        other = shifted_copy(other, a.shift_other[0], a.shift_other[1], work)
    ref = ortho(a.reference, a.dsm, os.path.join(work, "ortho-ref.tif"), grid)
    oth = ortho(other, a.dsm, os.path.join(work, "ortho-other.tif"), grid)
    heights = dsm_ds.GetRasterBand(1).ReadAsArray()
    valid = np.isfinite(heights) & (ref > 0) & (oth > 0)
    surface = ncc_surface(ref, oth, valid, a.radius)
    gx, gy, score, inside = peak(surface)
    cell = grid[4]
    # oth(x + g) matches ref(x): the other ortho shows a point g cells further along its columns and rows
    # (east, south) than the reference. Ground displacement in metres (east, north):
    g_en = np.array([gx * cell, -gy * cell])
    jac = ground_to_pixel_jacobian(other, dsm_ds, grid)
    # An image whose content lies s px beyond its RPC puts every point at X + J⁻¹s in its ortho: g = J⁻¹ s.
    shift = jac @ g_en
    print(json.dumps({"reference": a.reference, "other": a.other, "shift_other_applied": a.shift_other,
                      "ground_shift_m": {"east": float(g_en[0]), "north": float(g_en[1])}, "ncc": score, "peak_inside": bool(inside),
                      "valid_cells": int(valid.sum()),
                      "other_shift_px": [float(shift[0]), float(shift[1])]}, indent=2))


if __name__ == "__main__":
    sys.exit(main())
