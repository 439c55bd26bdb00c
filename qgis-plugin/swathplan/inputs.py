"""Getting QGIS layers into the form the CLI reads.

* The depth raster goes as it is when it is a GeoTIFF the CLI decodes
  (uncompressed, Deflate or LZW) in a projected CRS with an EPSG code;
  anything else (a BAG, a compound CRS, a geographic grid, another format)
  is converted by GDAL into a temporary GeoTIFF: translated when its
  horizontal CRS is a projected EPSG one, warped (bilinear) into the local
  UTM zone otherwise.
* Vector inputs (the ROI, line plans) are read through
  ``parameterAsSource`` (so "selected features only" holds), reprojected
  with ``QgsCoordinateTransform`` into the working raster's CRS and written
  as GeoJSON with a ``crs`` member naming that EPSG code.
"""

import json
import math
import os

from osgeo import gdal
from qgis.core import (
    QgsCoordinateReferenceSystem,
    QgsCsException,
    QgsCoordinateTransform,
    QgsGeometry,
    QgsProcessingException,
    QgsWkbTypes,
)

#: Compressions the CLI's GeoTIFF reader decodes.
_CLI_COMPRESSIONS = {"NONE", "DEFLATE", "LZW"}


class WorkingRaster:
    """The raster the CLI reads: path, band, CRS, and what was done."""

    def __init__(self, path, band, epsg, note):
        self.path = path
        self.band = band
        self.epsg = epsg
        self.crs = QgsCoordinateReferenceSystem("EPSG:{}".format(epsg))
        self.note = note


def horizontal_epsg(srs):
    """The EPSG code of the projected horizontal part of ``srs`` (vertical
    part of a compound CRS stripped), or None (geographic, or no match)."""
    if srs is None:
        return None
    s = srs.Clone()
    if s.IsCompound():
        s.StripVertical()
    if not s.IsProjected():
        return None
    if s.GetAuthorityName(None) == "EPSG" and s.GetAuthorityCode(None):
        return int(s.GetAuthorityCode(None))
    for match, confidence in s.FindMatches() or []:
        if confidence >= 90 and match.GetAuthorityName(None) == "EPSG" and match.IsProjected():
            return int(match.GetAuthorityCode(None))
    return None


def utm_epsg(lon, lat):
    """WGS 84 / UTM zone of a point (326xx north, 327xx south)."""
    zone = min(60, max(1, int(math.floor((lon + 180.0) / 6.0)) + 1))
    return (32600 if lat >= 0 else 32700) + zone


def _gdal_progress(feedback):
    def cb(fraction, _msg, _data):
        feedback.setProgress(100.0 * fraction)
        return 0 if feedback.isCanceled() else 1

    return cb


def prepare_raster(layer, band, tmpdir, context, feedback):
    """The layer as a GeoTIFF the CLI reads (see the module comment)."""
    if layer is None:
        raise QgsProcessingException("DEM: no raster layer given; choose the depth raster")
    if layer.providerType() != "gdal":
        raise QgsProcessingException(
            "DEM '{}' is a {} layer; give a raster file GDAL reads (GeoTIFF, BAG, …)".format(
                layer.name(), layer.providerType()
            )
        )
    source = layer.source()
    try:
        ds = gdal.Open(source)
    except RuntimeError:  # with gdal.UseExceptions() on
        ds = None
    if ds is None:
        raise QgsProcessingException(
            "DEM '{}': GDAL cannot open {} ({}); check the file".format(layer.name(), source, gdal.GetLastErrorMsg())
        )
    if not 1 <= band <= ds.RasterCount:
        raise QgsProcessingException(
            "DEM '{}' has {} band(s); choose a band from 1 to {}".format(layer.name(), ds.RasterCount, ds.RasterCount)
        )
    srs = ds.GetSpatialRef()
    if srs is None:
        raise QgsProcessingException(
            "DEM '{}' has no CRS; assign one (Raster ▸ Projections ▸ Assign Projection) and run again".format(
                layer.name()
            )
        )
    driver = ds.GetDriver().ShortName
    compression = (ds.GetMetadata("IMAGE_STRUCTURE") or {}).get("COMPRESSION", "NONE").upper()
    epsg = horizontal_epsg(srs)
    direct = (
        driver == "GTiff"
        and compression in _CLI_COMPRESSIONS
        and epsg is not None
        and srs.GetAuthorityName(None) == "EPSG"
    )
    if direct:
        return WorkingRaster(source, band, epsg, None)
    try:
        r, epsg, note, out = _convert(layer, ds, band, epsg, srs, driver, tmpdir, context, feedback)
        why = gdal.GetLastErrorMsg()
    except RuntimeError as e:  # gdal.UseExceptions() on: a broken file raises
        r, why = None, (str(e).splitlines() or ["GDAL error"])[0]
    if feedback.isCanceled():
        raise QgsProcessingException("SwathPlan run cancelled while GDAL converted the DEM")
    if r is None:
        raise QgsProcessingException(
            "DEM '{}': GDAL could not convert it ({}); check the file or re-export it as a GeoTIFF".format(
                layer.name(), why
            )
        )
    r = None  # flush and close
    feedback.pushInfo(note)
    return WorkingRaster(out, 1, epsg, note)


def crs_member(epsg):
    """A GeoJSON 2008 ``crs`` member naming an EPSG code (read by the CLI)."""
    return {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::{}".format(epsg)}}


def write_features(source, epsg, context, path, what, geometry_type, properties=None):
    """Writes ``source``'s features (selected ones when so chosen) in
    EPSG:``epsg`` as GeoJSON; returns the number written. ``properties``
    maps a feature to its GeoJSON properties."""
    if not source.sourceCrs().isValid():
        raise QgsProcessingException(
            "{} has no valid CRS (unknown or missing); assign one (Layer Properties ▸ Source) and run again".format(
                what
            )
        )
    target = QgsCoordinateReferenceSystem("EPSG:{}".format(epsg))
    ct = QgsCoordinateTransform(source.sourceCrs(), target, context.transformContext())
    features = []
    for f in source.getFeatures():
        g = f.geometry()
        if g is None or g.isNull() or g.isEmpty():
            continue
        if QgsWkbTypes.geometryType(g.wkbType()) != geometry_type:
            continue
        g = QgsGeometry(g)
        try:
            failed = g.transform(ct) != 0
        except QgsCsException:
            failed = True
        # A wrong layer CRS (e.g. an unknown code read as WGS 84) gives
        # infinite or NaN vertices rather than an error.
        if failed or not all(math.isfinite(v.x()) and math.isfinite(v.y()) for v in g.vertices()):
            raise QgsProcessingException(
                "{}: feature {} cannot be reprojected from {} to EPSG:{}; check the layer's CRS".format(
                    what, f.id(), source.sourceCrs().authid() or "its CRS", epsg
                )
            )
        # Z/M values mean nothing to the planner.
        g.get().dropZValue()
        g.get().dropMValue()
        features.append(
            {
                "type": "Feature",
                "properties": properties(f) if properties else {},
                # Full precision: the planner's mesh snaps to the ROI, and
                # a ROI on the raster's cell edges planned differently when
                # rounded to 0.1 mm (harbour scene: 3 regions vs 2).
                "geometry": json.loads(g.asJson(17)),
            }
        )
    if not features:
        kind = QgsWkbTypes.geometryDisplayString(geometry_type).lower()
        raise QgsProcessingException(
            "{} has no {} features to use (with 'Selected features only', select at least one)".format(what, kind)
        )
    with open(path, "w", encoding="utf-8") as fh:
        json.dump({"type": "FeatureCollection", "crs": crs_member(epsg), "features": features}, fh)
    return len(features)


def _convert(layer, ds, band, epsg, srs, driver, tmpdir, context, feedback):
    """GDAL conversion of the DEM into a GeoTIFF the CLI reads; returns
    (dataset or None, EPSG code, note, output path)."""
    out = os.path.join(tmpdir, "dem.tif")
    creation = ["COMPRESS=DEFLATE", "TILED=YES"]
    feedback.setProgressText("Converting the DEM with GDAL")
    if epsg is not None:
        # Same grid, horizontal CRS by its EPSG code, the chosen band only.
        r = gdal.Translate(
            out,
            ds,
            format="GTiff",
            bandList=[band],
            outputSRS="EPSG:{}".format(epsg),
            creationOptions=creation,
            callback=_gdal_progress(feedback),
        )
        note = "DEM {} ({}) converted to a GeoTIFF in EPSG:{} for swathplan".format(layer.name(), driver, epsg)
    else:
        # Geographic (or unidentifiable) CRS: warp into the local UTM zone.
        ext = layer.extent()
        to_wgs = QgsCoordinateTransform(
            layer.crs(), QgsCoordinateReferenceSystem("EPSG:4326"), context.transformContext()
        )
        centre = to_wgs.transform(ext.center())
        epsg = utm_epsg(centre.x(), centre.y())
        vrt = gdal.Translate("/vsimem/swathplan_band.vrt", ds, format="VRT", bandList=[band])
        r = gdal.Warp(
            out,
            vrt,
            format="GTiff",
            dstSRS="EPSG:{}".format(epsg),
            resampleAlg="bilinear",
            creationOptions=creation,
            callback=_gdal_progress(feedback),
        )
        vrt = None
        gdal.Unlink("/vsimem/swathplan_band.vrt")
        note = "DEM {} ({}, {}) warped to a GeoTIFF in the local UTM zone EPSG:{} for swathplan".format(
            layer.name(), driver, srs.GetName(), epsg
        )
    return r, epsg, note, out
