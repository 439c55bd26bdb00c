"""swathplan:compare — every planner on the same input, as a table and an
HTML report."""

import base64
import html
import os

from qgis.core import (
    QgsFeature,
    QgsFeatureSink,
    QgsField,
    QgsFields,
    QgsProcessingParameterFeatureSink,
    QgsProcessingParameterFileDestination,
    QgsWkbTypes,
    QgsProcessing,
    QgsCoordinateReferenceSystem,
)
from qgis.PyQt.QtCore import QVariant

from .. import runner
from .base import SwathPlanAlgorithm

#: Table columns: name, type, label, value from a summary.
COLUMNS = [
    ("planner", QVariant.String, "planner", lambda s: s.get("planner")),
    ("coverage_pct", QVariant.Double, "coverage %", lambda s: s.get("coverage_pct")),
    ("sounding_coverage_pct", QVariant.Double, "sounding coverage %",
     lambda s: s.get("sounding_coverage_pct")),
    ("overlap_pct", QVariant.Double, "overlap %", lambda s: s.get("overlap_pct")),
    ("path_length_m", QVariant.Double, "path length (m)", lambda s: s.get("path_length_m")),
    ("path_over_lower_bound", QVariant.Double, "path / lower bound", lambda s: s.get("path_over_lower_bound")),
    ("survey_time_min", QVariant.Double, "survey time (min)", lambda s: s.get("survey_time_s", 0.0) / 60.0),
    ("legs", QVariant.Int, "legs", lambda s: s.get("legs")),
    ("aperture_changes", QVariant.Int, "aperture changes", lambda s: s.get("aperture_changes")),
    ("regions", QVariant.Int, "depth regions", lambda s: len(s.get("regions") or [])),
    ("min_depth_m", QVariant.Double, "shallowest water (m)", lambda s: (s.get("safety") or {}).get("min_depth_m")),
    ("closest_approach_m", QVariant.Double, "closest approach (m)",
     lambda s: (s.get("safety") or {}).get("closest_approach_m")),
    ("plan_ms", QVariant.Double, "plan (ms)", lambda s: s.get("plan_ms")),
]


def report_html(rows, png_path):
    def cell(v):
        if isinstance(v, float):
            return "{:.2f}".format(v)
        return html.escape("–" if v is None else str(v))

    head = "".join("<th>{}</th>".format(html.escape(c[2])) for c in COLUMNS)
    body = "".join(
        "<tr>{}</tr>".format("".join("<td>{}</td>".format(cell(c[3](s))) for c in COLUMNS)) for s in rows
    )
    img = ""
    if png_path and os.path.isfile(png_path):
        with open(png_path, "rb") as fh:
            img = '<p><img alt="the plans side by side" style="max-width:100%" src="data:image/png;base64,{}"/></p>'.format(
                base64.b64encode(fh.read()).decode("ascii")
            )
    return (
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>SwathPlan planner comparison</title>"
        "<style>body{font-family:sans-serif}table{border-collapse:collapse}td,th{border:1px solid #999;"
        "padding:3px 8px;text-align:right}</style></head><body><h1>SwathPlan planner comparison</h1>"
        "<table><tr>" + head + "</tr>" + body + "</table>" + img + "</body></html>"
    )


class CompareAlgorithm(SwathPlanAlgorithm):
    ABOUT = (
        "Runs every planner swathplan has (MDNUC, NUC, back-and-forth, multi-depth back-and-forth, …) on the same "
        "raster, area and sonar, and tabulates coverage, path length, survey time, legs and aperture changes, with "
        "the same no-go areas and clearance for each and their shallowest water and closest approach; the HTML "
        "report adds the plans side by side."
    )

    def name(self):
        return "compare"

    def displayName(self):
        return "Compare planners"

    def initAlgorithm(self, config=None):
        self.add_dem_params()
        self.add_roi_param()
        self.add_avoid_params()
        self.add_survey_params(planner=False)
        self.add_sensor_params()
        self.add_eval_params()
        self.add(
            QgsProcessingParameterFeatureSink("OUTPUT", "Comparison table", QgsProcessing.TypeVector),
            "one row per planner (no geometry).",
        )
        self.add(
            QgsProcessingParameterFileDestination(
                "OUTPUT_HTML", "Comparison report (HTML)", "HTML files (*.html)", optional=True, createByDefault=True
            ),
            "the table and the pictures of the plans, one file.",
        )

    def process(self, parameters, context, feedback):
        tmp = self.temp_dir()
        working, args = self.dem_args(parameters, context, feedback, tmp)
        args += self.roi_args(parameters, context, working, tmp)
        args += self.avoid_args(parameters, context, working, tmp)
        args += self.survey_args(parameters, context, planner=False)
        args += self.sensor_args(parameters, context)
        args += self.eval_args(parameters, context)
        out = os.path.join(tmp, "out")
        rows = runner.run_json(
            ["compare"] + args + ["--out", out, "--progress", "json", "--json", "--png-width", "700"],
            feedback,
            # compare runs every planner the binary has.
            rounds=len(runner.planners()),
        )
        fields = QgsFields()
        for name, kind, _, _ in COLUMNS:
            fields.append(QgsField(name, kind))
        sink, dest = self.parameterAsSink(
            parameters, "OUTPUT", context, fields, QgsWkbTypes.NoGeometry, QgsCoordinateReferenceSystem()
        )
        for s in rows:
            f = QgsFeature(fields)
            f.setAttributes([c[3](s) for c in COLUMNS])
            sink.addFeature(f, QgsFeatureSink.FastInsert)
        if rows:
            self.report_avoid(rows[0], feedback)  # the same areas for every planner
        results = {"OUTPUT": dest}
        path = self.parameterAsFileOutput(parameters, "OUTPUT_HTML", context)
        if path:
            with open(path, "w", encoding="utf-8") as fh:
                fh.write(report_html(rows, os.path.join(out, "compare.png")))
            results["OUTPUT_HTML"] = path
        return results
