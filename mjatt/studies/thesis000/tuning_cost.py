"""Time-domain tuning of the satellite laws by the thesis's cost (paper 000, slide "Tuning of
Parameters", eq 37)::

    minimise_x  C0 Σ_i ∫ t |ω_e,i| dt + C1 Σ_i ∫ T_i² dt + C2 Σ_i ∫ ω_e,i² dt + C3 Σ_i ∫ t |q_e,i| dt
    C = [0.31, 0.15, 0.18, 0.36]

The four integrals are exactly :mod:`mjatt.metrics`' ``itae_omega``, ``control_effort``, ``ise_omega``
and ``itae_q`` of a run (axes summed, trapezoidal for the state terms, zero-order hold for the torque
command, over the run's whole horizon), so the cost is computed from ``RunResult.metrics`` of one
MuJoCo simulation (:func:`mjatt.runner.simulate`, no recording) per parameter set.

What is tuned
-------------
The thesis tunes x = [K_P, K_D, K] (PD-SMC), [K_P, K_D, K_m] (PD-SMC modified), [K_P, K_D, K_f, β]
(PD^β-SMC) and [K_P, K_D, K_mf] (PD^β-SMC modified), and Table 2 gives every gain as a *scalar*.  The
defaults here are the Table 2 sets, each gain one scalar applied to all three axes; β is left at Table 2's
0.001 by default (the thesis lists it as tuned but reports 0.001, i.e. PD^β-SMC ≈ PD-SMC with a
fractional memory; pass ``params=["kp", "kd", "beta", "kf"]`` to tune it, bounds [1e-4, 1]).  α of the
reaching laws stays at the thesis's 0.5 and φ at 0 (sgn) unless named in ``params``.

For ``pd`` / ``pd_beta`` (whose thesis gains are per-axis vectors from the frequency-domain design, not
Table 2) the default set is kp, kd, each tuned as one common *factor* on the per-axis vector, so the
design's axis ratios are kept; the result says ``"mode": "factor"``.

Search space and bounds
-----------------------
Default bounds are ×0.1 … ×10 around the start (the scenario's gains, Table 2 for the shipped scenarios),
clipped to what the law accepts: Table 2 came out of this same cost in the thesis's own simulation,
which ours reproduces to within a factor ≈ 3 in the indices (spec, "Known discrepancy"), so the optimum
should be of the same order of magnitude; two decades keep the search off the degenerate corners
(K_D → 0 makes J K_D⁻¹ blow up; very large gains chatter at the 100 Hz control rate or diverge).  Gains
with a positive lower bound are searched in log10 space (they are scale parameters: ×0.1 and ×10 are
equally far from the start), others (φ from 0) linearly.

Divergence
----------
:func:`eq37_cost` returns ``+inf`` for a run that did not complete (its metrics cover only the samples
before the blow-up, so a finite number would reward diverging early) or has non-finite indices.  The
optimiser sees a finite penalty instead, ``1e10 · (2 − t_div / T)`` (later divergence slightly less bad),
so that differential evolution's population statistics stay finite; diverged evaluations are counted in
the result and are never reported as the optimum.

Determinism
-----------
The simulation is deterministic, so each parameter set is simulated once (cache keyed on the values
rounded to 12 significant digits, and those rounded values are what is simulated).  Differential
evolution runs with a fixed seed, ``workers=1`` and ``polish=False``; the start is put in the initial
population (``x0``) and DE's selection is greedy, so the result is never worse than the start.  The
reported optimum is the best evaluated point.

A shorter ``duration`` is a different objective (t-weighted integrals over a shorter horizon weigh the
tail differently); the result records the horizon and says so.
"""

from __future__ import annotations

import copy
import inspect
import math
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from mjatt.schema import suggest

__all__ = ["DEFAULT_PARAMS", "DEFAULT_SCENARIO", "DIVERGED_PENALTY", "EQ37_TERMS", "EQ37_WEIGHTS", "default_params", "eq37_cost", "eq37_terms",
           "format_tuning", "tune_cost"]

#: C = [C0, C1, C2, C3] of eq 37 (thesis slide "Tuning of Parameters")
EQ37_WEIGHTS = (0.31, 0.15, 0.18, 0.36)
#: the metric (mjatt.metrics) each weight multiplies, in order
EQ37_TERMS = ("itae_omega", "control_effort", "ise_omega", "itae_q")
#: base of the finite penalty the optimiser sees for a diverged run
DIVERGED_PENALTY = 1e10

#: default tuned set per law (thesis slide "Tuning of Parameters", Table 2; β kept fixed, see above)
DEFAULT_PARAMS = {
    "pd_smc": ("kp", "kd", "k"),
    "pd_smc_rl": ("kp", "kd", "km"),
    "pd_beta_smc": ("kp", "kd", "kf"),
    "pd_beta_smc_rl": ("kp", "kd", "kmf"),
    "pd": ("kp", "kd"),
    "pd_beta": ("kp", "kd"),
}
#: shipped nominal-case scenario per law (thesis case 1, 200 s, thesis gains)
DEFAULT_SCENARIO = {law: "satellite-" + law.replace("_", "-") for law in DEFAULT_PARAMS}
#: default bounds that are not ×0.1 … ×10 of the start (orders/exponents with a fixed range, φ from 0)
SPECIAL_BOUNDS = {"beta": (1e-4, 1.0), "alpha": (0.1, 0.99), "phi": (0.0, 1.0)}
#: parameters that are not gains: the law's model of the plant, never tuned
NOT_TUNABLE = {"inertia": "the law's nominal inertia model, not a gain"}

_DEFAULTS = {"de": {"maxiter": 4, "popsize": 4}, "powell": {"maxiter": 2, "maxfev": 60}}
_LABELS = {"itae_omega": "ITAE_w", "control_effort": "effort", "ise_omega": "ISE_w", "itae_q": "ITAE_q"}


# ------------------------------------------------------------------ the cost
def eq37_terms(metrics: Mapping[str, float]) -> dict[str, float]:
    """The four eq 37 indices of a run (``itae_omega``, ``control_effort``, ``ise_omega``, ``itae_q``)."""
    missing = [k for k in EQ37_TERMS if k not in metrics]
    if missing:
        raise ValueError(f"metrics lack the eq 37 index {missing[0]!r}; expected {', '.join(EQ37_TERMS)}")
    return {k: float(metrics[k]) for k in EQ37_TERMS}


def eq37_cost(metrics, weights: Sequence[float] = EQ37_WEIGHTS, status: str | None = None) -> float:
    """Eq 37: ``C0 itae_omega + C1 control_effort + C2 ise_omega + C3 itae_q`` from a run's metrics.

    ``metrics`` is a :class:`mjatt.runner.RunResult` or its ``.metrics`` dict.  A run whose status (the
    RunResult's, or ``status``) is not ``"completed"``, or whose indices are not finite, costs ``+inf``:
    a diverged run's metrics only cover the samples before the blow-up.
    """
    if hasattr(metrics, "metrics") and hasattr(metrics, "status"):
        status = metrics.status if status is None else status
        metrics = metrics.metrics
    w = [float(c) for c in weights]
    if len(w) != 4 or not all(math.isfinite(c) and c >= 0 for c in w):
        raise ValueError(f"weights = {tuple(weights)!r} is not allowed: expected 4 finite numbers >= 0")
    if status is not None and status != "completed":
        return math.inf
    if not metrics:
        return math.inf
    terms = eq37_terms(metrics)
    if not all(math.isfinite(v) for v in terms.values()):
        return math.inf
    return float(sum(c * terms[k] for c, k in zip(w, EQ37_TERMS)))


def default_params(controller: str) -> tuple[str, ...]:
    """The default tuned set of a law (Table 2's gains; β, α, φ fixed)."""
    _check_law(controller)
    return DEFAULT_PARAMS[controller]


# ------------------------------------------------------------------ helpers
def _check_law(controller: str) -> None:
    from mjatt import controllers

    if controller not in DEFAULT_PARAMS:
        if controller in controllers.REGISTRY:
            raise ValueError(f"controller {controller!r} has no gains to tune by eq 37; tunable: "
                             f"{', '.join(DEFAULT_PARAMS)}")
        hint = suggest(str(controller), DEFAULT_PARAMS)
        raise ValueError(f"unknown controller {controller!r}{hint}; tunable: {', '.join(DEFAULT_PARAMS)}")


def _sig(v: float) -> float:
    """``v`` rounded to 12 significant digits: the cache key and the value simulated."""
    return float(f"{float(v):.12g}")


def _jf(v):
    """A JSON-safe float (None for inf / NaN)."""
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _plain(v):
    if isinstance(v, np.ndarray):
        return [float(x) for x in v]
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    return v


def _load(controller: str, scenario, duration: float | None):
    """The scenario to tune on (law replaced if it names another, horizon overridden), its own horizon and
    whether the law was replaced."""
    from mjatt.scenario import Scenario, load_scenario, scenario_from_dict

    if scenario is None:
        scenario = DEFAULT_SCENARIO[controller]
    if isinstance(scenario, Scenario):
        raw = copy.deepcopy(scenario.raw)
        replaced = raw["controller"]["name"] != controller
        if replaced:
            raw["controller"] = {"name": controller}
        if duration is not None:
            raw["duration"] = float(duration)
        return scenario_from_dict(raw, source=scenario.source), scenario.duration, replaced
    base = load_scenario(scenario)
    overrides = [] if duration is None else [f"duration={float(duration)!r}"]
    replaced = base.controller["name"] != controller
    sc = load_scenario(scenario, overrides=overrides, controller=controller if replaced else None)
    return sc, base.duration, replaced


class _Space:
    """The tuned parameters: names, modes, start values, bounds, scales and the x ↔ value maps."""

    def __init__(self, law: str, cls, start_table: dict, params, bounds):
        specs = cls.PARAMS
        if isinstance(params, str):
            raise ValueError(f"params = {params!r} is not allowed: expected a list of parameter names")  # noqa: TRY004
        names = list(DEFAULT_PARAMS[law] if params is None else params)
        if not names:
            raise ValueError("params is empty: name at least one parameter to tune")
        if len(set(names)) != len(names):
            raise ValueError(f"params = {names!r} names a parameter twice")
        law = f"{law} ({cls.__name__})"
        for n in names:
            if n not in specs:
                hint = suggest(str(n), specs)
                raise ValueError(f"unknown parameter {n!r} for {law}{hint}; allowed: {', '.join(sorted(specs))}")
            if n in NOT_TUNABLE:
                raise ValueError(f"parameter {n!r} of {law} cannot be tuned: {NOT_TUNABLE[n]}")
            if specs[n].kind not in ("float", "vec3"):
                raise ValueError(f"parameter {n!r} of {law} cannot be tuned: it is a {specs[n].kind}, "
                                 "not a scalar gain")
        bounds = {} if bounds is None else dict(bounds)
        for n in bounds:
            if n not in names:
                raise ValueError(f"bounds name {n!r}, which is not tuned; tuned: {', '.join(names)}")
        self.names, self.modes, self.start, self.vector, self.bounds, self.scales = names, {}, {}, {}, {}, {}
        for n in names:
            spec = specs[n]
            v0 = np.atleast_1d(np.asarray(start_table[n], dtype=float))
            if v0.size == 1 or np.all(v0 == v0[0]):
                mode, s0 = "value", float(v0[0])
            else:
                mode, s0 = "factor", 1.0
            self.modes[n], self.start[n], self.vector[n] = mode, s0, v0
            if n in bounds:
                b = bounds[n]
                if (not isinstance(b, (list, tuple)) or len(b) != 2
                        or any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in b)):
                    raise ValueError(f"bounds[{n!r}] = {b!r} is not allowed: expected [low, high]")
                lo, hi = float(b[0]), float(b[1])
            elif n in SPECIAL_BOUNDS and mode == "value":
                lo, hi = SPECIAL_BOUNDS[n]
            elif s0 > 0:
                lo, hi = s0 / 10.0, s0 * 10.0
            else:
                raise ValueError(f"parameter {n!r} starts at {s0:g}: give its bounds explicitly "
                                 "(the default ×0.1 … ×10 needs a start > 0)")
            if not (math.isfinite(lo) and math.isfinite(hi)) or lo >= hi:
                raise ValueError(f"bounds[{n!r}] = [{lo:g}, {hi:g}] is not allowed: expected finite low < high")
            given = n in bounds
            if not given:
                lo, hi = self._clip(spec, lo, hi, mode, v0)
            self._check_allowed(law, n, spec, lo, hi, mode, v0, given)
            self.bounds[n] = (_sig(lo), _sig(hi))
            self.scales[n] = "log10" if lo > 0 else "linear"

    @staticmethod
    def _clip(spec, lo, hi, mode, v0):
        """Default bounds inside the law's allowed range (β, α ≤ 1)."""
        if spec.high is not None:
            top = spec.high if mode == "value" else spec.high / float(np.max(v0))
            hi = min(hi, top)
        return lo, hi

    @staticmethod
    def _check_allowed(law, n, spec, lo, hi, mode, v0, given):
        what = "factor on" if mode == "factor" else "value of"
        for end, b in (("low", lo), ("high", hi)):
            comps = [b] if mode == "value" else list(b * v0)
            for c in comps:
                bad = ((spec.low is not None and (c <= spec.low if spec.strict_low else c < spec.low))
                       or (spec.high is not None and c > spec.high))
                if bad or (mode == "factor" and b <= 0):
                    src = "" if given else " (default)"
                    raise ValueError(f"bounds[{n!r}] {end} = {b:g}{src} ({what} {n}) is outside what {law} "
                                     f"allows for {n}: {spec.allowed()}")

    # x (optimiser space) ↔ the scalar each name takes
    def to_x(self, scalars: Mapping[str, float]) -> np.ndarray:
        return np.array([math.log10(scalars[n]) if self.scales[n] == "log10" else scalars[n] for n in self.names])

    def from_x(self, x) -> dict[str, float]:
        out = {}
        for n, xi in zip(self.names, x):
            v = 10.0 ** float(xi) if self.scales[n] == "log10" else float(xi)
            lo, hi = self.bounds[n]
            out[n] = _sig(min(max(v, lo), hi))
        return out

    def x_bounds(self) -> list[tuple[float, float]]:
        return [tuple(math.log10(b) for b in self.bounds[n]) if self.scales[n] == "log10" else self.bounds[n]
                for n in self.names]

    def law_params(self, scalars: Mapping[str, float]) -> dict[str, Any]:
        """The law's parameter values for the scalars (scalar → all axes; factor × per-axis vector)."""
        out = {}
        for n in self.names:
            if self.modes[n] == "factor":
                out[n] = [_sig(scalars[n] * c) for c in self.vector[n]]
            else:
                out[n] = scalars[n]
        return out

    def start_inside(self) -> bool:
        return all(self.bounds[n][0] <= self.start[n] <= self.bounds[n][1] for n in self.names)


def _progress_sink(progress) -> Callable[[dict], None] | None:
    if callable(progress):
        return progress
    enabled = sys.stderr.isatty() if progress is None else bool(progress)
    if not enabled:
        return None

    def write(info: dict) -> None:
        kind = "gen" if info["optimizer"] == "de" else "iter"
        total = f"/{info['maxiter']}" if info.get("maxiter") else ""
        if info["iteration"] in ("final", 0):
            kind, total = ("final" if info["iteration"] == "final" else "start"), ""
        best = "inf" if info["best_cost"] is None else f"{info['best_cost']:.6g}"
        start = "inf" if info["start_cost"] is None else f"{info['start_cost']:.6g}"
        it = "" if kind in ("final", "start") else f" {info['iteration']}"
        sys.stderr.write(f"[tune {info['law']}] {kind}{it}{total}: best eq37 cost {best} "
                         f"(start {start}), {info['evaluations']} evaluations, {info['elapsed_s']:.0f} s\n")
        sys.stderr.flush()

    return write


# ------------------------------------------------------------------ tuning
def tune_cost(controller: str, scenario=None, params: Sequence[str] | None = None,
              bounds: Mapping[str, Sequence[float]] | None = None, optimizer: str = "de", seed: int = 0,
              maxiter: int | None = None, popsize: int | None = None, duration: float | None = None,
              progress=None, maxfev: int | None = None,
              weights: Sequence[float] = EQ37_WEIGHTS) -> dict:
    """Tune ``controller``'s scalar gains by eq 37 on one scenario; returns a JSON-serialisable dict.

    Args:
        controller: law name (``pd_smc``, ``pd_smc_rl``, ``pd_beta_smc``, ``pd_beta_smc_rl``, ``pd``,
            ``pd_beta``).
        scenario: scenario name / path / :class:`~mjatt.scenario.Scenario`; default the law's shipped
            nominal case (``satellite-pd-smc`` …, 200 s, thesis gains).  Its gains are the start.  If it
            names another law, the law is replaced and starts from its declared defaults (Table 2).
        params: names to tune (default :data:`DEFAULT_PARAMS`); the others keep the scenario's values.
        bounds: ``{name: [low, high]}`` per tuned name (default ×0.1 … ×10 of the start, see module doc);
            for a ``factor`` parameter (per-axis start, pd / pd_beta) the bounds are on the factor.
        optimizer: ``"de"`` (scipy differential_evolution, start in the population) or ``"powell"``
            (scipy minimize, bounded Powell from the start).
        seed: DE seed (Powell is deterministic and ignores it).
        maxiter: DE generations (default 4) / Powell iterations (default 2).
        popsize: DE population multiplier (members = popsize × number of tuned names, at least 5;
            default 4).  DE evaluates members × (generations + 1) runs at most.
        duration: simulated horizon [s] instead of the scenario's (a different objective).
        progress: callable (called with a dict per generation / iteration), True / False, or None
            (a line on stderr per generation only when stderr is a terminal).
        maxfev: cap on simulations (Powell default 60; DE: none, stops after the generation that
            reaches it).
        weights: C of eq 37.

    Raises:
        ValueError (one line) for an unknown law, parameter or optimizer, bounds outside what the law
        allows, or a bad scenario / duration.

    Result keys: ``law``, ``scenario``, ``horizon_s``, ``objective``, ``tuned``, ``modes``, ``fixed``,
    ``bounds``, ``scales``, ``start`` and ``best`` (each: ``label``, ``scalars``, ``params``, ``cost``,
    ``indices``, ``weighted``, ``status``, ``extra``), ``improvement``, ``evaluations``, ``cache_hits``,
    ``diverged_evaluations``, ``wall_time_s``, ``optimizer``, ``seed``, ``history`` (best per generation /
    iteration), ``evaluated`` (every simulated point in order: ``scalars``, ``cost``, ``status``), ``notes``.
    """
    from mjatt import controllers
    from mjatt.models import load_model
    from mjatt.runner import simulate

    _check_law(controller)
    if optimizer not in _DEFAULTS:
        raise ValueError(f"optimizer = {optimizer!r} is not allowed: expected 'de' or 'powell'")
    for name, v in (("seed", seed), ("maxiter", maxiter), ("popsize", popsize), ("maxfev", maxfev)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, (int, np.integer))
                              or v < (0 if name == "seed" else 1)):
            raise ValueError(f"{name} = {v!r} is not allowed: expected an integer >= {0 if name == 'seed' else 1}")
    if duration is not None and (isinstance(duration, bool) or not isinstance(duration, (int, float))
                                 or not math.isfinite(duration) or duration <= 0):
        raise ValueError(f"duration = {duration!r} is not allowed: expected a number of seconds > 0")
    weights = tuple(float(c) for c in weights)
    eq37_cost({k: 0.0 for k in EQ37_TERMS}, weights)  # validates the weights

    sc, base_duration, replaced = _load(controller, scenario, duration)
    cls = controllers.REGISTRY[controller][0]
    table = {k: v for k, v in sc.controller.items() if k != "name"}
    space = _Space(controller, cls, table, params, bounds)
    fixed = {k: _plain(v) for k, v in table.items() if k not in space.names}
    maxiter = _DEFAULTS[optimizer]["maxiter"] if maxiter is None else int(maxiter)
    popsize = _DEFAULTS["de"]["popsize"] if popsize is None else int(popsize)
    if optimizer == "powell" and maxfev is None:
        maxfev = _DEFAULTS["powell"]["maxfev"]

    model = load_model(sc.model)
    reference = sc.make_reference()
    cache: dict[tuple, dict] = {}
    counts = {"runs": 0, "hits": 0, "diverged": 0}
    wall0 = time.perf_counter()

    def evaluate(scalars: dict[str, float]) -> dict:
        key = tuple(scalars[n] for n in space.names)
        if key in cache:
            counts["hits"] += 1
            return cache[key]
        law_params = space.law_params(scalars)
        ctrl = controllers.make(controller, reference=reference, sample_time=sc.control_period,
                                **{**table, **law_params})
        t0 = time.perf_counter()
        r = simulate(sc, controller=ctrl, model=model, progress=False)
        cost = eq37_cost(r.metrics, weights, status=r.status)
        counts["runs"] += 1
        if r.status != "completed":
            counts["diverged"] += 1
        end = float(r.times[-1]) if len(r.times) else 0.0
        penalty = cost if math.isfinite(cost) else DIVERGED_PENALTY * (2.0 - end / sc.duration)
        entry = {"scalars": dict(scalars), "params": law_params, "cost": cost, "objective": penalty,
                 "status": r.status, "message": r.message, "metrics": dict(r.metrics),
                 "order": counts["runs"], "sim_wall_s": time.perf_counter() - t0}
        cache[key] = entry
        return entry

    def objective(x) -> float:
        return evaluate(space.from_x(x))["objective"]

    def best_entry() -> dict:
        return min(cache.values(), key=lambda e: (e["objective"], e["order"]))

    start_scalars = {n: _sig(space.start[n]) for n in space.names}
    start = evaluate(start_scalars)
    sink = _progress_sink(progress)
    history: list[dict] = []

    def report(iteration) -> bool:
        b = best_entry()
        info = {"law": controller, "optimizer": optimizer, "iteration": iteration, "maxiter": maxiter,
                "best_cost": _jf(b["cost"]), "start_cost": _jf(start["cost"]), "evaluations": counts["runs"],
                "elapsed_s": time.perf_counter() - wall0, "best": dict(b["scalars"])}
        history.append({k: info[k] for k in ("iteration", "best_cost", "evaluations", "elapsed_s")})
        if sink is not None:
            sink(info)
        return maxfev is not None and counts["runs"] >= maxfev

    report(0)  # iteration 0: the start alone
    notes = []
    if replaced:
        notes.append(f"scenario {sc.name} names another law: {controller} replaced it and starts from its declared "
                     "defaults (Table 2)")
    if sc.duration != base_duration:
        notes.append(f"horizon {sc.duration:g} s instead of the scenario's {base_duration:g} s: a different "
                     "objective (the t-weighted integrals weigh the tail differently); gains tuned on it need "
                     f"not be optimal over {base_duration:g} s")
    x_bounds = space.x_bounds()
    inside = space.start_inside()
    if not inside:
        notes.append("the start lies outside the bounds: " + (
            "it is not in the initial population, so the result may be worse than the start"
            if optimizer == "de" else "Powell starts from the start clipped to the bounds"))
    from scipy import optimize

    if optimizer == "de":
        kw: dict[str, Any] = {"strategy": "best1bin", "maxiter": maxiter, "popsize": popsize, "tol": 0.01,
                              "mutation": (0.5, 1.0), "recombination": 0.7, "init": "latinhypercube",
                              "polish": False, "workers": 1, "updating": "immediate"}
        seed_kw = "rng" if "rng" in inspect.signature(optimize.differential_evolution).parameters else "seed"
        if inside:
            kw["x0"] = space.to_x(start_scalars)

        # scipy >= 1.12 calls cb(intermediate_result=...), 1.11 cb(x, convergence=...): both fit
        def de_cb(intermediate_result=None, convergence=None):
            return report(len(history))

        res = optimize.differential_evolution(objective, x_bounds, callback=de_cb, **kw, **{seed_kw: seed})
        members = max(5, popsize * len(space.names))
        settings = {"method": "differential_evolution", **{k: v for k, v in kw.items() if k != "x0"},
                    "mutation": list(kw["mutation"]), "members": members,
                    "max_evaluations": members * (maxiter + 1), "maxfev": maxfev,
                    "x0_in_population": inside, "seed_keyword": seed_kw, "nit": int(res.nit),
                    "message": str(res.message), "space": _space_words(space)}
    else:
        x0 = np.clip(space.to_x(start_scalars), [b[0] for b in x_bounds], [b[1] for b in x_bounds])
        opts = {"maxiter": maxiter, "maxfev": maxfev, "xtol": 1e-3, "ftol": 1e-4}

        def pw_cb(intermediate_result=None):
            if report(len(history)):
                raise StopIteration

        res = optimize.minimize(objective, x0, method="Powell", bounds=x_bounds, options=opts, callback=pw_cb)
        settings = {"method": "powell", **opts, "x0": "the start (log10 space)" if inside else "start clipped",
                    "nit": int(getattr(res, "nit", 0)), "message": str(res.message),
                    "space": _space_words(space)}
    if history[-1]["evaluations"] != counts["runs"]:
        report("final")

    best = best_entry()
    wall = time.perf_counter() - wall0
    if best["status"] != "completed":
        notes.append("every evaluated parameter set diverged")
    if counts["diverged"]:
        notes.append(f"{counts['diverged']} of {counts['runs']} evaluations diverged (cost +inf; the optimiser "
                     f"saw the penalty {DIVERGED_PENALTY:g} · (2 − t_div/T))")
    label = _start_label(controller, cls, space, table)
    return {
        "law": controller,
        "law_description": controllers.REGISTRY[controller][1],
        "scenario": sc.name,
        "scenario_source": str(sc.source),
        "horizon_s": sc.duration,
        "control_rate_hz": sc.control_rate,
        "objective": {
            "definition": "C0 Σ∫t|ω_e,i|dt + C1 Σ∫T_i²dt + C2 Σ∫ω_e,i²dt + C3 Σ∫t|q_e,i|dt (eq 37) = "
                          "C0 itae_omega + C1 control_effort + C2 ise_omega + C3 itae_q (mjatt.metrics, "
                          "axes summed, over the whole horizon)",
            "weights": list(weights), "terms": list(EQ37_TERMS),
            "diverged": "cost +inf (null in JSON)",
        },
        "tuned": list(space.names),
        "modes": dict(space.modes),
        "fixed": fixed,
        "bounds": {n: list(space.bounds[n]) for n in space.names},
        "scales": dict(space.scales),
        "start": _point(start, label, weights),
        "best": _point(best, "eq 37 optimum (best evaluated)", weights),
        "improvement": (None if not (math.isfinite(start["cost"]) and math.isfinite(best["cost"]))
                        else 1.0 - best["cost"] / start["cost"]),
        "evaluations": counts["runs"],
        "cache_hits": counts["hits"],
        "diverged_evaluations": counts["diverged"],
        "wall_time_s": wall,
        "optimizer": settings,
        "seed": int(seed),
        "history": history,
        "evaluated": [{"order": e["order"], "scalars": dict(e["scalars"]), "cost": _jf(e["cost"]), "status": e["status"]}
                      for e in sorted(cache.values(), key=lambda e: e["order"])],
        "notes": notes,
    }


def _space_words(space: _Space) -> str:
    return ", ".join(f"{n}: {space.scales[n]}" + (" factor" if space.modes[n] == "factor" else "")
                     for n in space.names)


def _start_label(controller, cls, space: _Space, table) -> str:
    defaults = all(np.allclose(np.asarray(table[n], float), np.asarray(cls.PARAMS[n].default, float))
                   for n in space.names)
    if not defaults:
        return "scenario start"
    return "thesis Table 2" if controller not in ("pd", "pd_beta") else "thesis design"


def _point(e: dict, label: str, weights) -> dict:
    m = e["metrics"]
    indices = {k: _jf(m.get(k)) for k in EQ37_TERMS}
    weighted = {k: (None if indices[k] is None else c * indices[k]) for c, k in zip(weights, EQ37_TERMS)}
    return {
        "label": label,
        "scalars": dict(e["scalars"]),
        "params": {k: _plain(v) for k, v in e["params"].items()},
        "cost": _jf(e["cost"]),
        "indices": indices,
        "weighted": weighted,
        "status": e["status"],
        "message": e["message"],
        "extra": {k: _jf(m.get(k)) for k in ("settling_time", "reaching_time", "peak_torque", "final_error_angle")
                  if k in m},
    }


# ------------------------------------------------------------------ terminal
def format_tuning(result: dict) -> str:
    """Plain-text report of a :func:`tune_cost` result: the optimum beside the start (Table 2)."""
    s, b = result["start"], result["best"]

    def num(v, w=12, none="inf"):
        if v is None:
            return none.rjust(w)
        if isinstance(v, list):
            return ("[" + ", ".join(f"{x:.4g}" for x in v) + "]").rjust(w)
        return f"{v:>{w}.6g}"

    opt = result["optimizer"]
    if opt["method"] == "differential_evolution":
        how = (f"differential_evolution seed {result['seed']}, popsize {opt['popsize']} ({opt['members']} "
               f"members), maxiter {opt['maxiter']}, polish off, {opt['nit']} generations")
    else:
        how = f"Powell from the start, maxiter {opt['maxiter']}, maxfev {opt['maxfev']}, {opt['nit']} iterations"
    w = result["objective"]["weights"]
    lines = [
        f"eq 37 tuning of {result['law']} ({result['law_description']})",
        (f"scenario {result['scenario']}, horizon {result['horizon_s']:g} s, control rate "
         f"{result['control_rate_hz']:g} Hz"),
        f"cost = {w[0]:g} ITAE_w + {w[1]:g} effort + {w[2]:g} ISE_w + {w[3]:g} ITAE_q (axes summed)",
        "",
    ]
    c = max([18, len(s["label"])] + [len(num(p["params"][n], 0)) for p in (s, b) for n in result["tuned"]])
    lines.append(f"{'':<18}{s['label']:>{c}}  {'eq 37 tuned':>{c}}  bounds")
    for n in result["tuned"]:
        bl, bh = result["bounds"][n]
        tag = " (factor)" if result["modes"][n] == "factor" else ""
        lines.append(f"{n + tag:<18}{num(s['params'][n], c)}  {num(b['params'][n], c)}  "
                     f"[{bl:.4g}, {bh:.4g}] {result['scales'][n]}")
    lines.append("-" * (18 + 2 * c + 24))
    for k in EQ37_TERMS:
        lines.append(f"{_LABELS[k]:<18}{num(s['indices'][k], c)}  {num(b['indices'][k], c)}")
    for k in ("settling_time", "reaching_time"):
        if k in s["extra"] or k in b["extra"]:
            lines.append(f"{k + ' [s]':<18}{num(s['extra'].get(k), c, 'not reached')}  "
                         f"{num(b['extra'].get(k), c, 'not reached')}")
    imp = result["improvement"]
    lines.append(f"{'eq 37 cost':<18}{num(s['cost'], c)}  {num(b['cost'], c)}"
                 + ("" if imp is None else f"  ({-imp:+.1%})"))
    if s["status"] != "completed":
        lines.append(f"start: {s['status']}: {s['message']}")
    if result["fixed"]:
        fixed = ", ".join(f"{k} = {v}" for k, v in result["fixed"].items() if k != "inertia")
        lines.append(f"fixed: {fixed}")
    lines.append(f"{how}: {result['evaluations']} simulations in {result['wall_time_s']:.0f} s"
                 + (f", {result['diverged_evaluations']} diverged" if result["diverged_evaluations"] else ""))
    lines += [f"note: {n}" for n in result["notes"]]
    return "\n".join(lines)

