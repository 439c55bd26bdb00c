"""Fixtures for the plugin tests: a real QGIS application (headless), the
Processing framework with the SwathPlan provider registered and pointed at
the freshly built CLI, and the test's own rasters."""

import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
PLUGIN_PARENT = os.path.dirname(HERE)
REPO = os.path.dirname(PLUGIN_PARENT)
sys.path.insert(0, "/usr/share/qgis/python/plugins")
sys.path.insert(0, PLUGIN_PARENT)
os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

from qgis.core import QgsApplication  # noqa: E402

_app = None


def cli_binary():
    """The swathplan under test: $SWATHPLAN_BIN, else the release build."""
    b = os.environ.get("SWATHPLAN_BIN") or os.path.join(REPO, "target", "release", "swathplan")
    if not os.path.isfile(b):
        pytest.exit("no swathplan binary at {} (build it: cargo build --release -p swathplan)".format(b), 2)
    return b


@pytest.fixture(scope="session")
def qgis(tmp_path_factory):
    global _app
    QgsApplication.setPrefixPath("/usr", True)
    _app = QgsApplication([], False)
    _app.initQgis()
    from processing.core.Processing import Processing

    Processing.initialize()
    from swathplan.provider import SwathPlanProvider

    provider = SwathPlanProvider()
    assert QgsApplication.processingRegistry().addProvider(provider)
    set_binary(cli_binary())
    yield _app
    QgsApplication.processingRegistry().removeProvider(provider)


def set_binary(path):
    from processing.core.ProcessingConfig import ProcessingConfig
    from swathplan import runner

    # Assigned directly: the setting's own validator refuses missing files,
    # and a stale path (binary removed since) is one of the cases tested.
    ProcessingConfig.settings[runner.SETTING_BINARY].value = path
    # As Processing's options dialog does after a change: the algorithms
    # are rebuilt, with the planners and defaults of the new binary.
    provider = QgsApplication.processingRegistry().providerById("swathplan")
    if provider is not None:
        provider.refreshAlgorithms()


@pytest.fixture(scope="session")
def harbour(tmp_path_factory):
    """The built-in harbour scene (EPSG:25830 elevation GeoTIFF) and its
    survey area, made by the CLI under test."""
    d = tmp_path_factory.mktemp("harbour")
    tif, roi = str(d / "harbour.tif"), str(d / "harbour_roi.geojson")
    subprocess.run([cli_binary(), "scene", "harbour", "--out", tif, "--roi-out", roi], check=True,
                   capture_output=True)
    return tif, roi


def shared_data():
    """$SWATHPLAN_DATA, else ../shared/data beside the repository (as
    tests/cli.rs), when present."""
    p = os.environ.get("SWATHPLAN_DATA") or os.path.join(os.path.dirname(REPO), "shared", "data")
    return p if os.path.isdir(p) else None


@pytest.fixture
def workdir(tmp_path):
    return tmp_path
