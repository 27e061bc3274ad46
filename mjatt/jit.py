"""numba for mjatt's compiled arithmetic: the winged cone's aerodynamics and its laws' kernels.

numba is a dependency of mjatt.  Without it (an environment that could not install it) :func:`njit`
returns the function itself, so a kernel runs as the plain Python it is written in: the same
arithmetic, hundreds of times slower; nothing else changes.

* :func:`njit`: ``numba.njit(cache=True)`` (compiled on first call, cached on disk next to the source).
* :func:`compile_from_source`: numba-compile scalar functions of another module from their own code
  objects (one source for the Python and the compiled path).
* :func:`aero_functions`: the winged-cone database's scalar functions compiled that way, once per
  process (shared by the compiled passive force and the laws' nominal model).
* :func:`drop_stale`: numba keys a cached function by its own file only, so a kernel calling functions
  of another file (or compiled by this one) would keep a stale cache when only that file changes; this
  drops it, following each dependency's own declared dependencies (:func:`dependency_closure`: the
  winged cone's loop of periods calls its law, which calls aero's polynomials).  The one mechanism for
  every compiled module (the laws, the passive force, aero's functions, the vehicles' loops).
"""

from __future__ import annotations

import hashlib
import math
import types as _pytypes
from pathlib import Path

try:
    import numba
except ImportError:  # pragma: no cover - exercised only in an environment without numba
    numba = None

__all__ = ["AVAILABLE", "njit", "compile_from_source", "aero_functions", "drop_stale", "dependency_closure",
           "call_c2"]

AVAILABLE = numba is not None

#: the winged-cone database's scalar functions that compiled code calls (mjatt.winged_cone_aero)
AERO_FUNCTIONS = ("_cl_elevon", "_cd_elevon", "_cy_elevon", "_croll_elevon", "_cm_elevon", "_cn_elevon", "_parts",
                  "_control_derivatives", "density", "temperature", "speed_of_sound", "mach", "dynamic_pressure",
                  "gravity", "smoothstep", "disturbance_wave")


def njit(f):
    """``numba.njit(cache=True)(f)``, or ``f`` itself without numba."""
    return numba.njit(cache=True)(f) if AVAILABLE else f


def compile_from_source(module, names: tuple[str, ...]) -> dict:
    """Compile ``module``'s scalar functions ``names`` from their own code objects, in a namespace where the
    functions they call are the compiled ones and the module's float constants are globals.

    Integer literals become floats: in Python ``x ** 2`` (float x) is pow(x, 2.0); numba would expand an
    integer power into multiplications (other roundings).  With float exponents both call the C library's
    pow: the same numbers.  (The aerodynamic polynomials write their powers as products, so neither side
    calls pow there: see ``winged_cone_aero._parts``.)
    Without numba the module's own functions are returned."""
    if not AVAILABLE:
        return {n: getattr(module, n) for n in names}
    ns = {k: v for k, v in vars(module).items() if isinstance(v, float)}
    ns["math"], ns["__name__"] = math, module.__name__  # numba resolves the module (its cache) by __name__
    out = {}
    for n in names:
        f = getattr(module, n)
        code = f.__code__.replace(co_consts=tuple(float(c) if type(c) is int else c for c in f.__code__.co_consts))
        out[n] = ns[n] = numba.njit(cache=True)(_pytypes.FunctionType(code, ns, n))
    return out


_AERO: dict = {}


def aero_functions() -> dict:
    """:data:`AERO_FUNCTIONS` of :mod:`mjatt.winged_cone_aero`, compiled (name → function), once per process."""
    if not _AERO:
        from mjatt import winged_cone_aero

        # numba keys their cache by aero's file; how they are compiled is this file's: a change here drops it
        drop_stale(winged_cone_aero.__file__)
        _AERO.update(compile_from_source(winged_cone_aero, AERO_FUNCTIONS))
    return _AERO


#: each owner's direct dependencies as :func:`drop_stale` was told them (resolved paths)
_DEPENDS: dict[Path, tuple[Path, ...]] = {}


def dependency_closure(owner: str | Path, *dependencies: str | Path) -> list[Path]:
    """``owner``, this file, ``dependencies`` and, transitively, the files each of those declared to
    :func:`drop_stale` (numba compiles a callee's code into its caller's cache: a kernel that calls the
    winged cone's law, which calls aero's polynomials, is stale when aero's source changes)."""
    owner = Path(owner).resolve()
    files, todo = [owner, Path(__file__).resolve()], [Path(d).resolve() for d in dependencies]
    while todo:
        f = todo.pop(0)
        if f not in files:
            files.append(f)
            todo.extend(_DEPENDS.get(f, ()))
    return files


def drop_stale(owner: str | Path, *dependencies: str | Path) -> None:
    """Drop the cached compiled functions of the file ``owner`` when it or one of ``dependencies`` (the files
    whose compiled functions it calls) changed since they were cached, or one of *their* dependencies
    (:func:`dependency_closure`): a digest of all of them is kept next to the cache.  Without a writable
    ``__pycache__`` (an installed package, whose reinstall changes the owner's stamp anyway) nothing is
    done."""
    if not AVAILABLE:
        return
    _DEPENDS[Path(owner).resolve()] = tuple(Path(d).resolve() for d in dependencies)
    files = dependency_closure(owner, *dependencies)
    owner = files[0]
    digest = hashlib.sha256(b"".join(f.read_bytes() for f in files)).hexdigest()
    cache = owner.parent / "__pycache__"
    stamp = cache / f"{owner.stem}.numba-deps.sha256"
    try:
        if stamp.is_file() and stamp.read_text() == digest:
            return
        for f in cache.glob(f"{owner.stem}.*.nb[ic]"):
            f.unlink()
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:
        pass


if AVAILABLE:
    from llvmlite import ir as _ir
    from numba import types as _nt
    from numba.extending import intrinsic as _intrinsic

    @_intrinsic
    def call_c2(typingctx, fn, a, b):
        """``((void (*)(void *, void *)) fn)(a, b)`` from compiled code: a C function by its address, the
        address an argument (a kernel cached on disk holds none of this process's addresses; ctypes
        functions would be baked in).  For MuJoCo's ``mj_step(m, d)`` (:mod:`mjatt.mjc`)."""
        def codegen(context, builder, signature, args):
            word = _ir.IntType(64)
            ptr = builder.inttoptr(args[0], _ir.FunctionType(_ir.VoidType(), [word, word]).as_pointer())
            builder.call(ptr, [args[1], args[2]])
            return context.get_dummy_value()
        return _nt.void(_nt.int64, _nt.int64, _nt.int64), codegen
