#!/usr/bin/env python3
"""Independent safety check of an exported plan: resamples every leg of a
plan.geojson (WGS 84) on the DEM with GDAL and numpy, bilinear between cell
centres (nearest cell where a corner has no data, as the core), every
quarter cell, and counts samples over land / no data, over water shallower
than --min-depth, and inside --avoid polygons. Exit 1 when any is found.

    tests/tools/resample_check.py DEM plan.geojson --min-depth 2 [--avoid F.wkt] [--elevation]
"""
import argparse, json, math, sys
import numpy as np
from osgeo import gdal, ogr, osr

ap = argparse.ArgumentParser()
ap.add_argument("dem"); ap.add_argument("plan")
ap.add_argument("--min-depth", type=float, default=0.0)
ap.add_argument("--avoid", action="append", default=[])
ap.add_argument("--elevation", action="store_true", help="raster holds elevation (positive up)")
a = ap.parse_args()

ds = gdal.Open(a.dem)
band = ds.GetRasterBand(1)
z = band.ReadAsArray().astype(np.float64)
nd = band.GetNoDataValue()
if nd is not None:
    z[z == nd] = np.nan
d = -z if a.elevation else z
x0, dx, _, y0, _, dy = ds.GetGeoTransform()
srs = osr.SpatialReference(wkt=ds.GetProjection())
wgs = osr.SpatialReference(); wgs.ImportFromEPSG(4326)
for s in (srs, wgs):
    s.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
to_dem = osr.CoordinateTransformation(wgs, srs)
h, w = d.shape

def sample(x, y):
    gx, gy = (x - x0) / dx - 0.5, (y - y0) / dy - 0.5
    if not (gx > -0.5 and gy > -0.5 and gx < w - 0.5 and gy < h - 0.5):
        return None
    c0 = min(max(int(math.floor(gx)), 0), max(w - 2, 0)); r0 = min(max(int(math.floor(gy)), 0), max(h - 2, 0))
    c1, r1 = min(c0 + 1, w - 1), min(r0 + 1, h - 1)
    fx, fy = min(max(gx - c0, 0), 1), min(max(gy - r0, 0), 1)
    q = [d[r0, c0], d[r0, c1], d[r1, c0], d[r1, c1]]
    if all(np.isfinite(q)):
        return (q[0] * (1 - fx) + q[1] * fx) * (1 - fy) + (q[2] * (1 - fx) + q[3] * fx) * fy
    v = d[min(max(int(round(gy)), 0), h - 1), min(max(int(round(gx)), 0), w - 1)]
    return v if np.isfinite(v) else None

avoid = []
for f in a.avoid:
    g = ogr.CreateGeometryFromWkt(open(f).read())
    avoid.append(g)

step = 0.25 * min(abs(dx), abs(dy))
n = land = shallow = inside = 0
worst = math.inf
bad = []
for feat in json.load(open(a.plan))["features"]:
    leg = feat["properties"].get("leg_id")
    pts = [to_dem.TransformPoint(lon, lat)[:2] for lon, lat in feat["geometry"]["coordinates"]]
    for (ax, ay), (bx, by) in zip(pts, pts[1:]):
        k = max(1, math.ceil(math.hypot(bx - ax, by - ay) / step))
        for i in range(k + 1):
            t = i / k
            x, y = ax + t * (bx - ax), ay + t * (by - ay)
            n += 1
            v = sample(x, y)
            if v is None:
                land += 1
                bad.append((leg, "land", round(x, 3), round(y, 3)))
                continue
            worst = min(worst, v)
            if v < a.min_depth - 1e-3:
                shallow += 1
                bad.append((leg, round(v, 3), round(x, 3), round(y, 3)))
            if avoid:
                p = ogr.Geometry(ogr.wkbPoint); p.AddPoint_2D(x, y)
                if any(g.Contains(p) for g in avoid):
                    inside += 1
print(json.dumps({"samples": n, "land_or_nodata": land, "shallower": shallow, "in_avoid": inside,
                  "min_depth_m": round(worst, 3), "step_m": step, "first_bad": bad[:8]}))
sys.exit(1 if land or shallow or inside else 0)
