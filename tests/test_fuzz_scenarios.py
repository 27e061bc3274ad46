"""Fuzz (issue 13): generated scenario tables and ``--set`` strings either run (exit 0, or 1 for a run that
diverged) or are refused with one line and exit 2 — never a traceback (the CLI's exit 3), never a hang.

The tables mix valid and invalid values of every kind on the keys a user can write (top level, [plant],
[initial], [reference], [controller], [[disturbances]], [recording], [limits], [metrics]), for every
vehicle; a run is kept short (duration at most 0.2 s when valid), so the test is bounded.  Run with
``-s`` to see the number of examples tried.
"""

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mjatt import cli, controllers, vehicles
from mjatt import disturbances as dist_mod
from mjatt.schema import field, to_toml

TRIED = {"tables": 0, "sets": 0}
OUTCOMES: dict[int, int] = {}

# ------------------------------------------------------------------ values of every kind
finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
odd_float = st.sampled_from([0.0, -0.0, -1.0, 1e-300, 1e15, 1e16, 1e300, -1e300, math.inf, -math.inf, math.nan])
scalar = st.one_of(finite, odd_float, st.integers(-2**63, 2**63 - 1), st.booleans(),
                   st.text(max_size=8))
vector = st.lists(st.one_of(finite, odd_float, st.integers(-10, 10)), max_size=5)
value = st.one_of(scalar, vector, st.lists(vector, max_size=3), st.dictionaries(st.text(max_size=4), scalar, max_size=2))


def _table(keys):
    """A table over ``keys`` (plus an unknown one now and then) with values of any kind."""
    return st.dictionaries(st.sampled_from(list(keys) + ["bogus"]) if keys else st.just("bogus"), value, max_size=4)


def _mostly(good, bad):
    """``good`` three times in four, else ``bad``: most examples get deep into a run."""
    return st.integers(0, 3).flatmap(lambda i: bad if i == 0 else good)


def _typed(spec):
    """A value close to what ``spec`` (a schema entry) accepts: the default or a scaled default, or junk."""
    f = field(spec)
    d = f.default
    if isinstance(d, (int, float)) and not isinstance(d, bool):
        near = st.floats(0.5, 2.0).map(lambda k: type(d)(d * k) if isinstance(d, float) else d)
        return _mostly(near, st.one_of(st.just(-d), odd_float, finite, st.just(d * 1e20)))
    if isinstance(d, (list, tuple)) and d and all(isinstance(x, (int, float)) for x in d):
        near = st.floats(0.5, 2.0).map(lambda k: [x * k for x in d])
        return _mostly(near, st.one_of(st.lists(st.one_of(finite, odd_float), min_size=len(d), max_size=len(d)),
                                       vector))
    if isinstance(d, str) and f.choices:
        return _mostly(st.sampled_from(list(f.choices)), value)
    return _mostly(st.just(d) if d is not None else value, value)


durations = _mostly(st.sampled_from([0.02, 0.1, 0.2]),
                    st.sampled_from([0.0, -1.0, 0.0123, 1e9, 1e300, math.nan, math.inf, "1"]))
rates = _mostly(st.sampled_from([100.0, 1000.0, 500.0, 250.0, 50.0]),
                st.sampled_from([0.0, -100.0, 333.0, 1e9, 1e-3, math.nan, "fast"]))


@st.composite
def scenario_tables(draw):
    vehicle = draw(_mostly(st.sampled_from(sorted(vehicles.registry()) + ["hypersonic"]), st.just("zeppelin")))
    try:
        desc = vehicles.get(vehicle)
    except vehicles.UnknownVehicle:
        desc = vehicles.get("satellite")
    t = {"vehicle": vehicle, "duration": draw(durations), "control_rate": draw(rates)}
    if vehicle == "winged_cone" or vehicle == "hypersonic":
        t["plant"] = {"aero": "python"}  # no numba compile inside the fuzz loop
    if draw(st.booleans()):
        t["seed"] = draw(st.one_of(st.integers(-5, 2**64), scalar))
    if draw(st.booleans()):
        t["saturation"] = draw(st.one_of(st.booleans(), scalar))
    if draw(st.booleans()):
        schema = desc.adapter_cls.INITIAL
        t["initial"] = draw(st.dictionaries(st.sampled_from(list(schema) + ["bogus"]),
                                            st.deferred(lambda: st.one_of(*[_typed(s) for s in schema.values()])),
                                            max_size=3))
    if draw(st.booleans()) and desc.get("plant"):
        schema = desc.get("plant")
        t.setdefault("plant", {}).update(draw(st.dictionaries(st.sampled_from(list(schema)),
                                                              st.one_of(*[_typed(s) for s in schema.values()]),
                                                              max_size=2)))
    if draw(st.booleans()):
        kinds = list(desc.get("references"))
        kind = draw(_mostly(st.sampled_from(kinds), st.just("bogus")))
        ref = {"type": kind}
        if kind in desc.get("references"):
            schema = desc.get("references")[kind][1]
            ref.update(draw(st.dictionaries(st.sampled_from(list(schema)), st.one_of(
                *[_typed(tuple(s)[:2]) for s in schema.values()]), max_size=2)))
        t["reference"] = ref
    if draw(st.booleans()):
        fits = [n for n in controllers.REGISTRY if controllers.vehicle_of(n) == desc.name]
        name = draw(_mostly(st.sampled_from(fits), st.sampled_from(["pd", "quad_pd", "bogus"])))
        ctrl = {"name": name}
        if name in controllers.REGISTRY:
            params = controllers.REGISTRY[name][0].PARAMS
            if params:
                ctrl.update(draw(st.dictionaries(st.sampled_from(list(params)),
                                                 st.one_of(*[_typed(p) for p in params.values()]), max_size=2)))
        t["controller"] = ctrl
    if draw(st.booleans()):
        kind = draw(_mostly(st.sampled_from(list(dist_mod.DISTURBANCES)), st.just("bogus")))
        d = {"type": kind}
        if kind in dist_mod.DISTURBANCES:
            schema = dist_mod.DISTURBANCES[kind][1]
            d.update(draw(st.dictionaries(st.sampled_from(list(schema)), st.one_of(
                *[_typed(tuple(s)[:2]) for s in schema.values()]), max_size=3)))
        t["disturbances"] = [d]
    for name, keys in (("recording", ("chunk", "every")), ("limits", ("max_rate",)),
                       ("metrics", ("settling_band", "settling_mode", "settling_signal", "reach_tol"))):
        if draw(st.integers(0, 3)) == 0:
            t[name] = draw(_table(keys))
    if draw(st.integers(0, 9)) == 0:
        t[draw(st.text(min_size=1, max_size=6))] = draw(value)  # an unknown top-level key
    return t


def _check(code: int, err: str) -> None:
    OUTCOMES[code] = OUTCOMES.get(code, 0) + 1
    assert code in (0, 1, 2), f"exit {code}: {err}"
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("mjatt: error: "), err
    assert "Traceback" not in err


def _toml_safe(t):
    try:
        return to_toml(t)
    except TypeError:
        return None


SETTINGS = settings(max_examples=350, deadline=None, suppress_health_check=list(HealthCheck), database=None)


@SETTINGS
@given(table=scenario_tables())
def test_generated_scenario_tables_run_or_exit_2(table, tmp_path_factory, capsys):
    text = _toml_safe(table)
    if text is None:
        return
    tmp = tmp_path_factory.mktemp("fz")
    (tmp / "s.toml").write_text(text, encoding="utf-8")
    TRIED["tables"] += 1
    code = cli.main(["run", str(tmp / "s.toml"), "--out", str(tmp / "s.rrd"), "--force"])
    _check(code, capsys.readouterr().err)


_KEYS = ["duration", "control_rate", "seed", "saturation", "controller.kp", "controller.kd", "controller.name",
         "initial.quat", "initial.omega", "initial.h_w", "reference.type", "reference.quat", "plant.inertia",
         "plant.inertia_scale", "plant.wheel_tau", "recording.chunk", "recording.every", "limits.max_rate",
         "disturbances", "metrics.settling_mode", "name", "vehicle", "model", "extends"]
_TEXTS = ["1", "-1", "0", "1e300", "nan", "inf", "[1,2,3]", "[1,2]", "[[1,0,0],[0,1,0],[0,0,1]]", "true", '"pd"',
          "pd", "[1e16,0,0]", "{a=1}", "", "=", "[", '"../x"', "satellite", "[0,0,0,0]", "[{type='constant'}]"]
set_items = st.one_of(
    st.builds(lambda k, v: f"{k}={v}", st.sampled_from(_KEYS), st.one_of(st.sampled_from(_TEXTS), st.text(max_size=10))),
    st.text(max_size=16))
good_set_items = st.sampled_from(["controller.kp=[1,2,3]", "controller.kd=20", "initial.omega=[0.01,0,0]",
                                  "initial.quat=[1,0,0,1e-3]", "saturation=true", "recording.chunk=3",
                                  "recording.every=2", "plant.inertia_scale=[1.1,1,0.9]", "limits.max_rate=1",
                                  "controller.name=pd_smc", "control_rate=1000", "seed=7",
                                  "disturbances=[{type='constant', torque=[0.1,0,0]}]"])


@SETTINGS
@given(items=st.lists(_mostly(good_set_items, set_items), min_size=1, max_size=3))
def test_generated_set_strings_run_or_exit_2(items, tmp_path_factory, capsys):
    tmp = tmp_path_factory.mktemp("fs")
    TRIED["sets"] += 1
    argv = ["run", "satellite-pd"] + sum((["--set", s] for s in items), [])
    # duration last, so that no --set makes the run long (a bad duration is the table test's)
    code = cli.main(argv + ["--set", "duration=0.1", "--out", str(tmp / "s.rrd"), "--force"])
    _check(code, capsys.readouterr().err)


@pytest.fixture(scope="module", autouse=True)
def _report():
    yield
    print(f"\nfuzz: {TRIED['tables']} scenario tables and {TRIED['sets']} --set lists tried; exit codes {OUTCOMES}")
