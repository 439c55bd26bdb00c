"""Styles applied when the results load, through
``QgsProcessingLayerPostProcessorInterface`` as QGIS's own algorithms do:
survey lines graduated by aperture (the KML export's blue-to-red ramp, one
legend class per aperture when there are few), a plan split into sorties
categorized by vessel (plan.png's vessel colours), coverage by pass count
with gaps in magenta."""

from qgis.core import (
    QgsCategorizedSymbolRenderer,
    QgsClassificationEqualInterval,
    QgsColorRampShader,
    QgsGraduatedSymbolRenderer,
    QgsLineSymbol,
    QgsProcessingLayerPostProcessorInterface,
    QgsRasterLayer,
    QgsRasterShader,
    QgsRendererCategory,
    QgsRendererRange,
    QgsSingleBandPseudoColorRenderer,
    QgsVectorLayer,
)
from qgis.PyQt.QtGui import QColor

FIELD = "aperture_deg"
#: Up to this many distinct apertures get one legend class each.
MAX_EXACT_CLASSES = 8


def ramp(t):
    """Blue (narrow) to red (wide), as crate/core/src/export/kml.rs."""
    return QColor.fromHsvF(max(0.0, min(1.0, 1.0 - t)) * 240.0 / 360.0, 0.9, 1.0)


def _symbol(colour):
    s = QgsLineSymbol.createSimple({"line_width": "0.8", "line_color": colour.name(), "capstyle": "round"})
    return s


def aperture_renderer(layer):
    """A graduated renderer on aperture_deg for ``layer`` (None without the
    field or values)."""
    idx = layer.fields().indexOf(FIELD)
    if idx < 0:
        return None
    values = sorted(float(v) for v in layer.uniqueValues(idx) if v is not None and not _null(v))
    if not values:
        return None
    if len(values) <= MAX_EXACT_CLASSES:
        ranges = []
        n = len(values)
        for i, v in enumerate(values):
            lo = v - 0.005 if i == 0 else (values[i - 1] + v) / 2.0
            hi = v + 0.005 if i == n - 1 else (v + values[i + 1]) / 2.0
            ranges.append(
                QgsRendererRange(lo, hi, _symbol(ramp(i / max(1, n - 1))), "aperture {:.1f}°".format(v))
            )
        r = QgsGraduatedSymbolRenderer(FIELD, ranges)
    else:
        r = QgsGraduatedSymbolRenderer(FIELD)
        r.setSourceSymbol(_symbol(QColor("black")))
        r.setClassificationMethod(QgsClassificationEqualInterval())
        r.updateClasses(layer, 6)
        n = len(r.ranges())
        for i, rg in enumerate(r.ranges()):
            r.updateRangeSymbol(i, _symbol(ramp(i / max(1, n - 1))))
            r.updateRangeLabel(i, "aperture {:.1f}–{:.1f}°".format(rg.lowerValue(), rg.upperValue()))
    return r


VESSEL_FIELD = "VESSEL"
#: The vessels' colours in plan.png: vessel v is the region palette's entry
#: v - 1 (crate/core/src/render/colour.rs, ``region``; render/mod.rs,
#: ``sortie_colour``), repeating after ten.
VESSEL_PALETTE = [
    (230, 159, 0),
    (148, 103, 189),
    (213, 94, 0),
    (240, 228, 66),
    (140, 86, 75),
    (204, 121, 167),
    (23, 190, 207),
    (188, 189, 34),
    (127, 127, 127),
    (214, 39, 40),
]


def vessel_colour(vessel):
    """plan.png's colour of ``vessel`` (from 1)."""
    return QColor(*VESSEL_PALETTE[(int(vessel) - 1) % len(VESSEL_PALETTE)])


def vessel_renderer(layer):
    """A categorized renderer on VESSEL, one class per vessel in its
    plan.png colour (None without the field or values)."""
    idx = layer.fields().indexOf(VESSEL_FIELD)
    if idx < 0:
        return None
    vessels = sorted(int(v) for v in layer.uniqueValues(idx) if v is not None and not _null(v))
    if not vessels:
        return None
    categories = [QgsRendererCategory(v, _symbol(vessel_colour(v)), "vessel {}".format(v)) for v in vessels]
    return QgsCategorizedSymbolRenderer(VESSEL_FIELD, categories)


def coverage_renderer(layer):
    """Pass counts: 0 magenta (gap), then light to dark blue; 65535 is the
    raster's nodata (outside the survey area)."""
    items = [
        QgsColorRampShader.ColorRampItem(0, QColor("#ff00ff"), "gap (0 passes)"),
        QgsColorRampShader.ColorRampItem(1, QColor("#c6dbef"), "1 pass"),
        QgsColorRampShader.ColorRampItem(2, QColor("#6baed6"), "2 passes"),
        QgsColorRampShader.ColorRampItem(3, QColor("#2171b5"), "3 passes"),
        QgsColorRampShader.ColorRampItem(65534, QColor("#08306b"), "4 or more passes"),
    ]
    shader = QgsColorRampShader(0, 65534)
    shader.setColorRampType(QgsColorRampShader.Discrete)
    shader.setColorRampItemList(items)
    rs = QgsRasterShader()
    rs.setRasterShaderFunction(shader)
    return QgsSingleBandPseudoColorRenderer(layer.dataProvider(), 1, rs)


def _null(v):
    return hasattr(v, "isNull") and v.isNull()


class _Styler(QgsProcessingLayerPostProcessorInterface):
    """Gives a loaded layer of ``layer_type`` the renderer ``render(layer)``
    returns (None leaves its style). The interface object must outlive the
    algorithm run (Python would collect it), so each class keeps the last
    one, as QGIS's algorithms do."""

    instance = None
    layer_type = QgsVectorLayer

    @staticmethod
    def render(layer):
        return None

    def postProcessLayer(self, layer, context, feedback):
        if isinstance(layer, self.layer_type):
            r = self.render(layer)
            if r is not None:
                layer.setRenderer(r)
                layer.triggerRepaint()

    @classmethod
    def create(cls):
        cls.instance = cls()
        return cls.instance


class ApertureStyler(_Styler):
    """Survey lines of a plan: by aperture."""

    render = staticmethod(aperture_renderer)


class VesselStyler(_Styler):
    """Survey lines of a plan split into sorties: by vessel."""

    render = staticmethod(vessel_renderer)


class CoverageStyler(_Styler):
    """The coverage raster: by pass count."""

    layer_type = QgsRasterLayer
    render = staticmethod(coverage_renderer)
