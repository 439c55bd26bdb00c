"""swathplan:evaluate — score any line layer on the seabed."""

import os

from qgis.core import QgsProcessingOutputNumber

from .. import runner
from .base import SwathPlanAlgorithm

NUMBERS = [
    ("coverage_pct", "Swath coverage (%)"),
    ("sounding_coverage_pct", "Sounding coverage (%)"),
    ("overlap_pct", "Overlap (%)"),
    ("soundings_per_cell", "Soundings per cell"),
    ("gap_area_m2", "Gap area (m²)"),
]


class EvaluateAlgorithm(SwathPlanAlgorithm):
    ABOUT = (
        "Scores any survey line plan — from SwathPlan, another planner or drawn by hand — on the seabed: ray-casts "
        "the swath of each line with its aperture on the depth raster and reports swath and sounding coverage, "
        "overlap and the gaps, with the coverage raster."
    )

    def name(self):
        return "evaluate"

    def displayName(self):
        return "Evaluate survey lines"

    def initAlgorithm(self, config=None):
        self.add_lines_params()
        self.add_dem_params()
        self.add_roi_param()
        self.add_sensor_params(fixed_aperture=False)
        self.add_eval_params(switch=False)
        self.add_coverage_output()
        self.add_json_output("REPORT", "Evaluation (JSON)", "the figures as JSON.")
        for name, label in NUMBERS:
            self.addOutput(QgsProcessingOutputNumber(name, label))
        self.addOutput(QgsProcessingOutputNumber("legs", "Lines scored"))
        self.addOutput(QgsProcessingOutputNumber("path_length_m", "Path length (m)"))

    def process(self, parameters, context, feedback):
        tmp = self.temp_dir()
        working, args = self.dem_args(parameters, context, feedback, tmp)
        args += self.roi_args(parameters, context, working, tmp)
        lines = os.path.join(tmp, "lines.geojson")
        args += self.lines_file(parameters, context, working.epsg, lines)
        args += self.sensor_args(parameters, context, fixed_aperture=False)
        args += self.eval_args(parameters, context, switch=False)
        out = os.path.join(tmp, "out")
        report = runner.run_json(
            ["evaluate", "--plan", lines] + args + ["--out", out, "--progress", "json", "--json"], feedback
        )
        cov = report.get("coverage") or {}
        results = {name: cov.get(name) for name, _ in NUMBERS}
        results["legs"] = report.get("legs")
        results["path_length_m"] = report.get("path_length_m")
        self.write_coverage(parameters, context, out, results)
        self.write_json(parameters, "REPORT", context, os.path.join(out, "evaluation.json"), results)
        return results
