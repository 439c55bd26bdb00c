"""What the SwathPlan algorithms share: the parameters (with their help
text, units and survey meaning), the CLI arguments they become, the
temporary folder, and ``canExecute()``."""

import math
import os
import re
import shutil
import tempfile

from qgis.core import (
    QgsFeatureRequest,
    QgsProcessing,
    QgsProcessingAlgorithm,
    QgsProcessingException,
    QgsProcessingFeatureSourceDefinition,
    QgsProcessingParameterBand,
    QgsProcessingParameterBoolean,
    QgsProcessingParameterDefinition,
    QgsProcessingParameterEnum,
    QgsProcessingParameterFeatureSource,
    QgsProcessingParameterField,
    QgsProcessingParameterFileDestination,
    QgsProcessingParameterNumber,
    QgsProcessingParameterPoint,
    QgsProcessingParameterRasterDestination,
    QgsProcessingParameterRasterLayer,
    QgsProcessingParameterString,
    QgsProcessingUtils,
    QgsCoordinateReferenceSystem,
    QgsCoordinateTransform,
    QgsCsException,
    QgsPointXY,
    QgsVectorLayer,
    QgsWkbTypes,
)
from osgeo import gdal
from qgis.PyQt.QtGui import QIcon

from .. import inputs, runner, style

PLUGIN_DIR = os.path.dirname(os.path.dirname(__file__))
VALUES = ["auto", "depth", "elevation"]
BEAM_MODES = ["equiangular", "equidistant"]
_NUM = QgsProcessingParameterNumber
#: Parameter → key of the binary's ``capabilities`` defaults (the core's
#: setting id where there is one; ``flags`` maps those ids to CLI flags).
PARAM_SETTINGS = {
    "RESOLUTION": "resolution_m",
    "BEAMS": "beams",
    "APERTURE_MIN": "aperture_min_deg",
    "APERTURE_MAX": "aperture_max_deg",
    # Plan and Compare: a fixed-angle sonar's angle; Evaluate and Export:
    # the aperture of lines without one (both are the CLI's --aperture).
    "APERTURE": "aperture_deg",
    "DRAFT": "draft_m",
    "TIDE": "tide_m",
    "SPEED": "speed_ms",
    "TRANSIT_SPEED": "transit_speed_ms",
    "PING_RATE_MAX": "ping_rate_max_hz",
    "SOUND_SPEED": "sound_speed_ms",
    "CROSSLINES": "crosslines_pct",
    "MIN_DEPTH": "min_depth_m",
    "FACE_FACTOR": "face_factor",
    "DEPTH_BREAKS": "depth_breaks",
    "HEADING": "heading_deg",
    "MIN_REGION_FACES": "min_region_faces",
    "TRACK_ERROR_M": "track_error_m",
    "SEED": "seed",
    "PLANNER": "planner",
    "MAX_WAYPOINTS": "max_waypoints",
    "CLEARANCE": "clearance_m",
    "RUN_IN": "run_in_m",
    "RUN_OUT": "run_out_m",
    "AVOID_BUFFER": "avoid_buffer_m",
    "START": "start",
    "TURN_RADIUS": "turn_radius_m",
    "REVERSE": "reverse",
    "FIRST_LINE": "first_line",
    "RESUME_FROM": "resume_from",
    "SKIP_LANES": "skip_lanes",
    "ENDURANCE": "endurance_min",
    "ENDURANCE_KM": "endurance_km",
    "RESERVE": "reserve_pct",
    "VESSELS": "vessels",
    "LAUNCH": "launch",
}
_FLAG = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]*")


def default(key):
    """The binary's default for a ``capabilities`` key; None when the binary
    cannot be asked (the algorithm still loads, ``canExecute`` says why)."""
    caps = runner.capabilities_or_none()
    return caps["defaults"].get(key) if caps else None


def planner_items():
    """(names, labels, help) of the planners the binary offers."""
    infos = runner.planner_infos()
    if infos is None:
        names = runner.planners()
        return names, names, (
            "the planning method (the swathplan executable could not be asked for its planners; "
            "running the algorithm says why)."
        )
    names = [p["name"] for p in infos]
    labels = [p["label"] for p in infos]
    text = " ".join("<i>{}</i>: {}".format(p["label"], p["description"]) for p in infos)
    return names, labels, "the planning method. " + text


def enum_help(names):
    """The line every enum's help ends with: names and indexes accepted."""
    return " By name or index from scripts and qgis_process: {}.".format(
        ", ".join("{} = {}".format(n, i) for i, n in enumerate(names))
    )


def enum_indexes(value, names, multiple=False):
    """The indexes of ``value`` (a name, an index, or for ``multiple`` a list
    of them or a comma-separated string) among ``names``; None for an empty
    value; raises ValueError naming the bad item."""
    if value is None or value == "" or value == []:
        return None
    if not isinstance(value, (str, int, float, list, tuple)):
        return None  # e.g. a model's QgsProperty: QGIS's own handling
    items = value if isinstance(value, (list, tuple)) else [value]
    if multiple:
        items = [p for x in items for p in (str(x).split(",") if isinstance(x, str) else [x])]
    out = []
    for x in items:
        text = str(x).strip()
        if text.lower() in names:
            out.append(names.index(text.lower()))
            continue
        try:
            i = int(float(text))
        except ValueError:
            raise ValueError(text)
        if not 0 <= i < len(names) or float(text) != i:
            raise ValueError(text)
        out.append(i)
    return out if multiple else out[0]


class SwathPlanAlgorithm(QgsProcessingAlgorithm):
    """Base of the provider's algorithms."""

    #: One paragraph on what the algorithm does, shown above the parameters.
    ABOUT = ""

    def __init__(self):
        super().__init__()
        self._tmpdirs = []
        self._planner_names = []
        #: Enum parameter → the names its options are given by (index = option).
        self._enum_names = {}
        #: Temporary file path → the layer's name, for the CLI's messages.
        self._file_labels = {}

    def createInstance(self):
        return type(self)()

    def icon(self):
        return QIcon(os.path.join(PLUGIN_DIR, "icon.svg"))

    def canExecute(self):
        return runner.check()

    def checkParameterValues(self, parameters, context):
        # Without a working binary the parameters have no defaults (they
        # come from it); say what is wrong with the binary, not that a
        # parameter is empty.
        ok, msg = runner.check()
        if not ok:
            return False, msg
        # Enum parameters take their option's name as well as its index
        # (PLANNER=adaptive); QGIS's own check knows indexes only (3.22; and
        # static string enums of 3.24+ would refuse indexes), so it sees the
        # indexes the names stand for.
        checked = dict(parameters)
        for name, names in self._enum_names.items():
            if name not in checked:
                continue
            multiple = self.parameterDefinition(name).allowMultiple()
            try:
                idx = enum_indexes(checked[name], names, multiple)
            except ValueError as e:
                return False, "{}: '{}' is not one of {} (give the name or its index 0–{})".format(
                    name, e, ", ".join(names), len(names) - 1
                )
            if idx is not None:
                checked[name] = idx
        return super().checkParameterValues(checked, context)

    def enum_index(self, parameters, name, context):
        """The chosen option's index of an enum parameter given by name or
        index (a list of them for multiple-choice ones)."""
        names = self._enum_names[name]
        multiple = self.parameterDefinition(name).allowMultiple()
        try:
            idx = enum_indexes(parameters.get(name), names, multiple)
        except ValueError as e:
            raise QgsProcessingException(
                "{}: '{}' is not one of {} (give the name or its index)".format(name, e, ", ".join(names))
            )
        if idx is None:
            if multiple:
                return self.parameterAsEnums(parameters, name, context)
            return self.parameterAsEnum(parameters, name, context)
        return idx

    def enum(self, name, label, labels, names, default_index, help_text, advanced=False, multiple=False):
        """An enum parameter whose options are also accepted by ``names``."""
        self._enum_names[name] = [n.lower() for n in names]
        p = QgsProcessingParameterEnum(name, label, labels, allowMultiple=multiple, defaultValue=default_index)
        return self.add(p, help_text + enum_help(names), advanced)

    def shortHelpString(self):
        items = []
        for p in self.parameterDefinitions():
            text = p.help() if hasattr(p, "help") else ""
            if text:
                items.append("<li><b>{}</b>: {}</li>".format(p.description(), text))
        return "<p>{}</p><ul>{}</ul><p>Runs the <code>swathplan</code> command-line planner.</p>".format(
            self.ABOUT, "".join(items)
        )

    # -- parameters ----------------------------------------------------

    def add(self, param, help_text, advanced=False):
        if hasattr(param, "setHelp"):
            param.setHelp(help_text)
        if advanced:
            param.setFlags(param.flags() | QgsProcessingParameterDefinition.FlagAdvanced)
        self.addParameter(param)
        return param

    def number(self, name, label, kind, default, help_text, minimum=None, optional=False, advanced=False):
        p = _NUM(name, label, kind, default, optional)
        if minimum is not None:
            p.setMinimum(minimum)
        return self.add(p, help_text, advanced)

    def add_dem_params(self):
        self.add(
            QgsProcessingParameterRasterLayer("DEM", "Depth raster (DEM)"),
            "the prior bathymetry: any raster QGIS opens (GeoTIFF, BAG, …), depths or elevations in metres. "
            "Non-GeoTIFF and geographic rasters are converted by GDAL to a temporary GeoTIFF (local UTM zone).",
        )
        self.add(
            # Optional: QGIS 3.22's band parameter refuses a missing value
            # instead of taking its default.
            QgsProcessingParameterBand("BAND", "Band", 1, "DEM", optional=True),
            "the band holding depth; empty: band 1 (BAG: band 1 is elevation, band 2 uncertainty).",
        )
        self.enum(
            "VALUES", "Raster values", VALUES, VALUES, 0,
            "auto detects the convention and reports it; depth = positive down, elevation = positive up (water negative).",
        )

    def add_roi_param(self):
        self.add(
            QgsProcessingParameterFeatureSource(
                "ROI", "Survey area (ROI)", [QgsProcessing.TypeVectorPolygon], optional=True
            ),
            "polygon(s) to survey, any CRS (reprojected to the raster's); honours 'Selected features only'. "
            "Empty: the raster's data footprint.",
        )

    def add_avoid_params(self):
        """No-go areas, their buffer and the clearance (plan and compare)."""
        self.add(
            QgsProcessingParameterFeatureSource(
                "AVOID", "No-go areas", [QgsProcessing.TypeVectorPolygon], optional=True
            ),
            "polygon(s) the vessel stays out of that the raster does not show (cables, moorings, fish farms, "
            "restricted zones), any CRS; honours 'Selected features only'. They are cut from the survey area and "
            "every route goes round them; the summary lists each with the survey area it removed.",
        )
        self.number(
            "AVOID_BUFFER", "No-go area buffer (m)", _NUM.Double, default("avoid_buffer_m"),
            "grows every no-go area by this many metres before planning.", minimum=0.0,
        )
        self.number(
            "CLEARANCE", "Clearance (m)", _NUM.Double, default("clearance_m"),
            "the path keeps at least this far from land, nodata, water shallower than the minimum depth and the "
            "no-go areas, metres (position error plus half the beam); the closest approach is reported.",
            minimum=0.0,
        )

    def add_sensor_params(self, fixed_aperture=True):
        """The sonar and vessel; with ``fixed_aperture`` (Plan, Compare) the
        optional fixed angle of a fixed-angle head too."""
        self.number(
            "RESOLUTION", "Target sounding spacing (m)", _NUM.Double, default("resolution_m"),
            "spacing of soundings on the seabed, metres; with the beam count it fixes the footprint W = beams × spacing "
            "the planner keeps constant by changing the aperture with depth.", minimum=0.001,
        )
        self.number(
            "BEAMS", "Beams", _NUM.Integer, default("beams"),
            "number of beams across the multibeam fan.", minimum=2,
        )
        self.number(
            "APERTURE_MIN", "Smallest aperture (°)", _NUM.Double, default("aperture_min_deg"),
            "narrowest settable opening angle of the fan, degrees; deep water needs narrow fans.", minimum=0.1,
        )
        self.number(
            "APERTURE_MAX", "Largest aperture (°)", _NUM.Double, default("aperture_max_deg"),
            "widest settable opening angle, degrees; shallow water where even this is narrower than W is "
            "flagged as clamped.", minimum=0.1,
        )
        if fixed_aperture:
            self.number(
                "APERTURE", "Fixed aperture (°)", _NUM.Double, None,
                "for a sonar with one opening angle: that angle in degrees (between 0 and 180), set on every "
                "line at every depth, so the swath is 2·depth·tan(angle/2); the smallest and largest aperture "
                "then stay at their defaults (changing them as well is refused). Empty: the aperture is chosen "
                "per depth between the smallest and largest aperture.", minimum=0.0, optional=True,
            )
        self.number(
            "DRAFT", "Transducer draft (m)", _NUM.Double, default("draft_m"),
            "depth of the transducer below the surface, metres (reduces the water under it).",
        )
        self.number(
            "TIDE", "Tide (m)", _NUM.Double, default("tide_m"),
            "water level above the raster's datum during the survey, metres.",
        )
        self.number(
            "SPEED", "Survey speed (m/s)", _NUM.Double, default("speed_ms"),
            "vessel speed while logging, metres per second (sets survey time); lines in deep water are "
            "slowed below it where the ping rate needs it (see Maximum ping rate).", minimum=0.01,
        )
        self.number(
            "SOUND_SPEED", "Sound speed (m/s)", _NUM.Double, default("sound_speed_ms"),
            "speed of sound in the water, metres per second (sea water 1450-1550): the two-way travel time "
            "that limits the ping rate, for the survey speed and the coverage evaluation.", minimum=0.01,
            advanced=True,
        )

    def add_survey_params(self, planner=True):
        if planner:
            names, labels, help_text = planner_items()
            self._planner_names = names
            chosen = default("planner")
            self.enum("PLANNER", "Planner", labels, names, names.index(chosen) if chosen in names else 0, help_text)
        self.add(
            QgsProcessingParameterString("DEPTH_BREAKS", "Depth breaks (m)", optional=True),
            "depths in metres, shallow to deep, where the survey is split into regions with their own aperture, "
            "e.g. '15' or '10,20'. Empty: equal bands (see Number of depth bands).",
        )
        self.number(
            "BANDS", "Number of depth bands", _NUM.Integer, None,
            "split the depth range into this many equal bands (default {}) when no depth breaks are given.".format(
                default("bands")
            ),
            minimum=1, optional=True,
        )
        self.number(
            "MIN_DEPTH", "Minimum depth (m)", _NUM.Double, default("min_depth_m"),
            "water shallower than this (after tide and draft) is a no-go hole the boat stays out of, metres.",
        )
        self.add(
            QgsProcessingParameterPoint("START", "Launch point", optional=True),
            "where the boat is launched: the tour starts and ends nearest to it (any CRS), and with a sortie "
            "endurance or several vessels every sortie leaves and returns to it (unless Sortie launch points are "
            "given). Empty: a corner. With Resume from leg: where the vessel is now.",
        )
        if planner:
            self.add_order_params()
        self.number(
            "QUANTILE_BANDS", "Depth bands of equal area", _NUM.Integer, None,
            "split into this many bands with equal numbers of mesh faces instead.", minimum=1, optional=True,
            advanced=True,
        )
        self.number(
            "TRANSIT_SPEED", "Transit speed (m/s)", _NUM.Double, None,
            "speed on legs that do not log, metres per second. Empty: the survey speed.", minimum=0.01,
            optional=True, advanced=True,
        )
        self.number(
            "PING_RATE_MAX", "Maximum ping rate (Hz)", _NUM.Double, default("ping_rate_max_hz"),
            "the sonar's top ping rate, pings per second (default 50: shallow-water heads reach 50-60 Hz). "
            "Each line pings at the lower of this and c/2R (R the slant range to the outer beam at the "
            "line's deepest point) and is sailed at most at resolution x that rate, so pings stay a "
            "resolution apart along the line.", minimum=0.01, advanced=True,
        )
        self.number(
            "RUN_IN", "Run-in (m)", _NUM.Double, default("run_in_m"),
            "straight approach before each survey line on the line's heading, not logging, so the sonar and "
            "motion sensor are steady when logging starts (e.g. 15); shortened where safe water ends. 0: none.",
            minimum=0.0, advanced=True,
        )
        self.number(
            "RUN_OUT", "Run-out (m)", _NUM.Double, default("run_out_m"),
            "straight overrun after each survey line on its heading, not logging (e.g. 10). 0: none.",
            minimum=0.0, advanced=True,
        )
        self.number(
            "CROSSLINES", "Crosslines (% of main scheme)", _NUM.Double, default("crosslines_pct"),
            "check lines across the main scheme (at its length-weighted heading + 90°), spread evenly over "
            "the area and clipped to safe water, totalling at least this % of the main scheme's survey "
            "length; sailed after it as legs of kind crossline. 0: none.", minimum=0.0,
            advanced=True,
        )
        self.number(
            "HEADING", "Line heading (°)", _NUM.Double, None,
            "direction of lines and mesh from grid north, degrees. Empty: the ROI's main axis.", optional=True,
            advanced=True,
        )
        self.number(
            "FACE_FACTOR", "Mesh face factor", _NUM.Double, default("face_factor"),
            "mesh square side over footprint width W (the paper's rule 1.39; smaller = more overlap).",
            minimum=0.1, advanced=True,
        )
        self.number(
            "MAX_LEG", "Longest leg (m)", _NUM.Double, None,
            "split legs longer than this, metres. Empty: no limit.", minimum=1.0, optional=True, advanced=True,
        )
        self.number(
            "MIN_REGION_FACES", "Smallest region (faces)", _NUM.Integer, default("min_region_faces"),
            "depth regions with fewer mesh faces are merged into a neighbour.", minimum=1, advanced=True,
        )

    def add_order_params(self):
        """Line order and resume (Plan only; off by default)."""
        self.number(
            "TURN_RADIUS", "Turn radius (m)", _NUM.Double, default("turn_radius_m"),
            "the vessel's smallest turning radius, metres: the adaptive planner's turns, and the lane order "
            "of bf/mdbf with Skip lanes.", minimum=0.0, advanced=True,
        )
        self.add(
            QgsProcessingParameterBoolean("REVERSE", "Sail in reverse order", False),
            "sail the whole plan the other way: legs and their points reversed, each leg's aperture and speed "
            "kept, legs numbered 1..n along the new order. With a Launch point: a transit from it first.",
            advanced=True,
        )
        self.add(
            QgsProcessingParameterString("FIRST_LINE", "First line", optional=True),
            "start the survey at survey leg N (1, 2, ... among the survey legs of the plan without this) or at "
            "the end nearest a corner of the area: ne, nw, se, sw. Empty: the plan's own start.",
            advanced=True,
        )
        self.number(
            "RESUME_FROM", "Resume from leg", _NUM.Integer, None,
            "after a stop: only the legs from this leg_id of the full plan on, after a transit routed on safe "
            "water from the Launch point (where the vessel is now; required). The legs keep the full plan's "
            "ids; the transit is leg 0. Empty: the full plan.", optional=True, advanced=True,
        )
        self.add(
            QgsProcessingParameterBoolean("SKIP_LANES", "Skip lanes so turns fit", False),
            "bf, mdbf: visit the lanes in a skip order (every k-th lane, then back through the skipped ones) "
            "so every U-turn is at least twice the Turn radius wide.",
            advanced=True,
        )

    def order_args(self, parameters, context):
        a = ["--turn-radius", self.parameterAsDouble(parameters, "TURN_RADIUS", context)]
        if self.parameterAsBoolean(parameters, "REVERSE", context):
            a.append("--reverse")
        first = (self.parameterAsString(parameters, "FIRST_LINE", context) or "").strip()
        if first:
            a += ["--first-line", first]
        resume = self.opt_number(parameters, "RESUME_FROM", context, integer=True)
        if resume is not None:
            a += ["--resume-from", resume]
        if self.parameterAsBoolean(parameters, "SKIP_LANES", context):
            a.append("--skip-lanes")
        return a

    def add_sortie_params(self):
        """Sorties and fleets (Plan only; off by default): the CLI's
        --endurance, --endurance-km, --reserve, --vessels and --launch."""
        self.number(
            "ENDURANCE", "Sortie endurance (min)", _NUM.Double, None,
            "the most one sortie may last, minutes, reserve included (e.g. 90 for a battery USV): the plan is cut "
            "into sorties that each leave the launch point, sail whole survey lines and come back, the transits "
            "routed on safe water; fewest sorties, then least time. Empty: no time limit (one sortie per vessel).",
            optional=True,
        )
        self.number(
            "ENDURANCE_KM", "Sortie endurance (km)", _NUM.Double, None,
            "the most one sortie may sail, kilometres, reserve included (with Sortie endurance (min) both hold). "
            "Empty: no distance limit.", optional=True, advanced=True,
        )
        self.number(
            "RESERVE", "Sortie reserve (%)", _NUM.Double, default("reserve_pct"),
            "share of the sortie endurance kept back, % (0-90).", advanced=True,
        )
        self.number(
            "VESSELS", "Vessels", _NUM.Integer, default("vessels"),
            "share the survey between this many vessels, in contiguous parts of the area of balanced duration, "
            "each then cut into sorties with the endurance. With a split plan the survey lines get VESSEL and "
            "SORTIE fields (from 1) and are styled by vessel.",
        )
        self.add(
            QgsProcessingParameterFeatureSource(
                "LAUNCH", "Sortie launch points (one per vessel)", [QgsProcessing.TypeVectorPoint], optional=True
            ),
            "point layer, any CRS, on safe water; honours 'Selected features only': one point for every vessel, "
            "or one per vessel in the layer's feature order (vessel 1 = the first). Empty: the Launch point, "
            "else the plan's first point.",
        )

    def sortie_args(self, parameters, context):
        """--endurance, --endurance-km, --reserve, --vessels and one --launch
        lon,lat (WGS 84) per point of the LAUNCH layer. The values go to the
        CLI as given: it refuses bad ones (0 vessels, an endurance shorter
        than the longest return trip, a launch point on land) in one line."""
        a = []
        for name, flag in (("ENDURANCE", "--endurance"), ("ENDURANCE_KM", "--endurance-km")):
            v = self.opt_number(parameters, name, context)
            if v is not None:
                a += [flag, v]
        a += ["--reserve", self.parameterAsDouble(parameters, "RESERVE", context)]
        a += ["--vessels", self.parameterAsInt(parameters, "VESSELS", context)]
        for lon, lat in self.launch_points(parameters, context):
            a += ["--launch", "{:.9f},{:.9f}".format(lon, lat)]
        return a

    def launch_points(self, parameters, context):
        """(lon, lat) in WGS 84 of every point of the LAUNCH layer (each part
        of a multipoint), in feature order; [] when the parameter is empty."""
        if not self.given(parameters, "LAUNCH"):
            return []
        source = self.parameterAsSource(parameters, "LAUNCH", context)
        what = "Sortie launch points"
        if source is None:
            raise QgsProcessingException("{}: the layer cannot be read; check it or leave it empty".format(what))
        if not source.sourceCrs().isValid():
            raise QgsProcessingException(
                "{} has no valid CRS (unknown or missing); assign one (Layer Properties ▸ Source) and run "
                "again".format(what)
            )
        ct = QgsCoordinateTransform(
            source.sourceCrs(), QgsCoordinateReferenceSystem("EPSG:4326"), context.transformContext()
        )
        out = []
        for f in source.getFeatures():
            g = f.geometry()
            if g is None or g.isNull() or g.isEmpty():
                continue
            if QgsWkbTypes.geometryType(g.wkbType()) != QgsWkbTypes.PointGeometry:
                continue
            for v in g.vertices():
                try:
                    p = ct.transform(QgsPointXY(v.x(), v.y()))
                except QgsCsException:
                    p = None
                if p is None or not (math.isfinite(p.x()) and math.isfinite(p.y())):
                    raise QgsProcessingException(
                        "{}: feature {} cannot be reprojected from {} to WGS 84; check the layer's CRS".format(
                            what, f.id(), source.sourceCrs().authid() or "its CRS"
                        )
                    )
                out.append((p.x(), p.y()))
        if not out:
            raise QgsProcessingException(
                "{} has no points to use (with 'Selected features only', select at least one); leave it empty to "
                "launch from the Launch point".format(what)
            )
        return out

    def add_eval_params(self, switch=True):
        if switch:
            self.add(
                QgsProcessingParameterBoolean("EVALUATE", "Simulate coverage", True),
                "ray-cast the swath on the seabed to measure coverage (needed for the coverage raster and %).",
                advanced=True,
            )
        self.add(
            QgsProcessingParameterBoolean("SOUNDINGS", "Simulate soundings", True),
            "also count individual soundings per cell (slower); off: swath coverage only.", advanced=True,
        )
        self.enum(
            "BEAM_MODE", "Beam spacing", BEAM_MODES, BEAM_MODES, 0,
            "equiangular or equidistant beams of the simulated sonar.", advanced=True,
        )
        self.number(
            "TRACK_ERROR_M", "Cross-track error σ (m)", _NUM.Double, default("track_error_m"),
            "standard deviation of a simulated steering error, metres (0 = on the line).", minimum=0.0,
            advanced=True,
        )
        self.number("SEED", "Random seed", _NUM.Integer, default("seed"), "seed of the simulated steering error.", minimum=0,
                    advanced=True)

    def add_lines_params(self):
        self.add(
            QgsProcessingParameterFeatureSource("INPUT", "Survey lines", [QgsProcessing.TypeVectorLine]),
            "line layer to use, any CRS; honours 'Selected features only'. Transit legs (logging = false) are "
            "kept but not scored.",
        )
        self.add(
            QgsProcessingParameterField(
                "APERTURE_FIELD", "Aperture field (°)", "aperture_deg", "INPUT",
                QgsProcessingParameterField.Numeric, optional=True,
            ),
            "numeric field with the aperture set on each line, degrees (a SwathPlan plan layer has aperture_deg).",
        )
        self.number(
            "APERTURE", "Fixed aperture (°)", _NUM.Double, None,
            "aperture for lines without a value in the aperture field, degrees.", minimum=0.1, optional=True,
        )

    def add_coverage_output(self):
        self.add(
            QgsProcessingParameterRasterDestination("COVERAGE", "Coverage", optional=True, createByDefault=True),
            "swath passes per cell at the target spacing (0 = gap, 65535 = outside the survey area).",
        )

    def add_json_output(self, name, label, help_text):
        self.add(
            QgsProcessingParameterFileDestination(
                name, label, "JSON files (*.json)", optional=True, createByDefault=False
            ),
            help_text,
        )

    # -- outputs -------------------------------------------------------

    def write_coverage(self, parameters, context, out, results):
        """The CLI's coverage.tif to the COVERAGE destination, if one is set."""
        dest = self.parameterAsOutputLayer(parameters, "COVERAGE", context)
        if not dest:
            return
        src = runner.require(os.path.join(out, "coverage.tif"), "coverage.tif")
        if dest.lower().endswith((".tif", ".tiff")):
            shutil.copyfile(src, dest)
        elif gdal.Translate(dest, src) is None:
            raise runner.OutputMissing("GDAL could not write {} ({})".format(dest, gdal.GetLastErrorMsg()))
        results["COVERAGE"] = dest
        if context.willLoadLayerOnCompletion(dest):
            context.layerToLoadOnCompletionDetails(dest).setPostProcessor(style.CoverageStyler.create())

    def write_json(self, parameters, name, context, src, results):
        """The CLI's JSON file ``src`` to the file destination ``name``, if set."""
        dest = self.parameterAsFileOutput(parameters, name, context)
        if dest:
            shutil.copyfile(runner.require(src, os.path.basename(src)), dest)
            results[name] = dest

    # -- arguments -----------------------------------------------------

    def temp_dir(self):
        d = tempfile.mkdtemp(prefix="swathplan-", dir=QgsProcessingUtils.tempFolder())
        self._tmpdirs.append(d)
        return d

    def cleanup(self):
        for d in self._tmpdirs:
            shutil.rmtree(d, ignore_errors=True)
        self._tmpdirs = []

    def execute_cli(self, parameters, context, feedback):
        """Checks the binary, runs ``self.process`` and always removes the
        temporary files."""
        self._file_labels = {}
        try:
            runner.version()
            return self.process(parameters, context, feedback)
        except runner.SwathPlanError as e:
            # sip passes only the QgsProcessingException class itself to
            # QGIS as a processing error (a Python subclass shows up as a
            # traceback), so the kind travels in the message.
            message = self.name_parameters(str(e)) if isinstance(e, runner.InputRejected) else str(e)
            raise QgsProcessingException(self.name_files(message)) from e
        finally:
            self.cleanup()

    def name_parameters(self, message):
        """The CLI's message with each flag it names replaced by the
        parameter that sets it here (``--resolution`` → 'Target sounding
        spacing (m)' (RESOLUTION)); flags of no parameter stay."""
        caps = runner.capabilities_or_none() or {}
        flags = caps.get("flags", {})
        by_flag = {}
        for param, key in PARAM_SETTINGS.items():
            d = self.parameterDefinition(param)
            if key in flags and d is not None:
                by_flag[flags[key]] = "'{}' ({})".format(d.description(), param)
        return _FLAG.sub(lambda m: by_flag.get(m.group(0), m.group(0)), message)

    def processAlgorithm(self, parameters, context, feedback):
        return self.execute_cli(parameters, context, feedback)

    @staticmethod
    def given(parameters, name):
        v = parameters.get(name)
        return v is not None and v != "" and not (hasattr(v, "isNull") and v.isNull())

    def opt_number(self, parameters, name, context, integer=False):
        if not self.given(parameters, name):
            return None
        if integer:
            return self.parameterAsInt(parameters, name, context)
        return self.parameterAsDouble(parameters, name, context)

    def dem_args(self, parameters, context, feedback, tmp):
        layer = self.parameterAsRasterLayer(parameters, "DEM", context)
        band = self.parameterAsInt(parameters, "BAND", context) or 1
        working = inputs.prepare_raster(layer, band, tmp, context, feedback)
        values = VALUES[self.enum_index(parameters, "VALUES", context)]
        return working, ["--dem", working.path, "--band", working.band, "--values", values]

    def polygon_file(self, parameters, name, what, context, working, tmp, file_name):
        """The polygon layer ``name`` (selected features when so chosen) as
        GeoJSON in the working raster's CRS at ``tmp/file_name``; None when
        the parameter is empty."""
        if not self.given(parameters, name):
            return None
        # swathplan repairs a self-intersecting polygon itself and says so
        # in a warning with the repaired area (as the CLI and the web page
        # do); QGIS's default check would refuse a hand-drawn bow-tie outright.
        context.setInvalidGeometryCheck(QgsFeatureRequest.GeometryNoCheck)
        source = self.parameterAsSource(parameters, name, context)
        if source is None:
            raise QgsProcessingException("{}: the layer cannot be read; check it or leave it empty".format(what))
        path = os.path.join(tmp, file_name)
        inputs.write_features(source, working.epsg, context, path, what, QgsWkbTypes.PolygonGeometry)
        return path

    def roi_args(self, parameters, context, working, tmp):
        path = self.polygon_file(parameters, "ROI", "ROI", context, working, tmp, "roi.geojson")
        return ["--roi", path] if path else []

    def avoid_args(self, parameters, context, working, tmp):
        """--avoid (with its buffer) and --clearance; the CLI's name of the
        no-go file (its path) is shown as the layer's name."""
        a = ["--clearance", self.parameterAsDouble(parameters, "CLEARANCE", context)]
        path = self.polygon_file(parameters, "AVOID", "No-go areas", context, working, tmp, "avoid.geojson")
        if path:
            self._file_labels[path] = self.layer_name(parameters, "AVOID", context) or "No-go areas"
            a += ["--avoid", path, "--avoid-buffer", self.parameterAsDouble(parameters, "AVOID_BUFFER", context)]
        return a

    def layer_name(self, parameters, name, context):
        """The name of the layer a vector parameter points at, or None."""
        value = parameters.get(name)
        if isinstance(value, QgsProcessingFeatureSourceDefinition):
            # 'Selected features only': parameterAsVectorLayer gives None.
            value = value.source.staticValue()
        if isinstance(value, QgsVectorLayer):
            layer = value
        else:
            layer = QgsProcessingUtils.mapLayerFromString(str(value or ""), context)
        return layer.name() if layer is not None and layer.name() else None

    def name_files(self, text):
        """``text`` with the temporary files' paths replaced by the names
        of the layers they were written from (the CLI names a file by its
        path: 'PATH: the no-go area 'PATH' covers …')."""
        for path, label in self._file_labels.items():
            text = text.replace(path + ": ", "No-go areas ({}): ".format(label)).replace(path, label)
        return text

    def report_avoid(self, summary, feedback):
        """A feedback line listing the summary's no-go areas with their
        areas and the survey area they removed."""
        areas = summary.get("avoid") or []
        if areas:
            feedback.pushInfo("No-go areas: {}; {:.0f} m² of survey area removed in all".format(
                "; ".join("{} ({:.0f} m², {:.0f} m² of survey area removed)".format(
                    self.name_files(str(x.get("name"))), x.get("area_m2") or 0.0, x.get("removed_m2") or 0.0)
                    for x in areas),
                sum(x.get("removed_m2") or 0.0 for x in areas),
            ))
        return areas

    def safety_report(self, summary, feedback):
        """The summary's safety figures for the results dict, with a
        feedback line on the no-go areas and one on the closest approach."""
        safety = summary.get("safety") or {}
        areas = self.report_avoid(summary, feedback)
        if safety:
            feedback.pushInfo("Safety: shallowest water on the path {} m, closest approach to land, nodata or a "
                              "no-go area {} m (clearance {} m)".format(
                                  _fmt(safety.get("min_depth_m")), _fmt(safety.get("closest_approach_m")),
                                  _fmt(safety.get("clearance_m"))))
        return {
            "min_depth_m": safety.get("min_depth_m"),
            "closest_approach_m": safety.get("closest_approach_m"),
            "avoid_areas": len(areas),
            "avoid_removed_m2": sum(x.get("removed_m2") or 0.0 for x in areas),
            "avoid": "; ".join(self.name_files(str(x.get("name"))) for x in areas),
        }

    def sensor_args(self, parameters, context, fixed_aperture=True):
        """The sonar's flags. With a Fixed aperture (``fixed_aperture``:
        Plan, Compare) ``--aperture``, and the limits only where they differ
        from their defaults, so the CLI refuses the two kinds together."""
        a = [
            "--resolution", self.parameterAsDouble(parameters, "RESOLUTION", context),
            "--beams", self.parameterAsInt(parameters, "BEAMS", context),
            "--draft", self.parameterAsDouble(parameters, "DRAFT", context),
            "--tide", self.parameterAsDouble(parameters, "TIDE", context),
            "--speed", self.parameterAsDouble(parameters, "SPEED", context),
            "--sound-speed", self.parameterAsDouble(parameters, "SOUND_SPEED", context),
        ]
        fixed = self.opt_number(parameters, "APERTURE", context) if fixed_aperture else None
        if fixed is not None:
            a += ["--aperture", fixed]
        for name, flag in (("APERTURE_MIN", "--aperture-min"), ("APERTURE_MAX", "--aperture-max")):
            v = self.parameterAsDouble(parameters, name, context)
            if fixed is None or v != self.parameterDefinition(name).defaultValue():
                a += [flag, v]
        return a

    def survey_args(self, parameters, context, planner=True):
        a = []
        if planner:
            a += ["--planner", self._planner_names[self.enum_index(parameters, "PLANNER", context)]]
        breaks = (self.parameterAsString(parameters, "DEPTH_BREAKS", context) or "").strip()
        bands = self.opt_number(parameters, "BANDS", context, integer=True)
        quantile = self.opt_number(parameters, "QUANTILE_BANDS", context, integer=True)
        if sum(x is not None and x != "" for x in (breaks or None, bands, quantile)) > 1:
            raise QgsProcessingException(
                "Give one of Depth breaks, Number of depth bands and Depth bands of equal area, not several"
            )
        if breaks:
            try:
                values = [float(x) for x in breaks.replace(";", ",").replace(" ", ",").split(",") if x]
            except ValueError:
                raise QgsProcessingException(
                    "Depth breaks '{}' are not numbers; give metres separated by commas, e.g. 10,20".format(breaks)
                )
            a += ["--depth-breaks", ",".join(repr(v) for v in values)]
        if bands is not None:
            a += ["--bands", bands]
        if quantile is not None:
            a += ["--quantile-bands", quantile]
        a += ["--min-depth", self.parameterAsDouble(parameters, "MIN_DEPTH", context)]
        a += ["--ping-rate-max", self.parameterAsDouble(parameters, "PING_RATE_MAX", context)]
        a += ["--run-in", self.parameterAsDouble(parameters, "RUN_IN", context)]
        a += ["--run-out", self.parameterAsDouble(parameters, "RUN_OUT", context)]
        a += ["--crosslines", self.parameterAsDouble(parameters, "CROSSLINES", context)]
        a += ["--face-factor", self.parameterAsDouble(parameters, "FACE_FACTOR", context)]
        a += ["--min-region-faces", self.parameterAsInt(parameters, "MIN_REGION_FACES", context)]
        for name, flag in (("TRANSIT_SPEED", "--transit-speed"), ("HEADING", "--heading"), ("MAX_LEG", "--max-leg")):
            v = self.opt_number(parameters, name, context)
            if v is not None:
                a += [flag, v]
        if self.given(parameters, "START"):
            p = self.parameterAsPoint(parameters, "START", context, QgsCoordinateReferenceSystem("EPSG:4326"))
            a += ["--start", "{:.9f},{:.9f}".format(p.x(), p.y())]
        if planner:
            a += self.order_args(parameters, context)
        return a

    def eval_args(self, parameters, context, switch=True):
        if switch and not self.parameterAsBoolean(parameters, "EVALUATE", context):
            return ["--no-evaluate"]
        a = [
            "--beam-mode", BEAM_MODES[self.enum_index(parameters, "BEAM_MODE", context)],
            "--track-error-m", self.parameterAsDouble(parameters, "TRACK_ERROR_M", context),
            "--seed", self.parameterAsInt(parameters, "SEED", context),
        ]
        if not self.parameterAsBoolean(parameters, "SOUNDINGS", context):
            a.append("--no-soundings")
        return a

    def lines_file(self, parameters, context, epsg, path):
        """The INPUT lines (selected ones when so chosen) as GeoJSON in
        EPSG:``epsg``, the aperture field as aperture_deg; returns the
        fixed-aperture arguments."""
        source = self.parameterAsSource(parameters, "INPUT", context)
        if source is None:
            raise QgsProcessingException("Survey lines: the layer cannot be read")
        names = source.fields().names()
        field = self.parameterAsString(parameters, "APERTURE_FIELD", context) or ""
        if field == "aperture_deg" and field not in names:
            field = ""  # the default names a SwathPlan plan layer's field; other layers may lack it
        fixed = self.opt_number(parameters, "APERTURE", context)
        if not field and fixed is None:
            raise QgsProcessingException(
                "Give the aperture: an Aperture field (the layer has no aperture_deg) or a Fixed aperture"
            )
        if field and field not in names:
            raise QgsProcessingException("Survey lines have no field '{}'; choose another Aperture field".format(field))

        def props(f):
            out = {}
            for key in ("speed_ms", "logging", "leg_id"):
                if key in names and f[key] is not None and not _is_null(f[key]):
                    out[key] = bool(f[key]) if key == "logging" else f[key]
            if field and not _is_null(f[field]):
                out["aperture_deg"] = float(f[field])
            return out

        inputs.write_features(source, epsg, context, path, "Survey lines", QgsWkbTypes.LineGeometry, props)
        return ["--aperture", fixed] if fixed is not None else []


def _fmt(v):
    return "–" if v is None else "{:.2f}".format(v)


def _is_null(v):
    return v is None or (hasattr(v, "isNull") and v.isNull())
