"""SwathPlan QGIS plugin: a Processing provider running the swathplan CLI."""


def classFactory(iface):
    from .plugin import SwathPlanPlugin

    return SwathPlanPlugin(iface)
