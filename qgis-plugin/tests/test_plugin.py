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
    QgsCategorizedSymbolRenderer,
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
from swathplan import style  # noqa: E402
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
    summary = cli_plan_with(dem, roi, out, "--bands", BANDS, *extra)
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


def failure(params, alg="swathplan:plan", feedback=None):
    """The message of the QgsProcessingException a run raises."""
    with pytest.raises(QgsProcessingException) as e:
        processing.run(alg, params, feedback=feedback or Recorder())
    return str(e.value)


def no_temp_left():
    return glob.glob(os.path.join(QgsProcessingUtils.tempFolder(), "swathplan-*")) == []


def as_layer(result):
    """A layer result: processing.run hands file outputs back as paths."""
    return result if isinstance(result, QgsVectorLayer) else QgsVectorLayer(result, "result", "ogr")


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
    # The menu keeps the order earlier plugin versions had (saved models
    # store the index).
    assert runner.planners() == ["mdnuc", "nuc", "bf", "mdbf", "mdnuc+", "adaptive"]
    plan = reg.algorithmById("swathplan:plan")
    # Labels in the menu, the binary's default chosen, descriptions in the help.
    caps = runner.capabilities()
    infos = runner.planner_infos()
    p = plan.parameterDefinition("PLANNER")
    assert p.options() == [x["label"] for x in infos]
    assert infos[p.defaultValue()]["name"] == caps["defaults"]["planner"] == "mdnuc"
    assert all(x["description"] in p.help() for x in caps["planners"])
    # Every planner the CLI has, adaptive included, has its label and its
    # description in the help, and the name scripts give it.
    for x in caps["planners"]:
        assert x["label"] and x["description"], x
        assert "<i>{}</i>: {}".format(x["label"], x["description"]) in p.help(), x["name"]
        assert "{} = {}".format(x["name"], runner.planners().index(x["name"])) in p.help(), x["name"]
    assert plan.parameterDefinition("RESOLUTION").defaultValue() == caps["defaults"]["resolution_m"]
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
    for key in ("coverage_pct", "sounding_coverage_pct", "path_length_m", "path_lower_bound_m", "path_over_lower_bound",
                "aperture_changes", "legs"):
        assert r[key] == summary[key], key
    assert 0 < r["path_lower_bound_m"] and abs(r["path_over_lower_bound"] - r["path_length_m"] / r["path_lower_bound_m"]) < 0.0011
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


def test_output_is_styled_by_aperture_when_loaded(harbour_utm, tmp_path):
    tif, roi = harbour_utm
    project = QgsProject.instance()
    project.clear()
    r = processing.runAndLoadResults("swathplan:plan", plan_params(tif, roi, COVERAGE="TEMPORARY_OUTPUT"))
    lines = [l for l in project.mapLayers().values() if isinstance(l, QgsVectorLayer)]
    assert len(lines) == 1
    layer = lines[0]
    renderer = layer.renderer()
    assert isinstance(renderer, QgsGraduatedSymbolRenderer)
    assert renderer.classAttribute() == "aperture_deg"
    values = sorted(set(apertures(layer)))
    assert len(renderer.ranges()) == len(values) >= 2
    labels = [rg.label() for rg in renderer.ranges()]
    assert labels == ["aperture {:.1f}°".format(v) for v in values]
    # Every feature falls in exactly its class, and the colours differ.
    for v in values:
        assert sum(rg.lowerValue() <= v <= rg.upperValue() for rg in renderer.ranges()) == 1
    assert len({rg.symbol().color().name() for rg in renderer.ranges()}) == len(values)
    assert layer.name().startswith("Survey lines (mdnuc)")
    rasters = [l for l in project.mapLayers().values() if l.type() == l.RasterLayer]
    assert len(rasters) == 1 and rasters[0].renderer().type() == "singlebandpseudocolor"
    if os.environ.get("SWATHPLAN_PICTURES"):
        _render(project, [layer, rasters[0]], os.path.join(os.environ["SWATHPLAN_PICTURES"], "plan_styled.png"))
    assert r["legs"] == layer.featureCount()
    project.clear()


def _render(project, layers, path):
    """Draws the layers to a PNG (to look at the styling)."""
    from qgis.core import QgsMapRendererSequentialJob, QgsMapSettings
    from qgis.PyQt.QtCore import QSize

    ms = QgsMapSettings()
    ms.setLayers(layers)
    ms.setDestinationCrs(layers[0].crs())
    ext = layers[0].extent()
    ext.grow(20)
    ms.setExtent(ext)
    ms.setOutputSize(QSize(700, 700))
    job = QgsMapRendererSequentialJob(ms)
    job.start()
    job.waitForFinished()
    job.renderedImage().save(path)


def make_bag(tif, path):
    """A BAG made from the GeoTIFF by GDAL's BAG driver (elevation +
    uncertainty bands, compound CRS)."""
    gdal.Translate(path, tif, format="BAG")
    return path


def test_plan_on_a_bag_equals_the_geotiff_plan(harbour_utm, reference, tmp_path):
    tif, roi = harbour_utm
    summary, legs = reference
    bag = make_bag(tif, str(tmp_path / "harbour.bag"))
    assert gdal.Open(bag).GetDriver().ShortName == "BAG"
    fb = Recorder()
    r = processing.run("swathplan:plan", plan_params(bag, roi, COVERAGE="TEMPORARY_OUTPUT"), feedback=fb)
    layer = r["OUTPUT"]
    assert any("converted to a GeoTIFF in EPSG:25830" in i for i in fb.infos), fb.infos
    assert layer.crs().authid() == "EPSG:25830"
    assert layer.featureCount() == summary["legs"]
    assert apertures(layer) == [f["properties"]["aperture_deg"] for f in legs]
    assert r["coverage_pct"] == summary["coverage_pct"]
    assert no_temp_left()


def test_plan_on_the_portsmouth_bag_when_present(tmp_path):
    data = shared_data()
    bag = data and os.path.join(data, "portsmouth_tiny_0p5m", "tiny_sr.bag")
    if not bag or not os.path.isfile(bag):
        pytest.skip("../shared/data/portsmouth_tiny_0p5m/tiny_sr.bag not present")
    params = {"DEM": bag, "RESOLUTION": 0.1, "BEAMS": 128, "OUTPUT": "TEMPORARY_OUTPUT",
              "COVERAGE": str(tmp_path / "cov.tif")}
    r = processing.run("swathplan:plan", params)
    layer = r["OUTPUT"]
    assert layer.crs().authid() == "EPSG:32619"
    # The CLI on the same grid converted by GDAL's own tool.
    ref_tif = str(tmp_path / "ref.tif")
    gdal.Translate(ref_tif, bag, bandList=[1], outputSRS="EPSG:32619", creationOptions=["COMPRESS=DEFLATE"])
    out = subprocess.run([cli_binary(), "plan", "--dem", ref_tif, "--resolution", "0.1", "--beams", "128",
                          "--json", "--quiet"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    ref = json.loads(out.stdout)
    assert layer.featureCount() == ref["legs"] > 0
    assert r["coverage_pct"] == ref["coverage_pct"]
    assert _srs_epsg(gdal.Open(r["COVERAGE"])) == 32619


def test_a_geographic_raster_is_warped_to_its_utm_zone(harbour, tmp_path):
    tif, roi = harbour
    geo = str(tmp_path / "harbour_wgs84.tif")
    gdal.Warp(geo, tif, dstSRS="EPSG:4326", resampleAlg="bilinear")
    fb = Recorder()
    r = processing.run("swathplan:plan", plan_params(geo, roi), feedback=fb)
    layer = r["OUTPUT"]
    # The harbour lies at 1.93° W, 43.36° N: UTM zone 30 north.
    assert layer.crs().authid() == "EPSG:32630"
    assert any("warped to a GeoTIFF in the local UTM zone EPSG:32630" in i for i in fb.infos), fb.infos
    assert layer.featureCount() == r["legs"] > 0
    assert r["coverage_pct"] > 80


def test_roi_in_another_crs_is_reprojected(harbour, tmp_path):
    """The scene's ROI is WGS 84; the plugin reprojects it to EPSG:25830."""
    tif, roi = harbour
    r = processing.run("swathplan:plan", plan_params(tif, roi))
    with open(roi) as fh:
        ring = json.load(fh)["features"][0]["geometry"]["coordinates"][0][0]
    t = osr.CoordinateTransformation(_srs(4326), _srs(25830))
    xs = [t.TransformPoint(lon, lat)[0] for lon, lat in ring]
    ext = r["OUTPUT"].extent()
    assert r["OUTPUT"].crs().authid() == "EPSG:25830"
    # Read as degrees the ROI would be nowhere near the raster; reprojected,
    # the lines lie within half a footprint (W = 64 m) of it.
    half_w = 0.5 * 256 * RES
    assert min(xs) - half_w <= ext.xMinimum() and ext.xMaximum() <= max(xs) + half_w


def test_selected_features_only(harbour_utm, tmp_path):
    tif, roi = harbour_utm
    # Two polygons in EPSG:25830: the whole area and its south-west quarter.
    full = QgsVectorLayer(roi, "roi", "ogr")
    geom = next(full.getFeatures()).geometry()
    bb = geom.boundingBox()
    quarter = QgsGeometry.fromPolygonXY([[
        QgsPointXY(bb.xMinimum(), bb.yMinimum()), QgsPointXY(bb.center().x(), bb.yMinimum()),
        QgsPointXY(bb.center().x(), bb.center().y()), QgsPointXY(bb.xMinimum(), bb.center().y()),
        QgsPointXY(bb.xMinimum(), bb.yMinimum())]])
    layer = QgsVectorLayer("Polygon?crs=EPSG:25830", "two", "memory")
    feats = []
    for g in (geom, quarter):
        f = QgsFeature(layer.fields())
        f.setGeometry(g)
        feats.append(f)
    layer.dataProvider().addFeatures(feats)
    QgsProject.instance().addMapLayer(layer)
    ids = [f.id() for f in layer.getFeatures()]
    layer.selectByIds([ids[1]])
    source = QgsProcessingFeatureSourceDefinition(layer.id(), True)
    r_sel = processing.run("swathplan:plan", plan_params(tif, source))
    # The CLI on the quarter alone.
    qpath = str(tmp_path / "quarter.geojson")
    with open(qpath, "w") as fh:
        json.dump({"type": "FeatureCollection", "crs": {"type": "name", "properties": {
            "name": "urn:ogc:def:crs:EPSG::25830"}}, "features": [{"type": "Feature", "properties": {},
            "geometry": json.loads(quarter.asJson(17))}]}, fh)
    ref, _ = cli_plan(tif, qpath, str(tmp_path / "cli"))
    assert r_sel["legs"] == ref["legs"]
    assert r_sel["path_length_m"] == ref["path_length_m"]
    r_all = processing.run("swathplan:plan", plan_params(tif, QgsProcessingFeatureSourceDefinition(layer.id(), False)))
    assert r_all["path_length_m"] > 1.5 * r_sel["path_length_m"], "both polygons planned"
    # No selection at all with 'selected only': a clear error, no run.
    layer.removeSelection()
    assert "select at least one" in failure(plan_params(tif, source))
    QgsProject.instance().removeMapLayer(layer.id())


def test_cancel_stops_the_process(harbour_utm):
    tif, roi = harbour_utm
    fb = Recorder(cancel_at="coverage")
    msg = failure(plan_params(tif, roi, RESOLUTION=0.05), feedback=fb)
    assert msg.startswith("SwathPlan run cancelled; swathplan (pid") and "was stopped" in msg, msg
    assert fb.isCanceled() and any("coverage" in s for s in fb.stages)
    pid = runner.last_pid
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)  # killed and reaped
    assert no_temp_left()


def test_missing_and_broken_binary(harbour_utm, tmp_path, monkeypatch):
    tif, roi = harbour_utm
    alg = QgsApplication.processingRegistry().createAlgorithmById("swathplan:plan")
    try:
        set_binary(str(tmp_path / "nowhere" / "swathplan"))
        ok, msg = alg.canExecute()
        assert not ok and "does not exist" in msg and "nowhere" in msg
        assert "does not exist or is not executable" in failure(plan_params(tif, roi))
        # Nothing set, nothing bundled, nothing on PATH.
        set_binary("")
        monkeypatch.setenv("PATH", str(tmp_path))
        monkeypatch.setattr(runner, "bundled_binary", lambda: None)
        with pytest.raises(runner.BinaryNotFound, match="was not found"):
            runner.find_binary()
        ok, msg = alg.canExecute()
        assert not ok and ("not found" in msg or "no swathplan" in msg)
        # Something that is not swathplan.
        fake = tmp_path / "swathplan"
        fake.write_text("#!/bin/sh\necho nope >&2\nexit 3\n")
        fake.chmod(0o755)
        set_binary(str(fake))
        ok, msg = alg.canExecute()
        assert not ok and "--version failed" in msg and "nope" in msg
        with pytest.raises(runner.BinaryBroken):
            runner.version()
    finally:
        set_binary(cli_binary())
    assert alg.canExecute()[0]


def test_broken_inputs_give_the_cli_message(harbour_utm, tmp_path):
    tif, roi = harbour_utm
    # Apertures the wrong way round: the CLI refuses (exit 2).
    msg = failure(plan_params(tif, roi, APERTURE_MIN=120, APERTURE_MAX=60))
    assert msg.startswith("SwathPlan refused the input:") and "aperture" in msg.lower(), msg
    assert "\n" not in msg, "one line"
    # The message names the plugin's parameters, not the CLI's flags.
    assert "(APERTURE_MIN)" in msg and "(APERTURE_MAX)" in msg and "--aperture" not in msg, msg
    # A ROI far from the raster.
    far = str(tmp_path / "far.geojson")
    with open(far, "w") as fh:
        json.dump({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {}, "geometry": {
            "type": "Polygon", "coordinates": [[[10, 50], [10.01, 50], [10.01, 50.01], [10, 50.01], [10, 50]]]}}]},
            fh)
    msg = failure(plan_params(tif, far))
    assert msg.startswith("SwathPlan refused the input:") and "roi.geojson" in msg, msg
    # A raster that is not one (GDAL cannot open it): refused before any run.
    junk = tmp_path / "junk.tif"
    junk.write_text("not a raster")
    assert "DEM" in failure(plan_params(str(junk), roi))
    # The runner raises the kind of each failure.
    with pytest.raises(runner.InputRejected, match="cannot read the depth raster"):
        runner.run(["plan", "--dem", str(tmp_path / "missing.tif")], Recorder())
    # Bad depth breaks are caught before the CLI runs.
    assert "are not numbers" in failure(plan_params(tif, roi, BANDS=None, DEPTH_BREAKS="ten"))
    assert no_temp_left()


def test_evaluate_scores_a_plan_layer_like_the_plan(harbour_utm, reference, tmp_path):
    tif, roi = harbour_utm
    summary, _ = reference
    plan = processing.run("swathplan:plan", plan_params(tif, roi, OUTPUT=str(tmp_path / "plan.gpkg")))
    r = processing.run("swathplan:evaluate", {
        "INPUT": plan["OUTPUT"], "APERTURE_FIELD": "aperture_deg", "DEM": tif, "ROI": roi, "RESOLUTION": RES,
        "COVERAGE": str(tmp_path / "cov.tif"), "REPORT": str(tmp_path / "eval.json")})
    assert r["legs"] == summary["legs"]
    # Same legs, same seabed: the same coverage within rounding of the
    # lines to 1e-8° in plan.geojson.
    assert r["coverage_pct"] == pytest.approx(summary["coverage_pct"], abs=0.05)
    assert os.path.isfile(r["COVERAGE"]) and os.path.isfile(r["REPORT"])
    # A hand-drawn line with a fixed aperture.
    line = QgsVectorLayer("LineString?crs=EPSG:25830&field=name:string", "hand", "memory")
    bb = as_layer(plan["OUTPUT"]).extent()
    f = QgsFeature(line.fields())
    f.setGeometry(QgsGeometry.fromPolylineXY([QgsPointXY(bb.xMinimum(), bb.center().y()),
                                              QgsPointXY(bb.xMaximum(), bb.center().y())]))
    line.dataProvider().addFeatures([f])
    assert "Give the aperture" in failure({"INPUT": line, "DEM": tif, "ROI": roi, "APERTURE_FIELD": None},
                                          alg="swathplan:evaluate")
    r = processing.run("swathplan:evaluate", {"INPUT": line, "DEM": tif, "ROI": roi, "APERTURE_FIELD": None,
                                              "APERTURE": 120, "RESOLUTION": RES})
    assert r["legs"] == 1 and 0 < r["coverage_pct"] < summary["coverage_pct"]


def test_compare_tabulates_every_planner(harbour_utm, tmp_path):
    tif, roi = harbour_utm
    html = str(tmp_path / "compare.html")
    fb = Recorder()
    r = processing.run("swathplan:compare", {"DEM": tif, "ROI": roi, "RESOLUTION": 0.5, "BANDS": 2,
                                             "SOUNDINGS": False, "OUTPUT": "TEMPORARY_OUTPUT", "OUTPUT_HTML": html},
                       feedback=fb)
    assert fb.progresses == sorted(fb.progresses) and fb.progresses[-1] == pytest.approx(100.0, abs=0.5)
    table = r["OUTPUT"]
    rows = {f["planner"]: f for f in table.getFeatures()}
    out = subprocess.run([cli_binary(), "compare", "--dem", tif, "--roi", roi, "--resolution", "0.5",
                          "--bands", "2", "--no-soundings", "--json", "--quiet"], capture_output=True, text=True)
    ref = json.loads(out.stdout)
    assert set(rows) == {s["planner"] for s in ref} >= set(runner.DEFAULT_PLANNERS)
    for s in ref:
        assert rows[s["planner"]]["legs"] == s["legs"]
        assert rows[s["planner"]]["coverage_pct"] == s["coverage_pct"]
    with open(html, encoding="utf-8") as fh:
        text = fh.read()
    assert "<table>" in text and text.count("<tr>") == len(rows) + 1 and "data:image/png;base64," in text


def test_export_writes_the_navigation_files(harbour_utm, tmp_path):
    tif, roi = harbour_utm
    ref_dir = str(tmp_path / "cli")
    summary, _ = cli_plan(tif, roi, ref_dir)
    plan = processing.run("swathplan:plan", plan_params(tif, roi))
    folder = str(tmp_path / "nav")
    r = processing.run("swathplan:export", {"INPUT": plan["OUTPUT"], "FORMATS": [0, 1, 2, 6],
                                            "OUTPUT_FOLDER": folder})
    names = sorted(os.path.basename(f) for f in r["FILES"].split(";"))
    assert names == ["legs.csv", "plan.lnw", "plan.plan", "plan.waypoints"]
    assert r["legs"] == summary["legs"]
    # HYPACK: the same lines and names as the CLI's plan, within a centimetre.
    _same_within(os.path.join(folder, "plan.lnw"), os.path.join(ref_dir, "plan.lnw"), 0.0101)
    with open(os.path.join(folder, "plan.plan")) as fh:
        mission = json.load(fh)["mission"]["items"]
    assert len(mission) >= summary["legs"]
    # Thinned to a small mission with the raster keeping it on water.
    small = str(tmp_path / "small")
    r = processing.run("swathplan:export", {"INPUT": plan["OUTPUT"], "FORMATS": [1], "MAX_WAYPOINTS": 30,
                                            "DEM": tif, "OUTPUT_FOLDER": small})
    with open(os.path.join(small, "plan.waypoints")) as fh:
        assert len(fh.read().splitlines()) - 1 <= 30
    assert r["waypoints"] <= 30
    assert no_temp_left()


def _same_within(a, b, tol):
    with open(a) as fa, open(b) as fb:
        wa, wb = fa.read().split(), fb.read().split()
    assert len(wa) == len(wb)
    for x, y in zip(wa, wb):
        try:
            assert abs(float(x) - float(y)) <= tol, (x, y)
        except ValueError:
            assert x == y


def portable_binaries():
    """The static Linux and the Windows swathplan the zip ships
    ($SWATHPLAN_LINUX_BIN and $SWATHPLAN_WINDOWS_BIN from tests/suites/qgis,
    else tests/build-portable builds them)."""
    linux, windows = os.environ.get("SWATHPLAN_LINUX_BIN"), os.environ.get("SWATHPLAN_WINDOWS_BIN")
    if not (linux and windows):
        here = os.path.dirname(os.path.abspath(__file__))
        out = subprocess.run([os.path.join(os.path.dirname(os.path.dirname(here)), "tests", "build-portable")],
                             capture_output=True, text=True, check=True).stdout.split()
        linux, windows = out[0], out[1]
    return linux, windows


def test_qgis_process_runs_the_installed_zip(harbour_utm, tmp_path):
    """The packaged plugin (one zip with the Linux and Windows binaries),
    installed into a fresh profile, run by QGIS's own command-line runner
    with the planner given by name: the bundled static Linux binary plans."""
    tif, roi = harbour_utm
    here = os.path.dirname(os.path.abspath(__file__))
    build = os.path.join(os.path.dirname(here), "build.sh")
    linux, windows = portable_binaries()
    z = subprocess.run([build, "--linux", linux, "--windows", windows, "--out", str(tmp_path / "dist")],
                       capture_output=True, text=True, check=True).stdout.strip().splitlines()[-1]
    import zipfile

    plugins = tmp_path / "plugins"
    with zipfile.ZipFile(z) as zf:
        names = zf.namelist()
        assert "swathplan/metadata.txt" in names
        assert "swathplan/bin/linux-x86_64/swathplan" in names
        assert "swathplan/bin/windows-x86_64/swathplan.exe" in names
        # Only the two binaries: never the test-only bcryptprimitives.dll.
        assert [n for n in names if n.startswith("swathplan/bin/")] == [
            "swathplan/bin/linux-x86_64/swathplan", "swathplan/bin/windows-x86_64/swathplan.exe"]
        assert not [n for n in names if n.lower().endswith(".dll")]
        zf.extractall(plugins)  # like QGIS's installer: no executable bits restored
    bundled = plugins / "swathplan" / "bin" / "linux-x86_64" / "swathplan"
    assert not os.access(str(bundled), os.X_OK)
    assert "statically linked" in subprocess.run(["file", "-b", linux], capture_output=True, text=True).stdout \
        or "static-pie" in subprocess.run(["file", "-b", linux], capture_output=True, text=True).stdout
    # No swathplan on PATH and no configured path: only the bundled one fits.
    env = dict(os.environ, QGIS_PLUGINPATH=str(plugins), QGIS_CUSTOM_CONFIG_PATH=str(tmp_path / "profile"),
               QT_QPA_PLATFORM="offscreen", PATH="/usr/bin:/bin")
    assert subprocess.run(["sh", "-c", "command -v swathplan"], env=env).returncode != 0
    qp = "/usr/bin/qgis_process.bin"
    en = subprocess.run([qp, "plugins", "enable", "swathplan"], env=env, capture_output=True, text=True)
    assert en.returncode == 0, en.stdout + en.stderr
    out_gpkg = str(tmp_path / "lines.gpkg")
    run = subprocess.run([qp, "run", "swathplan:plan", "--json", "--", "DEM=" + tif, "ROI=" + roi,
                          "PLANNER=adaptive", "VALUES=elevation", "BEAM_MODE=equiangular",
                          "RESOLUTION={}".format(RES), "BANDS={}".format(BANDS), "OUTPUT=" + out_gpkg,
                          "COVERAGE=" + str(tmp_path / "cov.tif")], env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    doc = json.loads(run.stdout[run.stdout.index("{"):])
    results = doc["results"]
    assert results["planner"] == "adaptive"
    assert os.access(str(bundled), os.X_OK), "the plugin restored the bundled binary's executable bit"
    ref = subprocess.run([cli_binary(), "plan", "--dem", tif, "--roi", roi, "--resolution", str(RES), "--bands",
                          str(BANDS), "--planner", "adaptive", "--values", "elevation", "--json", "--quiet"],
                         capture_output=True, text=True)
    summary = json.loads(ref.stdout)
    assert results["legs"] == summary["legs"]
    assert results["coverage_pct"] == summary["coverage_pct"]
    ds = ogr.Open(out_gpkg)
    assert ds.GetLayer(0).GetFeatureCount() == summary["legs"]
    assert os.path.isfile(str(tmp_path / "cov.tif"))
    # A name that is no planner: one line naming the parameter and the choices.
    bad = subprocess.run([qp, "run", "swathplan:plan", "--", "DEM=" + tif, "PLANNER=zigzag",
                          "OUTPUT=" + str(tmp_path / "bad.gpkg")], env=env, capture_output=True, text=True)
    assert bad.returncode != 0
    assert "PLANNER: 'zigzag' is not one of mdnuc, nuc, bf, mdbf, mdnuc+, adaptive" in bad.stdout + bad.stderr


def test_enum_parameters_take_names_or_indexes(harbour_utm, tmp_path):
    """PLANNER=adaptive from Python as well as its index; every enum
    parameter likewise (VALUES, BEAM_MODE, export FORMATS)."""
    tif, roi = harbour_utm
    index = runner.planners().index("adaptive")
    by_name = processing.run("swathplan:plan", plan_params(tif, roi, PLANNER="adaptive", VALUES="Elevation",
                                                           BEAM_MODE="equidistant"))
    by_index = processing.run("swathplan:plan", plan_params(tif, roi, PLANNER=index, VALUES=2, BEAM_MODE=1))
    by_text = processing.run("swathplan:plan", plan_params(tif, roi, PLANNER=str(index), VALUES="2",
                                                           BEAM_MODE="1"))
    for r in (by_name, by_index, by_text):
        assert r["planner"] == "adaptive"
    assert by_name["legs"] == by_index["legs"] == by_text["legs"]
    assert by_name["coverage_pct"] == by_index["coverage_pct"] == by_text["coverage_pct"]
    msg = failure(plan_params(tif, roi, PLANNER="zigzag"))
    # processing.run puts "Unable to execute algorithm" above QGIS's one line.
    assert msg.splitlines()[-1].startswith("PLANNER: 'zigzag' is not one of mdnuc, nuc, bf, mdbf, mdnuc+, adaptive")
    assert "not one of" in failure(plan_params(tif, roi, PLANNER=len(runner.planners())))
    assert "BEAM_MODE: 'sideways' is not one of equiangular, equidistant" in failure(
        plan_params(tif, roi, BEAM_MODE="sideways"))
    out = tmp_path / "export"
    r = processing.run("swathplan:export", {"INPUT": by_name["OUTPUT"], "FORMATS": "lnw,kml", "OUTPUT_FOLDER": str(out)})
    assert sorted(os.listdir(str(out))) == ["plan.kml", "plan.lnw"], r
    out2 = tmp_path / "export2"
    processing.run("swathplan:export", {"INPUT": by_name["OUTPUT"], "FORMATS": ["csv", 0], "OUTPUT_FOLDER": str(out2)})
    assert sorted(os.listdir(str(out2))) == ["legs.csv", "plan.lnw"]


def test_the_bundled_binary_for_each_system(tmp_path, monkeypatch):
    """The zip's binary for the running system, its executable bit restored;
    one line saying what to install where none fits."""
    monkeypatch.setattr(runner, "PLUGIN_DIR", str(tmp_path))
    for rel in runner.BUNDLED.values():
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text("")
        p.chmod(0o644)  # as QGIS's "Install from ZIP" leaves it
    assert runner.system_key("linux", "x86_64") == ("linux", "x86_64")
    assert runner.system_key("win32", "AMD64") == ("win32", "x86_64")
    linux = runner.bundled_binary(("linux", "x86_64"))
    assert linux == str(tmp_path / "bin" / "linux-x86_64" / "swathplan") and os.access(linux, os.X_OK)
    assert runner.bundled_binary(("win32", "x86_64")) == str(tmp_path / "bin" / "windows-x86_64" / "swathplan.exe")
    for key in (("darwin", "arm64"), ("darwin", "x86_64"), ("linux", "aarch64")):
        assert runner.bundled_binary(key) is None
        hint = runner.install_hint(key)
        assert "\n" not in hint and "cargo install --path crate/cli" in hint, hint
    assert "macOS arm64" in runner.install_hint(("darwin", "arm64"))
    # A swathplan on PATH wins over the bundled one.
    onpath = tmp_path / "path"
    onpath.mkdir()
    (onpath / "swathplan").write_text("#!/bin/sh\n")
    (onpath / "swathplan").chmod(0o755)
    monkeypatch.setenv("PATH", str(onpath))
    monkeypatch.setattr(runner, "configured_binary", lambda: "")
    assert runner.find_binary() == str(onpath / "swathplan")
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    if runner.system_key() == ("linux", "x86_64"):
        assert runner.find_binary() == linux


def test_metadata_is_complete_for_the_plugin_repository():
    """The fields QGIS needs to install the zip, and no invented address:
    no URL or e-mail (README says what to add when it is published)."""
    import configparser
    import re

    here = os.path.dirname(os.path.abspath(__file__))
    plugin = os.path.join(os.path.dirname(here), "swathplan")
    meta = configparser.ConfigParser()
    meta.read(os.path.join(plugin, "metadata.txt"), encoding="utf-8")
    g = meta["general"]
    for key in ("name", "qgisMinimumVersion", "description", "about", "version", "author", "icon", "tags"):
        assert g.get(key, "").strip(), key
    for key in ("homepage", "tracker", "repository", "email"):
        assert key not in g, key
    assert g["hasProcessingProvider"] == "yes"
    assert tuple(int(x) for x in g["qgisMinimumVersion"].split(".")) >= (3, 22)
    assert os.path.isfile(os.path.join(plugin, g["icon"]))
    assert os.path.isfile(os.path.join(plugin, "LICENSE"))
    # The plugin version follows the workspace's.
    with open(os.path.join(os.path.dirname(os.path.dirname(here)), "Cargo.toml")) as fh:
        assert 'version = "{}"'.format(g["version"]) in fh.read()
    # No address anywhere in the plugin's text: metadata, code, help.
    address = re.compile(r"https?://|www\.|[\w.-]+@[\w-]+\.[a-z]{2,}")
    for root, _dirs, files in os.walk(plugin):
        for f in files:
            if f.endswith((".py", ".txt")) or f == "LICENSE":
                with open(os.path.join(root, f), encoding="utf-8") as fh:
                    found = address.findall(fh.read())
                assert not found, (f, found)
    reg = QgsApplication.processingRegistry()
    for name in ("plan", "evaluate", "compare", "export"):
        alg = reg.algorithmById("swathplan:" + name)
        assert not alg.helpUrl()
        assert not address.search(alg.shortHelpString()), name
    with open(os.path.join(os.path.dirname(os.path.dirname(here)), "README.md"), encoding="utf-8") as fh:
        readme = fh.read()
    assert "plugins.qgis.org" in readme and "tracker=" in readme and "homepage=" in readme


def fake_binary(tmp_path, caps):
    """A swathplan whose ``capabilities --json`` prints ``caps``."""
    fake = tmp_path / "swathplan"
    (tmp_path / "caps.json").write_text(json.dumps(caps))
    fake.write_text(
        "#!/bin/sh\n"
        "if [ \"$1\" = --version ]; then echo 'swathplan 9.9.9'; exit 0; fi\n"
        "if [ \"$1\" = capabilities ]; then cat '{}'; exit 0; fi\n"
        "exit 2\n".format(tmp_path / "caps.json")
    )
    fake.chmod(0o755)
    return fake


def test_planners_and_stages_come_from_the_installed_cli(tmp_path):
    """A newer swathplan with another planner and another progress stage:
    the plugin offers the planner and moves its bar through the stage."""
    caps = runner.capabilities(cli_binary())
    newer = dict(caps)
    newer["planners"] = caps["planners"] + [{"name": "zigzag", "label": "Zigzag lines", "description": "Zig, zag."}]
    newer["stages"] = ["mesh", "regions", "newstage", "legs", "coverage"]
    newer["defaults"] = dict(caps["defaults"], resolution_m=0.5)
    try:
        set_binary(str(fake_binary(tmp_path, newer)))
        assert runner.planners() == ["mdnuc", "nuc", "bf", "mdbf", "mdnuc+", "adaptive", "zigzag"]
        alg = QgsApplication.processingRegistry().createAlgorithmById("swathplan:plan")
        options = alg.parameterDefinition("PLANNER").options()
        assert options[-1] == "Zigzag lines" and "Zig, zag." in alg.parameterDefinition("PLANNER").help()
        assert alg.parameterDefinition("RESOLUTION").defaultValue() == 0.5
        seen = []

        class Bar:
            def setProgressText(self, text):
                pass

            def setProgress(self, v):
                seen.append(v)

        progress = runner._Progress(Bar(), 1)
        for stage in ("mesh", "regions", "newstage", "legs"):
            progress.update(stage, 0.5)
        assert len(seen) == 4 and seen == sorted(seen), seen
    finally:
        set_binary(cli_binary())


def test_algorithms_load_without_a_working_binary(tmp_path):
    """QGIS builds the algorithms when the provider loads: with a binary
    that cannot say what it offers they still build, and canExecute says
    why."""
    broken = tmp_path / "swathplan"
    broken.write_text("#!/bin/sh\nif [ \"$1\" = --version ]; then echo 'swathplan 0.0.1'; exit 0; fi\nexit 2\n")
    broken.chmod(0o755)
    try:
        set_binary(str(broken))
        alg = QgsApplication.processingRegistry().createAlgorithmById("swathplan:plan")
        assert alg is not None
        assert alg.parameterDefinition("PLANNER").options() == runner.DEFAULT_PLANNERS
        ok, msg = alg.canExecute()
        assert not ok and "capabilities" in msg, msg
    finally:
        set_binary(cli_binary())


def test_parameters_reach_the_cli(harbour_utm, tmp_path):
    """Depth breaks, launch point (given in the raster's CRS), heading,
    draft, tide, speeds and the simulated steering error give the figures
    the CLI gives with the same flags."""
    tif, roi = harbour_utm
    x, y = 586320.0, 4800820.0  # near the south-west corner, EPSG:25830
    lon, lat, _ = osr.CoordinateTransformation(_srs(25830), _srs(4326)).TransformPoint(x, y)
    r = processing.run("swathplan:plan", plan_params(
        tif, roi, BANDS=None, DEPTH_BREAKS="10", START="{},{} [EPSG:25830]".format(x, y), HEADING=30,
        DRAFT=0.5, TIDE=1.0, SPEED=1.5, TRANSIT_SPEED=3, TRACK_ERROR_M=0.5, SEED=3, SOUNDINGS=False))
    ref = cli_plan_with(tif, roi, str(tmp_path / "cli"), "--depth-breaks", "10",
                           "--start", "{:.9f},{:.9f}".format(lon, lat), "--heading", "30", "--draft", "0.5",
                           "--tide", "1", "--speed", "1.5", "--transit-speed", "3", "--track-error-m", "0.5",
                           "--seed", "3", "--no-soundings")
    for key in ("legs", "path_length_m", "survey_time_s", "coverage_pct", "aperture_changes"):
        assert r[key] == ref[key], key
    assert ref["heading_deg"] == 30 and ref["draft_m"] == 0.5 and ref["tide_m"] == 1.0


def test_fixed_aperture_reaches_the_cli(harbour_utm, tmp_path):
    """A fixed-angle sonar (APERTURE): every line at that angle, the figures
    of the CLI's --aperture; with a changed limit too, the CLI's refusal
    naming both parameters."""
    tif, roi = harbour_utm
    r = processing.run("swathplan:plan", plan_params(tif, roi, APERTURE=120, SOUNDINGS=False))
    assert set(apertures(as_layer(r["OUTPUT"]))) == {120.0}
    ref = cli_plan_with(tif, roi, str(tmp_path / "cli"), "--aperture", "120", "--no-soundings")
    assert ref["aperture_fixed_deg"] == 120
    for key in ("legs", "path_length_m", "coverage_pct", "aperture_changes"):
        assert r[key] == ref[key], key
    msg = failure(plan_params(tif, roi, APERTURE=120, APERTURE_MAX=140))
    assert msg.startswith("SwathPlan refused the input:") and "\n" not in msg, msg
    assert "(APERTURE)" in msg and "(APERTURE_MAX)" in msg and "--aperture" not in msg, msg


def cli_plan_with(dem, roi, out, *flags):
    """The CLI's summary.json for a plan with these flags."""
    cli("plan", "--dem", dem, "--roi", roi, "--resolution", RES, "--out", out, "--quiet", *flags)
    with open(os.path.join(out, "summary.json")) as fh:
        return json.load(fh)


# --- The hostile-input catalogue (crate/testkit), the same manifest
# the CLI and wasm tests run.

#: CLI flag → (plugin parameter, converter).
HOSTILE_PARAMS = {
    "--resolution": ("RESOLUTION", float),
    "--beams": ("BEAMS", int),
    "--aperture-min": ("APERTURE_MIN", float),
    "--aperture-max": ("APERTURE_MAX", float),
    "--aperture": ("APERTURE", float),
    "--depth-breaks": ("DEPTH_BREAKS", str),
    "--min-depth": ("MIN_DEPTH", float),
    "--ping-rate-max": ("PING_RATE_MAX", float),
    "--sound-speed": ("SOUND_SPEED", float),
    "--run-in": ("RUN_IN", float),
    "--run-out": ("RUN_OUT", float),
    "--resume-from": ("RESUME_FROM", int),
    "--first-line": ("FIRST_LINE", str),
    "--start": ("START", lambda v: "{} [EPSG:4326]".format(v)),
    "--crosslines": ("CROSSLINES", float),
    "--values": ("VALUES", lambda v: ["auto", "depth", "elevation"].index(v)),
    "--endurance": ("ENDURANCE", float),
    "--endurance-km": ("ENDURANCE_KM", float),
    "--reserve": ("RESERVE", float),
    "--vessels": ("VESSELS", int),
    # Repeatable: each --launch is one point of the LAUNCH layer.
    "--launch": ("LAUNCH", lambda v: [tuple(float(x) for x in v.split(","))]),
}


def point_layer(name, points, crs="EPSG:4326"):
    """A memory point layer, one feature per (x, y), in that order."""
    layer = QgsVectorLayer("Point?crs={}".format(crs), name, "memory")
    feats = []
    for x, y in points:
        f = QgsFeature(layer.fields())
        f.setGeometry(QgsGeometry.fromPointXY(QgsPointXY(x, y)))
        feats.append(f)
    layer.dataProvider().addFeatures(feats)
    return layer


def hostile_catalogue(tmp_path):
    b = os.environ.get("SWATHPLAN_HOSTILE_BIN") or os.path.join(
        os.path.dirname(cli_binary()), "swathplan-hostile")
    if not os.path.isfile(b):
        pytest.fail("no catalogue generator at {} (cargo build --release -p swathplan-testkit)".format(b))
    d = str(tmp_path / "catalogue")
    subprocess.run([b, d], check=True, capture_output=True)
    with open(os.path.join(d, "manifest.json")) as fh:
        return d, json.load(fh)["cases"]


def test_hostile_input_catalogue(tmp_path):
    d, cases = hostile_catalogue(tmp_path)
    assert len(cases) >= 30
    ran = sorties = 0
    for i, c in enumerate(cases):
        if "--crs" in c["args"]:
            # In QGIS the CRS is the layer's (fixed with "Assign projection"),
            # not a flag; the CLI and wasm suites run these.
            continue
        params = {"DEM": os.path.join(d, c["dem"]), "BANDS": BANDS, "RESOLUTION": 0.5}
        if c.get("avoid"):
            assert len(c["avoid"]) == 1, c["name"]
            params["AVOID"] = os.path.join(d, c["avoid"][0])
        if c["roi"]:
            params["ROI"] = os.path.join(d, c["roi"])
        args = c["args"]
        launch = []
        for flag, value in zip(args[::2], args[1::2]):
            name, conv = HOSTILE_PARAMS[flag]
            if name == "LAUNCH":
                launch += conv(value)
                continue
            params[name] = conv(value)
            if name == "DEPTH_BREAKS":
                params["BANDS"] = None
        if launch:
            params["LAUNCH"] = point_layer("launch", launch)
        sorties += any(f in args for f in ("--endurance", "--endurance-km", "--vessels", "--reserve", "--launch"))
        out = str(tmp_path / "out{}.gpkg".format(i))
        params["OUTPUT"] = out
        if c["expect"] == "ok":
            result = processing.run("swathplan:plan", params, feedback=Recorder())
            assert as_layer(result["OUTPUT"]).featureCount() > 0, c["name"]
        else:
            with pytest.raises(QgsProcessingException) as e:
                processing.run("swathplan:plan", params, feedback=Recorder())
            msg = str(e.value)
            print("hostile {}: {}".format(c["name"], msg.replace("\n", " | ")))
            # Either the CLI's one-line message, or QGIS refusing the
            # parameter by name before the CLI runs (an unreadable raster,
            # a value outside the parameter's range).
            named = c["needle"].lower() in msg.lower() or any(
                p in msg for p in ("DEM", "ROI", "RESOLUTION", "BEAMS", "APERTURE", "DEPTH_BREAKS", "MIN_DEPTH",
                                   "PING_RATE_MAX", "SOUND_SPEED", "RUN_IN", "RUN_OUT",
                                   "RESUME_FROM", "FIRST_LINE", "START",
                                   "CROSSLINES", "ENDURANCE", "RESERVE", "VESSELS", "LAUNCH",
                                   "No-go areas"))
            assert msg.strip() and named, "{}: {!r}".format(c["name"], msg)
            if msg.startswith("SwathPlan"):
                assert "\n" not in msg, "{}: one line: {!r}".format(c["name"], msg)
            assert not os.path.exists(out), "{} left {}".format(c["name"], out)
        ran += 1
    # The sorties and fleet cases run through QGIS too (endurance 0 and
    # too short, vessels 0 and negative, reserve 95, launch point outside).
    assert sorties >= 6, sorties
    assert ran >= 37, ran
    assert no_temp_left()


# --- No-go areas (AVOID), their buffer and the clearance.

def polygon_layer(name, rings, crs="EPSG:25830"):
    """A memory polygon layer, one feature per ring of (x, y) corners."""
    layer = QgsVectorLayer("Polygon?crs={}".format(crs), name, "memory")
    feats = []
    for ring in rings:
        f = QgsFeature(layer.fields())
        f.setGeometry(QgsGeometry.fromPolygonXY([[QgsPointXY(x, y) for x, y in ring + ring[:1]]]))
        feats.append(f)
    layer.dataProvider().addFeatures(feats)
    return layer


def box(x0, y0, x1, y1):
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def roi_box(roi):
    return next(QgsVectorLayer(roi, "roi", "ogr").getFeatures()).geometry().boundingBox()


def channel_band(roi):
    """A band across the harbour channel (x ≈ 586 440–586 540 m in
    EPSG:25830), well inside the ROI's width, 20 m tall."""
    bb = roi_box(roi)
    y = bb.yMinimum() + 0.6 * bb.height()
    return box(586420.0, y, 586560.0, y + 20.0)


def geojson_25830(path, rings):
    """The rings as a GeoJSON file with a crs member, for the CLI."""
    with open(path, "w") as fh:
        json.dump({"type": "FeatureCollection", "crs": {"type": "name", "properties": {
            "name": "urn:ogc:def:crs:EPSG::25830"}}, "features": [{"type": "Feature", "properties": {},
            "geometry": {"type": "Polygon", "coordinates": [[list(p) for p in ring + ring[:1]]]}}
            for ring in rings]}, fh)
    return path


def test_avoid_parameters_take_the_cli_defaults():
    caps = runner.capabilities()
    reg = QgsApplication.processingRegistry()
    for name in ("plan", "compare"):
        alg = reg.algorithmById("swathplan:" + name)
        avoid = alg.parameterDefinition("AVOID")
        assert avoid is not None and avoid.flags() & avoid.FlagOptional, name
        assert alg.parameterDefinition("CLEARANCE").defaultValue() == caps["defaults"]["clearance_m"]
        assert alg.parameterDefinition("AVOID_BUFFER").defaultValue() == caps["defaults"]["avoid_buffer_m"]
        assert "No-go areas" in alg.shortHelpString() and "Clearance" in alg.shortHelpString()


def test_avoid_layer_keeps_the_lines_out_and_equals_the_cli(harbour_utm, tmp_path):
    tif, roi = harbour_utm
    band = channel_band(roi)
    layer = polygon_layer("cable", [band])
    fb = Recorder()
    r = processing.run("swathplan:plan", plan_params(tif, roi, AVOID=layer, SUMMARY=str(tmp_path / "s.json")),
                       feedback=fb)
    lines = as_layer(r["OUTPUT"])
    assert lines.featureCount() == r["legs"] > 0
    zone = QgsGeometry.fromPolygonXY([[QgsPointXY(x, y) for x, y in band + band[:1]]])
    for f in lines.getFeatures():
        assert not f.geometry().intersects(zone), "leg {} enters the no-go area".format(f["leg_id"])
    # The lines would cross the band without it.
    plain = processing.run("swathplan:plan", plan_params(tif, roi))
    assert any(f.geometry().intersects(zone) for f in plain["OUTPUT"].getFeatures())
    # The summary lists the area by the layer's name, with what it removed.
    assert r["avoid_areas"] == 1 and r["avoid"] == "cable"
    assert r["avoid_removed_m2"] == pytest.approx(140.0 * 20.0, rel=1e-6)
    with open(r["SUMMARY"]) as fh:
        s = json.load(fh)
    assert len(s["avoid"]) == 1 and s["avoid"][0]["removed_m2"] == r["avoid_removed_m2"]
    assert r["min_depth_m"] == s["safety"]["min_depth_m"] > 0
    assert r["closest_approach_m"] == s["safety"]["closest_approach_m"] >= 0
    line = [i for i in fb.infos if i.startswith("No-go areas:")]
    assert len(line) == 1 and "cable (2800 m², 2800 m² of survey area removed)" in line[0], fb.infos
    assert any(i.startswith("Safety:") and "closest approach" in i for i in fb.infos), fb.infos
    # The plugin is a thin adapter: the CLI with --avoid plans the same.
    ref = cli_plan_with(tif, roi, str(tmp_path / "cli"), "--bands", BANDS, "--avoid",
                        geojson_25830(str(tmp_path / "cable.geojson"), [band]))
    for key in ("legs", "path_length_m", "coverage_pct"):
        assert r[key] == ref[key], key
    assert ref["avoid"][0]["removed_m2"] == r["avoid_removed_m2"]
    assert r["closest_approach_m"] == ref["safety"]["closest_approach_m"]
    assert no_temp_left()


def test_avoid_selected_features_only_and_buffer(harbour_utm, tmp_path):
    tif, roi = harbour_utm
    band = channel_band(roi)
    bb = roi_box(roi)
    corner = box(bb.xMinimum() - 5, bb.yMinimum() - 5, bb.xMinimum() + 30, bb.yMinimum() + 30)
    layer = polygon_layer("zones", [band, corner])
    QgsProject.instance().addMapLayer(layer)
    try:
        layer.selectByIds([[f.id() for f in layer.getFeatures()][0]])
        r = processing.run("swathplan:plan", plan_params(
            tif, roi, AVOID=QgsProcessingFeatureSourceDefinition(layer.id(), True), AVOID_BUFFER=5))
        assert r["avoid_areas"] == 1, "the selected band only"
        # 140 × 20 m grown by 5 m with round corners: 150 × 30 − (4 − π)·5².
        grown = 150.0 * 30.0 - (4.0 - 3.141592653589793) * 25.0
        assert r["avoid_removed_m2"] == pytest.approx(grown, rel=0.01)
        ref = cli_plan_with(tif, roi, str(tmp_path / "cli"), "--bands", BANDS, "--avoid-buffer", "5", "--avoid",
                            geojson_25830(str(tmp_path / "band.geojson"), [band]))
        assert r["legs"] == ref["legs"] and r["path_length_m"] == ref["path_length_m"]
        both = processing.run("swathplan:plan", plan_params(
            tif, roi, AVOID=QgsProcessingFeatureSourceDefinition(layer.id(), False)))
        assert both["avoid_areas"] == 2 and both["avoid"] == "zones #1; zones #2"
        # 'Selected features only' with nothing selected: one clear line.
        layer.removeSelection()
        msg = failure(plan_params(tif, roi, AVOID=QgsProcessingFeatureSourceDefinition(layer.id(), True)))
        assert "No-go areas has no polygon features" in msg and "\n" not in msg, msg
    finally:
        QgsProject.instance().removeMapLayer(layer.id())
    assert no_temp_left()


def test_bad_avoid_layers_give_one_line(harbour_utm, tmp_path):
    tif, roi = harbour_utm
    bb = roi_box(roi)
    # A no-go area over the whole survey area: the CLI's message, naming
    # the layer, not the temporary file.
    everything = polygon_layer("harbour closed", [box(bb.xMinimum() - 50, bb.yMinimum() - 50,
                                                      bb.xMaximum() + 50, bb.yMaximum() + 50)])
    msg = failure(plan_params(tif, roi, AVOID=everything))
    assert msg.startswith("SwathPlan refused the input:") and "covers the whole survey area" in msg, msg
    assert "'harbour closed'" in msg and "avoid.geojson" not in msg and "\n" not in msg, msg
    out = subprocess.run([cli_binary(), "plan", "--dem", tif, "--roi", roi, "--resolution", str(RES), "--quiet",
                          "--out", str(tmp_path / "cli"), "--avoid", geojson_25830(
                              str(tmp_path / "all.geojson"), [box(bb.xMinimum() - 50, bb.yMinimum() - 50,
                                                                  bb.xMaximum() + 50, bb.yMaximum() + 50)])],
                         capture_output=True, text=True)
    assert out.returncode == 2
    cli_msg = out.stderr.strip().splitlines()[-1].split("the no-go area", 1)[1].split("'", 2)[2]
    assert cli_msg in msg, (cli_msg, msg)
    assert no_temp_left()
    # A polygon layer without features: refused before the CLI runs.
    empty = polygon_layer("empty", [])
    msg = failure(plan_params(tif, roi, AVOID=empty))
    assert msg.startswith("No-go areas has no polygon features") and "\n" not in msg, msg
    assert no_temp_left()
    # The same through compare.
    msg = failure({"DEM": tif, "ROI": roi, "RESOLUTION": 0.5, "AVOID": everything, "OUTPUT": "TEMPORARY_OUTPUT"},
                  alg="swathplan:compare")
    assert "covers the whole survey area" in msg and "\n" not in msg, msg
    assert no_temp_left()


def test_clearance_sets_the_closest_approach(harbour_utm, tmp_path):
    tif, roi = harbour_utm
    layer = polygon_layer("cable", [channel_band(roi)])
    plain = processing.run("swathplan:plan", plan_params(tif, roi, AVOID=layer, SOUNDINGS=False))
    assert plain["closest_approach_m"] < 3.0, "without a clearance the path comes closer than 3 m"
    r = processing.run("swathplan:plan", plan_params(tif, roi, AVOID=layer, CLEARANCE=3.0, SOUNDINGS=False))
    assert r["closest_approach_m"] >= 3.0
    ref = cli_plan_with(tif, roi, str(tmp_path / "cli"), "--bands", BANDS, "--clearance", "3", "--no-soundings",
                        "--avoid", geojson_25830(str(tmp_path / "cable.geojson"), [channel_band(roi)]))
    assert r["legs"] == ref["legs"] and r["closest_approach_m"] == ref["safety"]["closest_approach_m"]
    assert ref["safety"]["clearance_m"] == 3.0


def test_compare_with_avoid_and_clearance_equals_the_cli(harbour_utm, tmp_path):
    tif, roi = harbour_utm
    band = channel_band(roi)
    fb = Recorder()
    r = processing.run("swathplan:compare", {
        "DEM": tif, "ROI": roi, "RESOLUTION": 0.5, "BANDS": 2, "SOUNDINGS": False, "AVOID": polygon_layer(
            "cable", [band]), "CLEARANCE": 2.0, "OUTPUT": "TEMPORARY_OUTPUT", "OUTPUT_HTML": str(tmp_path / "c.html")},
        feedback=fb)
    rows = {f["planner"]: f for f in r["OUTPUT"].getFeatures()}
    out = subprocess.run([cli_binary(), "compare", "--dem", tif, "--roi", roi, "--resolution", "0.5", "--bands", "2",
                          "--no-soundings", "--clearance", "2", "--avoid",
                          geojson_25830(str(tmp_path / "cable.geojson"), [band]), "--json", "--quiet"],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    ref = json.loads(out.stdout)
    assert set(rows) == {s["planner"] for s in ref}
    for s in ref:
        row = rows[s["planner"]]
        assert row["legs"] == s["legs"]
        assert row["closest_approach_m"] == s["safety"]["closest_approach_m"] >= 2.0
        assert row["min_depth_m"] == s["safety"]["min_depth_m"]
    assert any(i.startswith("No-go areas: cable (") for i in fb.infos), fb.infos
    assert no_temp_left()


# --- Sorties and fleets (ENDURANCE, ENDURANCE_KM, RESERVE, VESSELS, LAUNCH).

#: Sortie endurance for the harbour at RES (minutes): each of two vessels
#: needs three sorties (the longest return trip with the reserve: 7.4 min).
HARBOUR_ENDURANCE = 15
#: Two launch points on open water in the survey area (EPSG:25830), one
#: per vessel: near its north-west and south-east corners.
HARBOUR_LAUNCH = [(586350.0, 4801100.0), (586560.0, 4800850.0)]
#: A point of the raster without data (the strip east of the ROI).
HARBOUR_NODATA = (586640.0, 4801000.0)


def test_sortie_parameters_take_the_cli_defaults(tmp_path):
    """RESERVE and VESSELS default to the binary's capabilities (reserve_pct,
    vessels), as every other default; endurance and launch points are off."""
    caps = runner.capabilities()
    alg = QgsApplication.processingRegistry().algorithmById("swathplan:plan")
    assert alg.parameterDefinition("RESERVE").defaultValue() == caps["defaults"]["reserve_pct"] == 20
    assert alg.parameterDefinition("VESSELS").defaultValue() == caps["defaults"]["vessels"] == 1
    for name in ("ENDURANCE", "ENDURANCE_KM", "LAUNCH"):
        d = alg.parameterDefinition(name)
        assert d.flags() & d.FlagOptional and d.defaultValue() is None, name
    # Another binary's defaults are that binary's.
    newer = dict(caps)
    newer["defaults"] = dict(caps["defaults"], reserve_pct=15.0, vessels=2)
    try:
        set_binary(str(fake_binary(tmp_path, newer)))
        alg = QgsApplication.processingRegistry().createAlgorithmById("swathplan:plan")
        assert alg.parameterDefinition("RESERVE").defaultValue() == 15.0
        assert alg.parameterDefinition("VESSELS").defaultValue() == 2
    finally:
        set_binary(cli_binary())


def sorties_of(layer):
    """{vessel: [sortie of each leg in layer order]}."""
    out = {}
    for f in layer.getFeatures():
        out.setdefault(f["VESSEL"], []).append(f["SORTIE"])
    return out


def test_two_vessels_with_an_endurance_give_vessel_and_sortie_fields(harbour_utm, tmp_path):
    """The harbour with a sortie endurance, two vessels and a launch point
    each (a layer in the raster's CRS): the lines carry VESSEL and SORTIE,
    every sortie the CLI reports for each vessel is there with its legs,
    each sortie leaves from and returns to its vessel's launch point, the
    layer is styled by vessel, and the figures are the CLI's with the same
    flags."""
    tif, roi = harbour_utm
    project = QgsProject.instance()
    project.clear()
    fb = Recorder()
    launch = point_layer("slipways", HARBOUR_LAUNCH, "EPSG:25830")
    r = processing.runAndLoadResults("swathplan:plan", plan_params(
        tif, roi, ENDURANCE=HARBOUR_ENDURANCE, VESSELS=2, LAUNCH=launch, SOUNDINGS=False,
        SUMMARY=str(tmp_path / "s.json")), feedback=fb)
    with open(r["SUMMARY"]) as fh:
        split = json.load(fh)["sorties"]
    lines = [l for l in project.mapLayers().values() if isinstance(l, QgsVectorLayer)]
    assert len(lines) == 1
    layer = lines[0]
    assert [f.name() for f in layer.fields()] == [n for n, _ in LEG_FIELDS] + ["VESSEL", "SORTIE"]
    by_vessel = sorties_of(layer)
    assert sorted(by_vessel) == [1, 2]
    reported = {v["vessel"]: v for v in split["vessels"]}
    assert sorted(reported) == [1, 2]
    for v, sorties in by_vessel.items():
        want = [s["sortie"] for s in reported[v]["sorties"]]
        assert want == list(range(1, len(want) + 1)) and len(want) >= 2, (v, want)
        # Every sortie present, in order, with its legs; none elsewhere.
        assert sorted(set(sorties)) == want and sorties == sorted(sorties), (v, sorties)
        for s in reported[v]["sorties"]:
            assert sorties.count(s["sortie"]) == s["legs"], (v, s)
        assert len(sorties) == reported[v]["legs"]
    assert layer.featureCount() == r["legs"] == sum(v["legs"] for v in split["vessels"])
    assert r["sorties"] == split["sorties"] == sum(len(v) for v in (set(x) for x in by_vessel.values()))
    assert r["makespan_s"] == split["makespan_s"] > 0
    # Each sortie starts and ends at its vessel's launch point.
    for v, (x, y) in zip((1, 2), HARBOUR_LAUNCH):
        feats = [f for f in layer.getFeatures() if f["VESSEL"] == v]
        for s in set(f["SORTIE"] for f in feats):
            legs = [f for f in feats if f["SORTIE"] == s]
            first, last = legs[0].geometry().asPolyline()[0], legs[-1].geometry().asPolyline()[-1]
            for p in (first, last):
                assert abs(p.x() - x) < 0.01 and abs(p.y() - y) < 0.01, (v, s, p)
    # Styled by vessel: a categorized renderer on VESSEL in plan.png's colours.
    renderer = layer.renderer()
    assert isinstance(renderer, QgsCategorizedSymbolRenderer)
    assert renderer.classAttribute() == "VESSEL"
    cats = renderer.categories()
    assert [c.value() for c in cats] == [1, 2] and [c.label() for c in cats] == ["vessel 1", "vessel 2"]
    assert [c.symbol().color().name() for c in cats] == ["#e69f00", "#9467bd"]
    assert any(i.startswith("Vessel 2: ") for i in fb.infos) and any(i.startswith("Sorties: ") for i in fb.infos)
    # The plugin is a thin adapter: the CLI with the same flags splits alike.
    t = osr.CoordinateTransformation(_srs(25830), _srs(4326))
    flags = []
    for x, y in HARBOUR_LAUNCH:
        lon, lat, _ = t.TransformPoint(x, y)
        flags += ["--launch", "{:.9f},{:.9f}".format(lon, lat)]
    out = str(tmp_path / "cli")
    ref = cli_plan_with(tif, roi, out, "--bands", BANDS, "--endurance", HARBOUR_ENDURANCE, "--vessels", 2,
                        "--no-soundings", *flags)
    assert ref["sorties"] == split
    with open(os.path.join(out, "plan.geojson")) as fh:
        cli_legs = json.load(fh)["features"]
    assert [(x["properties"]["vessel"], x["properties"]["sortie"]) for x in cli_legs] == [
        (f["VESSEL"], f["SORTIE"]) for f in layer.getFeatures()]
    project.clear()
    assert no_temp_left()


def test_an_unsplit_plan_has_no_sortie_fields(harbour_utm):
    """Vessels 1 without an endurance (the defaults): no VESSEL or SORTIE,
    styled by aperture, no sortie figures."""
    tif, roi = harbour_utm
    project = QgsProject.instance()
    project.clear()
    r = processing.runAndLoadResults("swathplan:plan", plan_params(tif, roi, SOUNDINGS=False))
    layer = [l for l in project.mapLayers().values() if isinstance(l, QgsVectorLayer)][0]
    assert "VESSEL" not in layer.fields().names() and "SORTIE" not in layer.fields().names()
    assert isinstance(layer.renderer(), QgsGraduatedSymbolRenderer)
    assert r["sorties"] is None and r["makespan_s"] is None
    project.clear()


def test_bad_sortie_settings_give_one_line_and_write_nothing(harbour_utm, tmp_path):
    """Zero vessels, an endurance shorter than the longest return trip, a
    launch point on land or outside the raster, and more launch points than
    vessels: the CLI's one line, naming the parameter, and no layer."""
    tif, roi = harbour_utm
    cases = [
        (dict(VESSELS=0), "VESSELS"),
        (dict(VESSELS=-2), "VESSELS"),
        (dict(ENDURANCE=0.01, LAUNCH=point_layer("l", HARBOUR_LAUNCH[:1], "EPSG:25830")), "ENDURANCE"),
        (dict(ENDURANCE=HARBOUR_ENDURANCE, RESERVE=95), "RESERVE"),
        (dict(ENDURANCE=HARBOUR_ENDURANCE, LAUNCH=point_layer("l", [(0.0, 0.0)])), "LAUNCH"),
        (dict(ENDURANCE=HARBOUR_ENDURANCE, LAUNCH=point_layer("l", [HARBOUR_NODATA], "EPSG:25830")), "LAUNCH"),
        (dict(VESSELS=2, LAUNCH=point_layer("l", HARBOUR_LAUNCH + HARBOUR_LAUNCH[:1], "EPSG:25830")), "LAUNCH"),
    ]
    for i, (kw, param) in enumerate(cases):
        out = str(tmp_path / "out{}.gpkg".format(i))
        msg = failure(plan_params(tif, roi, SOUNDINGS=False, OUTPUT=out, **kw))
        print("sorties {}: {}".format(kw, msg))
        assert msg.startswith("SwathPlan refused the input:") and "\n" not in msg, (kw, msg)
        assert "({})".format(param) in msg and "--" not in msg, (kw, msg)
        assert not os.path.exists(out), kw
    # An empty launch layer is refused before the CLI runs.
    msg = failure(plan_params(tif, roi, ENDURANCE=HARBOUR_ENDURANCE, LAUNCH=point_layer("l", [])))
    assert "Sortie launch points has no points" in msg, msg
    assert no_temp_left()
