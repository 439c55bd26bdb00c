"""Running the ``swathplan`` command-line planner the way QGIS's own
external-tool providers do (GDAL, qgis-processing-r): the binary path is a
Processing setting, ``--version`` checks it, ``capabilities --json`` tells
the planners, progress stages and defaults, the process runs without a
shell, its ``--progress json`` lines (JSON Lines on stderr, see
crate/cli/src/progress.rs) drive the feedback, cancelling kills it, and each
kind of failure raises its own exception carrying the CLI's one-line
message.
"""

import json
import os
import queue
import shutil
import subprocess
import sys
import threading

from qgis.core import QgsProcessingException

SETTING_BINARY = "SWATHPLAN_BINARY"
PLUGIN_DIR = os.path.dirname(__file__)
#: The four planners every swathplan has; the binary lists all of its own
#: (``capabilities``).
DEFAULT_PLANNERS = ["mdnuc", "nuc", "bf", "mdbf"]
#: The planner menu's order in earlier versions of this plugin. Processing
#: stores an enum parameter as its index (models, history), so these keep
#: their places and planners a binary adds go after them.
_MENU_ORDER = DEFAULT_PLANNERS + ["mdnuc+", "adaptive"]

# The stages of one plan when the binary cannot be asked (``capabilities``
# lists them); the coverage simulation, most of the run time, gets the bar
# after _PLAN_SHARE.
_STAGES = ["mesh", "regions", "gates", "tour", "path", "legs", "coverage"]
_PLAN_SHARE = 0.3

#: Process id of the last run (tests check a cancelled run is gone).
last_pid = None


class SwathPlanError(QgsProcessingException):
    """Any failure of a SwathPlan run."""


class BinaryNotFound(SwathPlanError):
    """No swathplan executable where the setting, the plugin or PATH point."""


class BinaryBroken(SwathPlanError):
    """The executable exists but does not run (``--version`` fails)."""


class InputRejected(SwathPlanError):
    """The CLI refused an input (exit code 2); the message names the fix."""


class PlannerFailed(SwathPlanError):
    """The CLI failed inside (exit code 1)."""


class Cancelled(SwathPlanError):
    """The user cancelled; the process was stopped."""


class Crashed(SwathPlanError):
    """The process died (signal) or exited with an unknown code."""


class OutputMissing(SwathPlanError):
    """The run succeeded but a file it must write is not there."""


def configured_binary():
    """The path in the Processing setting ('' when unset)."""
    try:
        from processing.core.ProcessingConfig import ProcessingConfig

        value = ProcessingConfig.getSetting(SETTING_BINARY)
    except Exception:  # Processing not initialised (plain scripts)
        value = None
    return (value or "").strip()


#: The binaries a plugin zip carries (qgis-plugin/build.sh --bundle), by
#: (sys.platform prefix, machine): static musl Linux and mingw Windows.
BUNDLED = {
    ("linux", "x86_64"): os.path.join("bin", "linux-x86_64", "swathplan"),
    ("win32", "x86_64"): os.path.join("bin", "windows-x86_64", "swathplan.exe"),
}
_MACHINES = {"amd64": "x86_64", "x86_64": "x86_64", "x64": "x86_64"}


def system_key(platform=None, machine=None):
    """(system, machine) of the running QGIS, as the keys of BUNDLED."""
    import platform as _platform

    platform = platform or sys.platform
    machine = (machine or _platform.machine() or "").lower()
    system = "linux" if platform.startswith("linux") else platform
    return system, _MACHINES.get(machine, machine)


def install_hint(key=None):
    """One line: what to install when no swathplan is found."""
    system, machine = key or system_key()
    if (system, machine) in BUNDLED:
        return (
            "The swathplan executable was not found: reinstall the plugin zip (it carries {}), put swathplan "
            "on PATH, or set its path in Settings ▸ Options ▸ Processing ▸ Providers ▸ SwathPlan".format(
                BUNDLED[(system, machine)].replace(os.sep, "/")
            )
        )
    name = {"darwin": "macOS", "linux": "Linux", "win32": "Windows"}.get(system, system)
    return (
        "The plugin zip has no swathplan for {} {} (only Linux and Windows on x86-64): build it with Rust, "
        "'cargo install --path crate/cli' in a SwathPlan source folder (it lands on PATH), or set its path in "
        "Settings ▸ Options ▸ Processing ▸ Providers ▸ SwathPlan".format(name, machine)
    )


def bundled_binary(key=None):
    """The binary the plugin zip carries for this system, if any (None on
    other systems or when the zip has none). Restores its executable bit:
    QGIS's "Install from ZIP" drops it."""
    rel = BUNDLED.get(key or system_key())
    if rel is None:
        return None
    p = os.path.join(PLUGIN_DIR, rel)
    if not os.path.isfile(p):
        return None
    if not os.access(p, os.X_OK):
        try:
            os.chmod(p, os.stat(p).st_mode | 0o755)
        except OSError:
            return None
        if not os.access(p, os.X_OK):
            return None
    return p


def find_binary():
    """The executable to run: the setting, else ``swathplan`` on PATH, else
    the one bundled for this system."""
    configured = configured_binary()
    if configured:
        if os.path.isfile(configured) and os.access(configured, os.X_OK):
            return configured
        raise BinaryNotFound(
            "The swathplan executable set in Settings ▸ Options ▸ Processing ▸ Providers ▸ "
            "SwathPlan ({}) does not exist or is not executable; correct the "
            "path or clear it to use the one on PATH or the bundled one".format(configured)
        )
    found = shutil.which("swathplan") or bundled_binary()
    if not found:
        raise BinaryNotFound(install_hint())
    return found


def _no_window():
    return {"creationflags": 0x08000000} if sys.platform == "win32" else {}


def version(binary=None):
    """``swathplan --version`` of the binary (e.g. 'swathplan 0.1.0')."""
    binary = binary or find_binary()
    try:
        out = subprocess.run(
            [binary, "--version"],
            stdin=subprocess.DEVNULL,
            capture_output=True,
            text=True,
            timeout=30,
            **_no_window()
        )
    except (OSError, subprocess.SubprocessError) as e:
        raise BinaryBroken("{} does not run ({}); reinstall swathplan".format(binary, e))
    text = (out.stdout or "").strip()
    if out.returncode != 0 or not text.startswith("swathplan"):
        raise BinaryBroken(
            "{} --version failed (exit {}: {}); it is not a working swathplan".format(
                binary, out.returncode, (out.stderr or text).strip()[:200]
            )
        )
    return text


def check():
    """(ok, message) for ``canExecute()``: the binary runs and says what it
    offers."""
    try:
        text = version()
        capabilities()
        return True, text
    except SwathPlanError as e:
        return False, str(e)


_capabilities_cache = {}


class CapabilitiesMissing(SwathPlanError):
    """The binary runs but cannot say what it offers (``capabilities --json``)."""


def _binary_key(binary):
    try:
        return binary, os.path.getmtime(binary)
    except OSError:
        return binary, None


def capabilities(binary=None):
    """``swathplan capabilities --json`` of the binary: planners (name,
    label, description), formats, progress stages, defaults (by the core's
    setting ids) and the flag of each setting. Cached per binary path (and
    modification time). Raises a SwathPlanError when there is no working
    binary; see ``capabilities_or_none`` for load time."""
    binary = binary or find_binary()
    key = _binary_key(binary)
    if key not in _capabilities_cache:
        try:
            out = subprocess.run(
                [binary, "capabilities", "--json"],
                stdin=subprocess.DEVNULL,
                capture_output=True,
                text=True,
                timeout=30,
                **_no_window()
            )
        except (OSError, subprocess.SubprocessError) as e:
            raise BinaryBroken("{} does not run ({}); reinstall swathplan".format(binary, e))
        try:
            caps = json.loads(out.stdout) if out.returncode == 0 else None
        except ValueError:
            caps = None
        if not isinstance(caps, dict) or not caps.get("planners") or not caps.get("defaults"):
            raise CapabilitiesMissing(
                "{} capabilities --json failed (exit {}: {}); this plugin needs a swathplan with the "
                "'capabilities' command, install the version the plugin came with".format(
                    binary, out.returncode, (out.stderr or out.stdout or "").strip()[:200]
                )
            )
        _capabilities_cache[key] = caps
    return _capabilities_cache[key]


def capabilities_or_none():
    """``capabilities()``, or None when the binary is missing or broken:
    QGIS builds every algorithm when the provider loads, before the user
    can fix the binary setting, so the dialogs must build without it
    (``canExecute`` then says what is wrong)."""
    try:
        return capabilities()
    except SwathPlanError:
        return None


def planner_infos():
    """The binary's planners (name, label, description) in menu order: the
    ones earlier plugin versions offered at their old places, then the
    others in the binary's order. None without a working binary."""
    caps = capabilities_or_none()
    if caps is None:
        return None

    def place(p):
        n = p["name"]
        return _MENU_ORDER.index(n) if n in _MENU_ORDER else len(_MENU_ORDER)

    return sorted(caps["planners"], key=place)  # stable: new ones keep the binary's order


def planners():
    """The names of the planners the installed CLI offers, in menu order,
    else the four every version has."""
    infos = planner_infos()
    if infos is None:
        return list(DEFAULT_PLANNERS)
    return [p["name"] for p in infos]


def stages():
    """The progress stage names of one plan, in the order it runs them."""
    caps = capabilities_or_none()
    return list(caps["stages"]) if caps and caps.get("stages") else list(_STAGES)


class _Progress:
    """Maps the CLI's stage/fraction records onto 0–100 for ``rounds``
    consecutive plans (compare runs one per planner)."""

    def __init__(self, feedback, rounds):
        self.feedback = feedback
        all_stages = stages()
        self.coverage = "coverage"
        self.stages = [st for st in all_stages if st != self.coverage]
        self.rounds = max(1, rounds)
        self.round = 0
        self.last_stage = None
        self.best = 0.0

    def update(self, stage, fraction):
        first = self.stages[0] if self.stages else None
        if stage == first and self.last_stage not in (None, first):
            self.round = min(self.round + 1, self.rounds - 1)
        if stage != self.last_stage:
            self.feedback.setProgressText("SwathPlan: {}".format(stage))
        self.last_stage = stage
        f = min(max(float(fraction), 0.0), 1.0)
        if stage in self.stages:
            within = _PLAN_SHARE * (self.stages.index(stage) + f) / len(self.stages)
        elif stage == self.coverage:
            within = _PLAN_SHARE + (1.0 - _PLAN_SHARE) * f
        else:  # not in the binary's own list: keep the bar where it is
            return
        overall = 100.0 * (self.round + within) / self.rounds
        # Monotone: the autopilot thinning re-scores coverage after the plan.
        if overall > self.best:
            self.best = overall
            self.feedback.setProgress(overall)


def _warn(feedback, text):
    if hasattr(feedback, "pushWarning"):
        feedback.pushWarning(text)
    else:
        feedback.reportError(text, False)


def run(args, feedback, rounds=1):
    """Runs ``swathplan ARGS`` (a list, no shell) and returns its stdout.

    Progress and notes from ``--progress json`` go to ``feedback``; the
    process is killed when ``feedback.isCanceled()``; failures raise the
    exception of their kind with the CLI's message."""
    global last_pid
    binary = find_binary()
    cmd = [binary] + [str(a) for a in args]
    feedback.pushCommandInfo(" ".join(cmd))
    try:
        proc = subprocess.Popen(
            cmd,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            encoding="utf-8",
            errors="replace",
            bufsize=1,
            **_no_window()
        )
    except OSError as e:
        raise BinaryBroken("{} does not start ({}); reinstall swathplan".format(binary, e))
    last_pid = proc.pid
    lines = queue.Queue()
    stdout = []

    def pump_stderr():
        for line in proc.stderr:
            lines.put(line)
        lines.put(None)

    def pump_stdout():
        stdout.append(proc.stdout.read())

    threads = [threading.Thread(target=pump_stderr, daemon=True), threading.Thread(target=pump_stdout, daemon=True)]
    for t in threads:
        t.start()
    progress = _Progress(feedback, rounds)
    errors = []
    done = False
    while not done:
        if feedback is not None and feedback.isCanceled():
            proc.kill()
            proc.wait()
            proc.stdout.close()
            proc.stderr.close()
            raise Cancelled("SwathPlan run cancelled; swathplan (pid {}) was stopped".format(proc.pid))
        try:
            line = lines.get(timeout=0.1)
        except queue.Empty:
            continue
        if line is None:
            done = True
            continue
        line = line.strip()
        if not line:
            continue
        try:
            rec = json.loads(line)
        except ValueError:
            rec = None
        if isinstance(rec, dict) and "stage" in rec:
            progress.update(rec["stage"], rec.get("fraction", 0.0))
        elif isinstance(rec, dict) and "timing" in rec:
            # Wall time of one step of the run: for the debug log only.
            feedback.pushDebugInfo("SwathPlan {}: {} ms".format(rec["timing"], rec.get("ms")))
        elif isinstance(rec, dict) and "message" in rec:
            msg = str(rec["message"])
            if msg.startswith("warning:"):
                _warn(feedback, msg)
            else:
                feedback.pushInfo(msg)
        else:
            if line.startswith("error:"):
                errors.append(line[len("error:"):].strip())
            else:
                feedback.pushConsoleInfo(line)
    code = proc.wait()
    for t in threads:
        t.join(timeout=5)
    proc.stdout.close()
    proc.stderr.close()
    message = errors[-1] if errors else "no message"
    if code == 0:
        return "".join(stdout)
    if code == 2:
        raise InputRejected("SwathPlan refused the input: {}".format(message))
    if code == 130:
        raise Cancelled("SwathPlan run cancelled: {}".format(message))
    if code == 1:
        raise PlannerFailed("SwathPlan failed: {}".format(message))
    if code < 0:
        raise Crashed("swathplan was killed by signal {} ({})".format(-code, message))
    raise Crashed("swathplan exited with code {}: {}".format(code, message))


def run_json(args, feedback, rounds=1):
    """``run`` for commands given ``--json``: the parsed stdout."""
    text = run(args, feedback, rounds)
    try:
        return json.loads(text)
    except ValueError:
        raise PlannerFailed("swathplan printed no JSON summary (got {!r})".format(text[:200]))


def require(path, what):
    """The path of an output the CLI must have written."""
    if not os.path.isfile(path):
        raise OutputMissing("swathplan finished but wrote no {} ({})".format(what, path))
    return path
