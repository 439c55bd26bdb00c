"""swathplan:plan — plan an MBES survey on a depth raster."""

import json
import os
from qgis.core import (
    QgsCoordinateReferenceSystem,
    QgsCoordinateTransform,
    QgsFeature,
    QgsFeatureSink,
    QgsField,
    QgsFields,
    QgsGeometry,
    QgsPointXY,
    QgsProcessing,
    QgsProcessingOutputNumber,
    QgsProcessingOutputString,
    QgsProcessingParameterFeatureSink,
    QgsWkbTypes,
)
from qgis.PyQt.QtCore import QVariant

from .. import runner, style
from .base import SwathPlanAlgorithm

#: Every leg attribute of plan.geojson (the export issue's schema), typed.
LEG_FIELDS = [
    ("leg_id", QVariant.Int),
    ("planner", QVariant.String),
    ("region", QVariant.Int),
    ("aperture_deg", QVariant.Double),
    ("swath_m", QVariant.Double),
    ("depth_min_m", QVariant.Double),
    ("depth_mean_m", QVariant.Double),
    ("depth_max_m", QVariant.Double),
    ("length_m", QVariant.Double),
    ("heading_deg", QVariant.Double),
    ("speed_ms", QVariant.Double),
    ("duration_s", QVariant.Double),
    ("logging", QVariant.Bool),
    ("kind", QVariant.String),
]

#: Summary figures returned in the results dict (the coverage ones are
#: absent when the plan was not evaluated).
SUMMARY_NUMBERS = [
    ("coverage_pct", "Swath coverage (%)"),
    ("sounding_coverage_pct", "Sounding coverage (%)"),
    ("overlap_pct", "Overlap (%)"),
    ("gap_area_m2", "Gap area (m²)"),
    ("path_length_m", "Path length (m)"),
    ("path_lower_bound_m", "Lower bound of path length (m)"),
    ("path_over_lower_bound", "Path / lower bound"),
    ("survey_length_m", "Logging length (m)"),
    ("survey_time_s", "Survey time (s)"),
    ("legs", "Legs"),
    ("survey_legs", "Survey legs"),
    ("aperture_changes", "Aperture changes"),
    ("gates", "Gates between regions"),
    ("footprint_width_m", "Footprint width W (m)"),
    ("plan_ms", "Planning time (ms)"),
]


#: Sortie figures returned in the results dict (summary.json's ``sorties``;
#: None for a plan not split into sorties).
SORTIE_NUMBERS = [
    ("sorties", "Sorties"),
    ("makespan_s", "Makespan: longest vessel time (s)"),
    ("total_s", "Time summed over the sorties (s)"),
    ("transit_share", "Transit share of the sorties"),
]


#: Safety figures returned in the results dict (summary.json's ``safety``
#: and ``avoid``; see SwathPlanAlgorithm.safety_report).
SAFETY_NUMBERS = [
    ("min_depth_m", "Shallowest water on the path (m)"),
    ("closest_approach_m", "Closest approach to land, nodata or no-go areas (m)"),
    ("avoid_areas", "No-go areas"),
    ("avoid_removed_m2", "Survey area removed by no-go areas (m²)"),
]


#: A split plan's fields (sorties, fleet), after LEG_FIELDS: the GeoJSON
#: properties ``vessel`` and ``sortie`` (from 1), named as the shapefile's.
SORTIE_FIELDS = [
    ("VESSEL", QVariant.Int, "vessel"),
    ("SORTIE", QVariant.Int, "sortie"),
]


def leg_fields(split=False):
    """The layer's fields; with ``split`` (a plan cut into sorties) VESSEL
    and SORTIE too."""
    fields = QgsFields()
    for name, kind in LEG_FIELDS:
        fields.append(QgsField(name, kind))
    if split:
        for name, kind, _key in SORTIE_FIELDS:
            fields.append(QgsField(name, kind))
    return fields


def read_legs(plan_geojson):
    """The features of the CLI's plan.geojson and whether the plan is split
    into sorties (its legs carry ``vessel``)."""
    with open(plan_geojson, encoding="utf-8") as fh:
        features = json.load(fh).get("features", [])
    split = any("vessel" in (f.get("properties") or {}) for f in features)
    return features, split


def summary_results(summary):
    """The summary figures for the results dict (None when not evaluated)."""
    out = {name: summary.get(name) for name, _label in SUMMARY_NUMBERS}
    out["regions"] = len(summary.get("regions") or [])
    out["planner"] = summary.get("planner")
    return out


def add_legs(sink, features, split, crs, context):
    """Features of the CLI's plan.geojson (WGS 84) into ``sink`` in ``crs``."""
    ct = QgsCoordinateTransform(QgsCoordinateReferenceSystem("EPSG:4326"), crs, context.transformContext())
    fields = leg_fields(split)
    n = 0
    for feat in features:
        coords = feat["geometry"]["coordinates"]
        f = QgsFeature(fields)
        f.setGeometry(QgsGeometry.fromPolylineXY([ct.transform(QgsPointXY(x, y)) for x, y in coords]))
        props = feat.get("properties") or {}
        values = [props.get(name) for name, _ in LEG_FIELDS]
        if split:
            values += [props.get(key) for _name, _kind, key in SORTIE_FIELDS]
        f.setAttributes(values)
        sink.addFeature(f, QgsFeatureSink.FastInsert)
        n += 1
    return n


def sortie_results(summary):
    """The split's figures for the results dict (None for an unsplit plan)."""
    s = summary.get("sorties") or {}
    return {name: s.get(name) for name, _label in SORTIE_NUMBERS}


def report_sorties(summary, feedback):
    """A feedback line per vessel and one for the fleet (split plans)."""
    s = summary.get("sorties")
    if not s:
        return
    for v in s.get("vessels") or []:
        feedback.pushInfo(
            "Vessel {}: {} sortie(s), {} legs, {:.1f} min ({:.1f} min survey, {:.1f} min transit)".format(
                v.get("vessel"), len(v.get("sorties") or []), v.get("legs"), (v.get("duration_s") or 0) / 60.0,
                (v.get("survey_s") or 0) / 60.0, (v.get("transit_s") or 0) / 60.0,
            )
        )
    feedback.pushInfo(
        "Sorties: {} in all, makespan {:.1f} min (longest vessel time), transit share {:.1f} %".format(
            s.get("sorties"), (s.get("makespan_s") or 0) / 60.0, 100.0 * (s.get("transit_share") or 0)
        )
    )


class PlanAlgorithm(SwathPlanAlgorithm):
    ABOUT = (
        "Plans a multibeam echo sounder survey over a depth raster: splits the area into depth regions, sets the "
        "aperture per region so the swath keeps the footprint width W = beams × spacing, and builds one continuous "
        "non-revisiting path (MDNUC) or a baseline. The path stays on safe water, out of the no-go areas and at least "
        "the clearance from land; the shallowest water and closest approach are reported. The survey lines come "
        "styled by aperture; the coverage raster counts swath passes per cell (0 = gap)."
    )

    def name(self):
        return "plan"

    def displayName(self):
        return "Plan MBES survey"

    def initAlgorithm(self, config=None):
        self.add_dem_params()
        self.add_roi_param()
        self.add_avoid_params()
        self.add_survey_params()
        self.add_sortie_params()
        self.add_sensor_params()
        self.add_eval_params()
        self.add(
            QgsProcessingParameterFeatureSink("OUTPUT", "Survey lines", QgsProcessing.TypeVectorLine),
            "one line per leg with its aperture (aperture_deg), swath width, depths, length, heading, speed, "
            "duration and whether it logs; in the raster's CRS (the UTM zone for geographic rasters). A plan split "
            "into sorties (Sortie endurance, Vessels) adds VESSEL and SORTIE (from 1) and is styled by vessel.",
        )
        self.add_coverage_output()
        self.add_json_output(
            "SUMMARY", "Summary (JSON)",
            "the full summary: regions with depth range and aperture, gates, aperture schedule, timings, warnings.",
        )
        for name, label in SUMMARY_NUMBERS:
            self.addOutput(QgsProcessingOutputNumber(name, label))
        self.addOutput(QgsProcessingOutputNumber("regions", "Depth regions"))
        self.addOutput(QgsProcessingOutputString("planner", "Planner"))
        for name, label in SAFETY_NUMBERS:
            self.addOutput(QgsProcessingOutputNumber(name, label))
        self.addOutput(QgsProcessingOutputString("avoid", "No-go areas"))
        for name, label in SORTIE_NUMBERS:
            self.addOutput(QgsProcessingOutputNumber(name, label))

    def process(self, parameters, context, feedback):
        tmp = self.temp_dir()
        working, args = self.dem_args(parameters, context, feedback, tmp)
        args += self.roi_args(parameters, context, working, tmp)
        args += self.avoid_args(parameters, context, working, tmp)
        args += self.survey_args(parameters, context)
        args += self.sortie_args(parameters, context)
        args += self.sensor_args(parameters, context)
        args += self.eval_args(parameters, context)
        out = os.path.join(tmp, "out")
        summary = runner.run_json(
            ["plan"] + args + ["--out", out, "--format", "geojson", "--progress", "json", "--json", "--png-width", "600"],
            feedback,
        )
        features, split = read_legs(runner.require(os.path.join(out, "plan.geojson"), "plan.geojson"))
        sink, dest = self.parameterAsSink(
            parameters, "OUTPUT", context, leg_fields(split), QgsWkbTypes.LineString, working.crs
        )
        add_legs(sink, features, split, working.crs, context)
        results = {"OUTPUT": dest}
        results.update(summary_results(summary))
        results.update(self.safety_report(summary, feedback))
        results.update(sortie_results(summary))
        report_sorties(summary, feedback)
        if context.willLoadLayerOnCompletion(dest):
            details = context.layerToLoadOnCompletionDetails(dest)
            details.name = "Survey lines ({})".format(summary.get("planner", "swathplan"))
            styler = style.VesselStyler if split else style.ApertureStyler
            details.setPostProcessor(styler.create())
        if summary.get("coverage_pct") is not None:
            self.write_coverage(parameters, context, out, results)
        self.write_json(parameters, "SUMMARY", context, os.path.join(out, "summary.json"), results)
        return results
