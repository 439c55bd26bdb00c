"""swathplan:export — navigation and GIS files from a line layer."""

import os

from qgis.core import (
    QgsCoordinateReferenceSystem,
    QgsCoordinateTransform,
    QgsProcessingException,
    QgsProcessingOutputNumber,
    QgsProcessingOutputString,
    QgsProcessingParameterFolderDestination,
    QgsProcessingParameterNumber,
    QgsProcessingParameterRasterLayer,
)

from .. import inputs, runner
from .base import SwathPlanAlgorithm, default

FORMATS = ["lnw", "waypoints", "plan", "shp", "kml", "geojson", "csv", "rtz"]
FORMAT_LABELS = [
    "HYPACK line file (.lnw)",
    "ArduPilot mission (QGC WPL .waypoints)",
    "QGroundControl mission (.plan)",
    "Shapefile (.shp)",
    "Google Earth (.kml)",
    "GeoJSON (WGS 84)",
    "Legs table (legs.csv)",
    "ECDIS route (IEC 61174 RTZ, .rtz)",
]


class ExportAlgorithm(SwathPlanAlgorithm):
    ABOUT = (
        "Writes the files a survey boat needs from a line layer (a SwathPlan plan, possibly edited): HYPACK lines "
        "with the aperture in each line name, ArduPilot/QGroundControl missions thinned to the autopilot's "
        "waypoint limit (kept on water when a depth raster is given), an ECDIS route (IEC 61174 RTZ), and "
        "shapefile, KML, GeoJSON and CSV."
    )

    def name(self):
        return "export"

    def displayName(self):
        return "Export survey lines"

    def initAlgorithm(self, config=None):
        self.add_lines_params()
        self.number(
            "SPEED", "Survey speed (m/s)", QgsProcessingParameterNumber.Double, default("speed_ms"),
            "speed for lines without a speed_ms value, metres per second.", minimum=0.01,
        )
        self.enum("FORMATS", "Formats", FORMAT_LABELS, FORMATS, [0, 1, 2], "the files to write (several: FORMATS=lnw,kml).",
                  multiple=True)
        self.number(
            "MAX_WAYPOINTS", "Most mission items", QgsProcessingParameterNumber.Integer, default("max_waypoints"),
            "autopilot mission limit (home included; ArduPilot Rover stores 700 on many boards); longer paths "
            "are thinned (Douglas–Peucker, leg ends kept).", minimum=3,
        )
        self.add(
            QgsProcessingParameterRasterLayer("DEM", "Depth raster (optional)", optional=True),
            "with it, thinned mission segments never cut over land; the files are then in its CRS.",
        )
        self.add(
            QgsProcessingParameterFolderDestination("OUTPUT_FOLDER", "Output folder"),
            "where the files go (plan.lnw, plan.waypoints, plan.plan, …).",
        )
        self.addOutput(QgsProcessingOutputString("FILES", "Files written"))
        self.addOutput(QgsProcessingOutputNumber("legs", "Lines"))
        self.addOutput(QgsProcessingOutputNumber("waypoints", "Mission items"))
        self.addOutput(QgsProcessingOutputNumber("waypoints_dropped", "Vertices dropped by thinning"))

    def process(self, parameters, context, feedback):
        tmp = self.temp_dir()
        folder = self.parameterAsString(parameters, "OUTPUT_FOLDER", context)
        chosen = [FORMATS[i] for i in self.enum_index(parameters, "FORMATS", context)]
        if not chosen:
            raise QgsProcessingException("Formats: choose at least one file to write")
        args = []
        if self.given(parameters, "DEM"):
            layer = self.parameterAsRasterLayer(parameters, "DEM", context)
            working = inputs.prepare_raster(layer, 1, tmp, context, feedback)
            epsg = working.epsg
            args += ["--dem", working.path]
        else:
            epsg = self._projected_epsg(parameters, context)
            args += ["--crs", "EPSG:{}".format(epsg)]
        lines = os.path.join(tmp, "lines.geojson")
        args += self.lines_file(parameters, context, epsg, lines)
        report = runner.run_json(
            ["export", "--plan", lines, "--out", folder, "--format", ",".join(chosen),
             "--speed", self.parameterAsDouble(parameters, "SPEED", context),
             "--max-waypoints", self.parameterAsInt(parameters, "MAX_WAYPOINTS", context),
             "--progress", "json", "--json"] + args,
            feedback,
        )
        files = [os.path.join(folder, f) for f in report.get("files", [])]
        for f in files:
            runner.require(f, os.path.basename(f))
        return {
            "OUTPUT_FOLDER": folder,
            "FILES": ";".join(files),
            "legs": report.get("legs"),
            "waypoints": report.get("waypoints"),
            "waypoints_dropped": report.get("waypoints_dropped"),
        }

    def _projected_epsg(self, parameters, context):
        """The lines' own CRS when it is projected with an EPSG code, else
        the UTM zone of their centre."""
        source = self.parameterAsSource(parameters, "INPUT", context)
        crs = source.sourceCrs()
        from osgeo import osr

        srs = osr.SpatialReference()
        if crs.isValid() and srs.ImportFromWkt(crs.toWkt(QgsCoordinateReferenceSystem.WKT_PREFERRED_GDAL)) == 0:
            code = inputs.horizontal_epsg(srs)
            if code:
                return code
        ct = QgsCoordinateTransform(crs, QgsCoordinateReferenceSystem("EPSG:4326"), context.transformContext())
        c = ct.transform(source.sourceExtent().center())
        return inputs.utm_epsg(c.x(), c.y())
