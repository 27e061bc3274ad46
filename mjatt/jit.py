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
* :func:`process_words`: int64 words at a named C symbol that cached compiled code reads (this process's
  table addresses, which a cached function cannot hold as constants): the winged cone's C callback.
* :func:`call_c2`: a C function called by an address given as an argument (``mj_step`` from a kernel).
"""

from __future__ import annotations

import ctypes
import hashlib
import math
import types as _pytypes
from pathlib import Path

try:
    import numba
except ImportError:  # pragma: no cover - exercised only in an environment without numba
    numba = None

__all__ = ["AVAILABLE", "njit", "compile_from_source", "aero_functions", "drop_stale", "dependency_closure",
           "process_words", "call_c2"]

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

    def _word_reader(symbol: str, n: int):
        @_intrinsic
        def read(typingctx, k):
            """Word ``k`` of the process's words at ``symbol`` (an external global, resolved when the code is
            linked into this process)."""
            def codegen(context, builder, signature, args):
                table = builder.module.globals.get(symbol)
                if table is None:
                    table = _ir.GlobalVariable(builder.module, _ir.ArrayType(_ir.IntType(64), n), symbol)
                    table.linkage = "external"
                return builder.load(builder.gep(table, [_ir.Constant(_ir.IntType(32), 0), args[0]]))
            return _nt.int64(_nt.int64), codegen
        return read


_WORDS: dict = {}


def process_words(name: str, n: int):
    """``(words, read)``: ``n`` int64 words (a ctypes array, zeroed) at the C symbol ``mjatt_<name>``, and the
    intrinsic ``read(k)`` through which compiled code loads word ``k`` of them (0 <= k < n, not checked).

    Why: a numba function cached on disk must not hold this process's addresses as constants (the next
    process's tables are elsewhere), and a C callback (``numba.cfunc``) receives only its C arguments.  The
    compiled code refers to the symbol instead; the linker resolves it in each process, the cached code
    included, to that process's words, which Python fills with its addresses.  Once per process and name
    (the same ``(words, read)`` after that).  Without numba: the words and None."""
    if name in _WORDS:
        return _WORDS[name]
    words = (ctypes.c_int64 * n)()
    read = None
    if AVAILABLE:
        from llvmlite import binding as _binding

        symbol = f"mjatt_{name}"
        _binding.add_symbol(symbol, ctypes.addressof(words))
        read = _word_reader(symbol, n)
    _WORDS[name] = words, read
    return words, read
