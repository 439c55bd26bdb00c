"""The SwathPlan Processing provider: its setting (the swathplan binary)
and its algorithms."""

import os

from qgis.core import QgsProcessingProvider
from qgis.PyQt.QtGui import QIcon

from . import runner
from .algorithms.compare import CompareAlgorithm
from .algorithms.evaluate import EvaluateAlgorithm
from .algorithms.export import ExportAlgorithm
from .algorithms.plan import PlanAlgorithm

ICON = os.path.join(os.path.dirname(__file__), "icon.svg")


class SwathPlanProvider(QgsProcessingProvider):
    def id(self):
        return "swathplan"

    def name(self):
        return "SwathPlan"

    def longName(self):
        return "SwathPlan depth-aware MBES survey planner"

    def icon(self):
        return QIcon(ICON)

    def svgIconPath(self):
        return ICON

    def load(self):
        from processing.core.ProcessingConfig import ProcessingConfig, Setting

        ProcessingConfig.settingIcons[self.name()] = self.icon()
        ProcessingConfig.addSetting(
            Setting(
                self.name(),
                runner.SETTING_BINARY,
                "swathplan executable (empty: swathplan on PATH, else the one bundled with the plugin for this system)",
                "",
                valuetype=Setting.FILE,
            )
        )
        ProcessingConfig.readSettings()
        self.refreshAlgorithms()
        return True

    def unload(self):
        from processing.core.ProcessingConfig import ProcessingConfig

        ProcessingConfig.removeSetting(runner.SETTING_BINARY)

    def loadAlgorithms(self):
        for alg in (PlanAlgorithm(), EvaluateAlgorithm(), CompareAlgorithm(), ExportAlgorithm()):
            self.addAlgorithm(alg)

    def supportedOutputRasterLayerExtensions(self):
        return ["tif"]

    def defaultRasterFileExtension(self):
        return "tif"
