"""What a run ran on: versions, commit, CPU and the SIMD code paths it took, as one flat dict of strings.

Results depend on the machine, not only on the inputs: numpy picks its SIMD kernels per CPU (groups
X86_V2 / X86_V3 / X86_V4; ``NPY_DISABLE_CPU_FEATURES`` turns one off at start-up), OpenBLAS picks its
kernels per CPU too, numba compiles the winged cone's aerodynamics for the host CPU (``NUMBA_CPU_NAME``
overrides), and the C library's libm picks FMA variants.  :func:`environment` says which of them this
process got; recordings (property ``environment``), sweep summaries and study reports store it, and
``mjatt run --from`` compares it with the recording's (:func:`differences`).

Every value is a string and a key whose value cannot be found is left out (no git, no /proc/cpuinfo):
reading the environment never fails a run.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import platform
import re
import subprocess
import sys
from importlib import metadata
from pathlib import Path

__all__ = ["compare_metrics", "differences", "environment", "fingerprint", "format_differences", "rows",
           "simd_level", "summary"]

#: key → distribution whose version it is (importlib.metadata names)
_PACKAGES = {"mjatt": "mjatt", "mujoco": "mujoco", "dm_control": "dm-control", "numpy": "numpy", "scipy": "scipy",
             "numba": "numba", "rerun_sdk": "rerun-sdk"}

#: key → how it is shown (inspect, reports), in the order shown
LABELS = {"mjatt": "mjatt", "commit": "git commit", "python": "Python", "mujoco": "MuJoCo", "dm_control": "dm-control",
          "numpy": "numpy", "scipy": "scipy", "numba": "numba", "rerun_sdk": "rerun-sdk", "platform": "platform",
          "libc": "libc", "cpu": "CPU", "numpy_simd": "numpy SIMD", "numpy_disabled": "numpy disabled",
          "numpy_enabled": "numpy enabled only", "blas": "BLAS", "numba_cpu": "numba target CPU",
          "cpu_overrides": "CPU-path settings"}

#: environment variables that move a run onto another CPU code path (kernels picked at start-up): numpy's
#: SIMD groups, glibc's libm variants (GLIBC_TUNABLES hwcaps), OpenBLAS's kernels, numba's target
_CPU_OVERRIDES = ("NPY_DISABLE_CPU_FEATURES", "NPY_ENABLE_CPU_FEATURES", "GLIBC_TUNABLES", "OPENBLAS_CORETYPE",
                  "NUMBA_CPU_NAME", "NUMBA_CPU_FEATURES")

#: the features numpy < 2.4 reported instead of its X86_Vn groups (the x86-64 micro-architecture levels)
_X86_LEVELS = (("X86_V4", ("AVX512F", "AVX512CD", "AVX512VL", "AVX512BW", "AVX512DQ")),
               ("X86_V3", ("AVX", "AVX2", "FMA3", "F16C")),
               ("X86_V2", ("SSSE3", "SSE41", "SSE42", "POPCNT")))


def _git(folder: Path, *args: str) -> str | None:
    """``git -C folder args`` output, or None when git is missing, fails or takes too long.  The
    caller's GIT_* variables are dropped: a hook's GIT_DIR must not point this at another repository."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("GIT_")}
    try:
        p = subprocess.run(["git", "--no-optional-locks", "-C", str(folder), *args], capture_output=True,
                           text=True, timeout=10, env=env)
    except (OSError, subprocess.SubprocessError):
        return None
    return p.stdout.strip() if p.returncode == 0 else None


def _commit() -> str | None:
    """The short commit of the git checkout mjatt is imported from, + "-dirty" when the work tree differs
    from it (a changed file, or a new one not ignored: code the run may have used).  None for an
    installed copy, even one inside another repository (a virtual environment in a checkout: its files
    are not tracked there)."""
    package = Path(__file__).resolve().parent
    if _git(package, "ls-files", "--error-unmatch", "--", "__init__.py") is None:
        return None
    head = _git(package, "rev-parse", "--short", "HEAD")
    if not head:
        return None
    changes = _git(package, "status", "--porcelain")
    return head + ("-dirty" if changes else "") if changes is not None else head


def _cpu_model() -> str | None:
    try:
        text = Path("/proc/cpuinfo").read_text(encoding="utf-8", errors="replace")
    except OSError:
        return platform.processor() or None
    for key in ("model name", "Model", "Hardware", "cpu model"):  # x86, ARM boards, older ARM, MIPS
        m = re.search(rf"^{key}\s*:\s*(.+)$", text, re.M)
        if m:
            return " ".join(m.group(1).split())
    return platform.processor() or None


def simd_level(features: dict[str, bool], baseline: list[str], dispatch: list[str]) -> str:
    """numpy's SIMD level from its ``__cpu_features__``, ``__cpu_baseline__`` and ``__cpu_dispatch__``: on
    x86 the highest enabled X86_Vn group (with the enabled AVX-512 groups beyond X86_V4, e.g.
    "X86_V4 (+AVX512_ICL)"); elsewhere the last enabled dispatch target, else the last baseline one."""
    if any(f.startswith("X86_") or f in ("SSE2", "AVX2") for f in baseline + dispatch):
        level = next((name for name, needs in _X86_LEVELS
                      if features.get(name, all(features.get(f, False) for f in needs))), "X86_V1")
        above = [t for t in dispatch if features.get(t) and t.startswith("AVX512_")]  # the groups beyond X86_V4
        return level + (f" (+{'+'.join(above)})" if above else "")
    enabled = [t for t in dispatch if features.get(t)]
    return (enabled or baseline or ["baseline"])[-1]


def _numpy_simd() -> dict[str, str]:
    try:
        from numpy._core import _multiarray_umath as um
    except ImportError:  # numpy < 2
        from numpy.core import _multiarray_umath as um
    out = {"numpy_simd": simd_level(dict(um.__cpu_features__), list(um.__cpu_baseline__), list(um.__cpu_dispatch__))}
    # what numpy read at import (the variable normally stays as it was then)
    for var, key in (("NPY_DISABLE_CPU_FEATURES", "numpy_disabled"), ("NPY_ENABLE_CPU_FEATURES", "numpy_enabled")):
        tokens = sorted(set(re.split(r"[\s,]+", os.environ.get(var, "").strip().upper())) - {""})
        if tokens or key == "numpy_disabled":
            out[key] = " ".join(tokens) or "none"
    return out


def _blas() -> str | None:
    """The BLAS libraries numpy and scipy load, with their versions and the kernels they picked for this
    CPU (OpenBLAS's "architecture"; ``OPENBLAS_CORETYPE`` overrides it)."""
    try:
        import scipy.linalg  # noqa: F401  (loads scipy's own BLAS, so the answer does not depend on import order)
        from threadpoolctl import threadpool_info
    except ImportError:
        return None
    libs = sorted({" ".join(str(i.get(k)) for k in ("internal_api", "version", "architecture") if i.get(k))
                   for i in threadpool_info() if i.get("user_api") == "blas"})
    return ", ".join(libs) or None


def _numba_cpu() -> str | None:
    """The CPU numba compiles for: its configured CPU_NAME (NUMBA_CPU_NAME) or LLVM's host CPU.  numba's
    config is read from the environment unless numba is already imported (importing it costs ~0.5 s)."""
    numba = sys.modules.get("numba")
    name = getattr(numba.config, "CPU_NAME", None) if numba else os.environ.get("NUMBA_CPU_NAME")
    feats = getattr(numba.config, "CPU_FEATURES", None) if numba else os.environ.get("NUMBA_CPU_FEATURES")
    if not name:
        try:
            import llvmlite.binding as ll
        except ImportError:
            return None
        name = ll.get_host_cpu_name()
    return name + (f" ({feats})" if feats else "")


def _probe(find, *args):
    """``find(*args)``, or None when it raises: these are questions to libraries and the OS whose answers
    only describe the run, so no failure of theirs may stop it."""
    try:
        return find(*args)
    except Exception:  # noqa: BLE001
        return None


@functools.cache
def _environment() -> tuple[tuple[str, str], ...]:
    env: dict[str, str | None] = {}
    for key, dist in _PACKAGES.items():
        env[key] = _probe(metadata.version, dist)
        if key == "mjatt":
            env["commit"] = _probe(_commit)
            env["python"] = platform.python_version()
    libc = platform.libc_ver()
    env.update(platform=f"{platform.system()} {platform.machine()}", libc=" ".join(p for p in libc if p) or None,
               cpu=_probe(_cpu_model), **(_probe(_numpy_simd) or {}), blas=_probe(_blas), numba_cpu=_probe(_numba_cpu),
               cpu_overrides=" ".join(f"{k}={os.environ[k]}" for k in _CPU_OVERRIDES if os.environ.get(k)) or None)
    return tuple((k, str(v)) for k, v in env.items() if v)


def environment() -> dict[str, str]:
    """What this process runs on (computed once per process; a fresh dict each call)."""
    return dict(_environment())


def fingerprint(env: dict[str, str]) -> str:
    """12 hex digits that equal for equal environments (a sweep's per-case stamp)."""
    return hashlib.sha256(json.dumps(env, sort_keys=True).encode()).hexdigest()[:12]


def differences(old: dict, new: dict) -> dict[str, tuple[str | None, str | None]]:
    """key → (old, new) for every key whose value differs (None where a side lacks the key)."""
    return {k: (old.get(k), new.get(k)) for k in sorted(set(old) | set(new)) if old.get(k) != new.get(k)}


def format_differences(diffs: dict) -> str:
    """``numpy 2.3.0 → 2.4.6; numpy_simd X86_V3 → X86_V2`` (an absent value as "—")."""
    return "; ".join(f"{k} {a or '—'} → {b or '—'}" for k, (a, b) in diffs.items())


def rows(env: dict[str, str]) -> list[tuple[str, str]]:
    """(label, value) in the order of :data:`LABELS`, then any key this mjatt does not know (a newer one's)."""
    return [(LABELS[k], env[k]) for k in LABELS if k in env] + [(k, v) for k, v in env.items() if k not in LABELS]


def summary(env: dict[str, str]) -> str:
    """One line: ``mjatt 0.1.0 (git 7fb0096), Python 3.11.2, MuJoCo 4.2.0, numpy 2.4.6 (SIMD X86_V3), ...``."""
    if not env:
        return "not recorded"
    v = dict(env)
    parts = [f"mjatt {v.pop('mjatt', '?')}" + (f" (git {v.pop('commit')})" if "commit" in v else "")]
    simd, off = v.pop("numpy_simd", None), v.pop("numpy_disabled", "none")
    if "numpy" in v and simd:
        v["numpy"] += f" (SIMD {simd}" + (f", disabled {off}" if off != "none" else "") + ")"
    if "numba" in v and "numba_cpu" in v:
        v["numba"] += f" (CPU {v.pop('numba_cpu')})"
    parts += [f"{label} {value}" for label, value in rows(v)]
    return ", ".join(parts)


def _relative(a: float | None, b: float | None) -> float:
    """|a − b| relative to the larger magnitude: 0 only for equal values (NaN equals NaN here: a settling
    time never reached in both runs), inf when one side lacks the metric or only one is NaN."""
    if a is None or b is None or math.isnan(a) != math.isnan(b):
        return math.inf
    if math.isnan(a) or a == b:
        return 0.0
    return abs(a - b) / max(abs(a), abs(b))


def compare_metrics(old: dict[str, float], new: dict[str, float]) -> tuple[float, str | None, int]:
    """(the largest relative difference, the metric with it, how many metrics differ) between two runs'
    metrics; (0.0, None, 0) when they are identical."""
    changed = {k: d for k in sorted(set(old) | set(new)) if (d := _relative(old.get(k), new.get(k))) > 0}
    if not changed:
        return 0.0, None, 0
    worst = max(changed, key=changed.__getitem__)
    return changed[worst], worst, len(changed)
