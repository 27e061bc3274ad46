"""Every exception mjatt raises on purpose, in one module (pure Python: the laws may import it too).

Input errors — things the user can fix; ``str()`` is the one line the CLI prints before exit status 2:

* :class:`ScenarioError` — a scenario, scene or sweep file or a ``--set`` value;
* :class:`ResourceError` — a shipped model, scenario or scene name that does not exist;
* :class:`ModelLoadError` — an MJCF file that cannot be found or does not compile;
* :class:`ModelError` — an MJCF that compiles but lacks what its vehicle needs (names the vehicle);
* :class:`RecordingError` — a file that is not a readable mjatt recording;
* :class:`ParamError` — a law parameter outside what the law accepts.

Run outcomes: :class:`SimulationDiverged` (exit status 1); :class:`RecordingWriteError` (the recording
could not be written, e.g. a full disk: exit status 4, the intact prefix stays readable);
:class:`Interrupted` (SIGINT or SIGTERM: exit status 128 + the signal, 130 / 143);
:class:`EulerSingularityError` (an Euler-angle command or state at the angles' singularity).  Programming errors:
:class:`CallbackError` (misuse of the per-model MuJoCo callback registry).
"""

from __future__ import annotations

__all__ = ["MjattInputError", "ScenarioError", "ResourceError", "ModelLoadError", "ModelError", "RecordingError",
           "ParamError", "OutputError", "EulerSingularityError", "SimulationDiverged", "RecordingWriteError",
           "OutputWriteError", "Interrupted", "CallbackError"]


class MjattInputError(ValueError):
    """Base of the input errors: bad input the user can fix (CLI exit status 2)."""


class ScenarioError(MjattInputError):
    """Bad scenario, scene or sweep input; ``str()`` is the one line the user sees."""


class ResourceError(MjattInputError):
    """A model or scenario that does not exist; the message names it and what is available."""


class ModelLoadError(MjattInputError):
    """The model cannot be found or compiled; the message names the file and MuJoCo's reason."""


class ModelError(MjattInputError):
    """The MJCF does not have what its vehicle's adapter needs (the message names the vehicle and element)."""


class RecordingError(MjattInputError):
    """The file is missing or is not an mjatt recording; the message says which."""


class ParamError(MjattInputError):
    """A parameter value that the law does not accept; the message names it and what is allowed."""


class OutputError(MjattInputError):
    """An output path that cannot be used; the message names it and what to do."""


class EulerSingularityError(ValueError):
    """An Euler-angle command or attitude too close to the angles' singularity (bad input when a
    scenario's reference asks for it; a run outcome when a law's state reaches it)."""


class SimulationDiverged(RuntimeError):
    """The simulation blew up; ``time`` is the simulation time [s] of the failed control period."""

    def __init__(self, time: float, reason: str):
        super().__init__(f"simulation diverged at t = {time:.3f} s: {reason}")
        self.time = time
        self.reason = reason


class RecordingWriteError(RuntimeError):
    """Writing the recording failed (disk full, file size limit, I/O error); the run stopped there.  The
    file keeps its intact prefix (whole frames), which ``mjatt inspect`` reads."""


class OutputWriteError(RuntimeError):
    """An output other than a recording (a sweep's cases.jsonl, its results and summary) could not be
    written: disk full, file size limit, quota.  ``str()`` is the one line the user sees: what failed,
    what is kept, and how to go on."""


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM arrived during a run (``signum``); a KeyboardInterrupt, so everything that stops
    cleanly on Ctrl-C stops cleanly on SIGTERM too.  The CLI exits with 128 + ``signum``."""

    def __init__(self, signum: int):
        super().__init__(signum)  # args = (signum,): pickles and unpickles as itself
        self.signum = signum

    def __str__(self) -> str:
        import signal

        return signal.Signals(self.signum).name


class CallbackError(RuntimeError):
    """Misuse of the per-model callback registry (e.g. a handler installed twice)."""
