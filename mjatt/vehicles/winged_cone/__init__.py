"""The winged-cone hypersonic vehicle of paper 004 (NASA Langley generic winged cone): a rigid body whose
aerodynamic forces and moments come from the paper's polynomials in a per-run MuJoCo passive callback
(``models_xml/winged_cone.xml``).  CLI and scenarios also accept the name ``hypersonic``.

Its folder: ``aero.py`` (the name of :mod:`mjatt.winged_cone_aero`: the polynomials, frames and signs;
pure numpy — the laws import it from there),
``callback.py`` (the passive force, the Python reference), ``compiled.py`` (the same force compiled
with numba, the default), ``adapter.py`` (MjData ↔
:class:`~mjatt.vehicles.winged_cone.state.HypersonicState`), ``state.py``, ``metrics.py``,
``references.py``, ``analytic.py`` (the flight-path equations in scipy) and ``crosscheck.py``, ``env.py``.
"""

from mjatt.vehicles.base import Vehicle

_P = __name__

VEHICLE = Vehicle(
    name="winged_cone",
    title="winged-cone hypersonic vehicle, aerodynamics in a passive callback (paper 004)",
    adapter=f"{_P}.adapter:WingedConeAdapter",
    model="winged_cone",
    controller="ippdsc_ndo",
    reference="hypersonic_attitude",
    references=f"{_P}.references:REFERENCES",
    metrics=f"{_P}.metrics:winged_cone_metrics",
    metric_docs=f"{_P}.metrics:HYPERSONIC_METRIC_DOCS",
    metric_stream=f"{_P}.metrics:WingedConeMetrics",
    plant=f"{_P}.adapter:PLANT",
    moved_keys=f"{_P}.adapter:MOVED_KEYS",
    aliases=("hypersonic", "winged-cone"),
    sample_state=f"{_P}.state:sample_state",
    crosscheck=f"{_P}.crosscheck:crosscheck_hypersonic",
    crosscheck_format=f"{_P}.crosscheck:format_crosscheck_hypersonic",
    env=f"{_P}.env:make_env",
)
