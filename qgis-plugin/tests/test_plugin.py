"""The SwathPlan plugin in a real QGIS: processing.run on fixtures the tests
make (the CLI's harbour scene as GeoTIFF, BAG and geographic raster) and on
the Portsmouth BAG when ../shared/data is there, checked against the CLI run
directly on the same inputs."""

import glob
import json
import os
import struct
import subprocess

import pytest
from osgeo import gdal, ogr, osr

from conftest import cli_binary, set_binary, shared_data

gdal.UseExceptions()

from qgis.core import (  # noqa: E402
    QgsApplication,
    QgsCoordinateReferenceSystem,
    QgsFeature,
    QgsGeometry,
    QgsGraduatedSymbolRenderer,
    QgsPointXY,
    QgsProcessingException,
    QgsProcessingFeatureSourceDefinition,
    QgsProcessingFeedback,
    QgsProcessingUtils,
    QgsProject,
    QgsVectorLayer,
)

import processing  # noqa: E402

from swathplan import runner  # noqa: E402
from swathplan.algorithms.plan import LEG_FIELDS  # noqa: E402

pytestmark = pytest.mark.usefixtures("qgis")

RES = 0.25
BANDS = 2


class Recorder(QgsProcessingFeedback):
    """Keeps what the algorithm says; optionally cancels at a stage."""

    def __init__(self, cancel_at=None):
        super().__init__()
        self.infos, self.errors, self.stages, self.progresses = [], [], [], []
        self.cancel_at = cancel_at

    def pushInfo(self, text):
        self.infos.append(text)

    def reportError(self, text, fatal=False):
        self.errors.append(text)

    def setProgressText(self, text):
        self.stages.append(text)
        if self.cancel_at and self.cancel_at in text:
            self.cancel()

    def setProgress(self, p):
        self.progresses.append(p)
        super().setProgress(p)


def cli(*args):
    """The CLI itself, for the reference figures."""
    out = subprocess.run([cli_binary()] + [str(a) for a in args], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out


def cli_plan(dem, roi, out, *extra):
    cli("plan", "--dem", dem, "--roi", roi, "--resolution", RES, "--bands", BANDS, "--out", out,
        "--quiet", *extra)
    with open(os.path.join(out, "summary.json")) as fh:
        summary = json.load(fh)
    with open(os.path.join(out, "plan.geojson")) as fh:
        legs = json.load(fh)["features"]
    return summary, legs


def reproject_geojson(src, dst, epsg):
    """The ROI in another CRS, written by GDAL (with a crs member)."""
    gdal.VectorTranslate(dst, src, format="GeoJSON", dstSRS="EPSG:{}".format(epsg))
    return dst


def plan_params(dem, roi, **kw):
    p = {"DEM": dem, "ROI": roi, "RESOLUTION": RES, "BANDS": BANDS, "OUTPUT": "TEMPORARY_OUTPUT"}
    p.update(kw)
    return p


def no_temp_left():
    return glob.glob(os.path.join(QgsProcessingUtils.tempFolder(), "swathplan-*")) == []


def apertures(layer):
    return [f["aperture_deg"] for f in layer.getFeatures()]


@pytest.fixture(scope="session")
def harbour_utm(harbour, tmp_path_factory):
    """The harbour raster and its ROI in the raster's CRS (EPSG:25830), so
    the plugin and the CLI get identical geometry."""
    tif, roi = harbour
    d = tmp_path_factory.mktemp("roi")
    return tif, reproject_geojson(roi, str(d / "roi_25830.geojson"), 25830)


@pytest.fixture(scope="session")
def reference(harbour_utm, tmp_path_factory):
    tif, roi = harbour_utm
    return cli_plan(tif, roi, str(tmp_path_factory.mktemp("cli")))


def test_provider_and_algorithms_are_registered():
    reg = QgsApplication.processingRegistry()
    assert reg.providerById("swathplan") is not None
    for name in ("plan", "evaluate", "compare", "export"):
        alg = reg.algorithmById("swathplan:" + name)
        assert alg is not None, name
        ok, msg = alg.canExecute()
        assert ok and msg.startswith("swathplan "), msg
        assert "<li>" in alg.shortHelpString()
    assert runner.planners()[:4] == ["mdnuc", "nuc", "bf", "mdbf"]
    plan = reg.algorithmById("swathplan:plan")
    advanced = [p.name() for p in plan.parameterDefinitions() if p.flags() & p.FlagAdvanced]
    assert "FACE_FACTOR" in advanced and "DEM" not in advanced and "PLANNER" not in advanced
    assert all(p.help() for p in plan.parameterDefinitions()), "every parameter has help"


def test_plan_on_geotiff_equals_the_cli(harbour_utm, reference, tmp_path):
    tif, roi = harbour_utm
    summary, legs = reference
    fb = Recorder()
    r = processing.run(
        "swathplan:plan",
        plan_params(tif, roi, COVERAGE=str(tmp_path / "cov.tif"), SUMMARY=str(tmp_path / "s.json")),
        feedback=fb,
    )
    layer = r["OUTPUT"]
    assert layer.featureCount() == summary["legs"] == len(legs) == r["legs"]
    assert [f.name() for f in layer.fields()] == [n for n, _ in LEG_FIELDS]
    assert layer.crs().authid() == "EPSG:25830"
    assert apertures(layer) == [f["properties"]["aperture_deg"] for f in legs]
    assert len(set(apertures(layer))) >= 2, "two depth regions, two apertures"
    for key in ("coverage_pct", "sounding_coverage_pct", "path_length_m", "aperture_changes", "legs"):
        assert r[key] == summary[key], key
    assert r["regions"] == len(summary["regions"])
    # Geometry: the first vertex is the CLI's first leg start (legs.csv
    # holds it projected) within a millimetre after the WGS 84 round trip.
    first = layer.getFeature(next(layer.getFeatures()).id()).geometry().asPolyline()[0]
    wgs = legs[0]["geometry"]["coordinates"][0]
    t = osr.CoordinateTransformation(_srs(4326), _srs(25830))
    x, y, _ = t.TransformPoint(wgs[0], wgs[1])
    assert abs(first.x() - x) < 1e-3 and abs(first.y() - y) < 1e-3
    # Progress went through the stages to 100 %, monotone.
    assert any("coverage" in s for s in fb.stages) and any("mesh" in s for s in fb.stages)
    assert fb.progresses == sorted(fb.progresses) and fb.progresses[-1] == pytest.approx(100.0, abs=0.5)
    # The coverage raster is the CLI's.
    cov = gdal.Open(r["COVERAGE"])
    assert cov.RasterXSize > 0 and cov.GetRasterBand(1).GetNoDataValue() == 65535
    assert _srs_epsg(cov) == 25830
    with open(r["SUMMARY"]) as fh:
        assert json.load(fh)["legs"] == summary["legs"]
    assert no_temp_left()


def test_coverage_raster_matches_the_cli(harbour_utm, tmp_path):
    tif, roi = harbour_utm
    out = str(tmp_path / "cli")
    cli_plan(tif, roi, out)
    r = processing.run("swathplan:plan", plan_params(tif, roi, COVERAGE=str(tmp_path / "cov.tif")))
    a, b = gdal.Open(r["COVERAGE"]), gdal.Open(os.path.join(out, "coverage.tif"))
    assert (a.RasterXSize, a.RasterYSize) == (b.RasterXSize, b.RasterYSize)
    assert a.GetGeoTransform() == b.GetGeoTransform()
    assert a.ReadRaster() == b.ReadRaster(), "same pass counts"
    counts = set(struct.unpack("<{}H".format(a.RasterXSize * a.RasterYSize), a.ReadRaster()))
    assert 0 in counts and 1 in counts and 65535 in counts, "gaps, passes and outside all present"


def _srs(epsg):
    s = osr.SpatialReference()
    s.ImportFromEPSG(epsg)
    s.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    return s


def _srs_epsg(ds):
    s = ds.GetSpatialRef()
    s.AutoIdentifyEPSG()
    return int(s.GetAuthorityCode(None))
