"""The numba decorators every kernel uses, and what they cost to compile.

All three compile with cache=True (once per install; docs/performance.md has the figures)
and error_model='numpy', which drops the division-by-zero checks that Python semantics would
put in the hot loop (a singular system gives inf/nan, which the simulator reports as a
numerical fall).

numba compiles each function separately (type inference and lowering in Python, then LLVM),
once per distinct argument types, and a call passes every array as its seven fields. So:

* ``jit``: a function of its own; the default.
* ``jit_inline``: compiled once per argument types like ``jit``, and its machine code inlined
  by LLVM into every caller (``forceinline``: no call, no argument marshalling, no reference
  counting of the arrays passed). For the hot loop's large leaf functions (the right-hand
  side, the kinematics).
* ``jit_splice``: numba's own ``inline="always"``: the function's Python is spliced into each
  caller before type inference and compiled again there. For small functions, and for those
  whose calls numba must see resolved in the caller. Splicing a large function is what made
  the first compile take two minutes: numba copies and re-types it at every call site.

A constant argument (``SWING``, ``True``, ``G_LOCK``) makes numba compile the callee once per
constant, with the constant folded in: wanted where it pays (the phase of the right-hand
side, dynamics.rhs_phase), wasteful elsewhere; :func:`runtime` passes a constant as a plain
value.
"""

import sys

from numba import njit, types
from numba.extending import intrinsic

_OPTIONS = dict(cache=True, error_model="numpy", no_cfunc_wrapper=True)

jit = njit(**_OPTIONS)

jit_inline = njit(**_OPTIONS, forceinline=True)

jit_splice = njit(**_OPTIONS, inline="always")


@intrinsic
def runtime(typingctx, value):
    """``value`` typed as a plain value of its type, not as the constant it is: a function
    called with ``runtime(True)`` (or ``runtime(G_LOCK)``) is compiled once for every bool
    (int), not once more for this constant. Free at run time."""
    plain = types.unliteral(value)

    def codegen(context, builder, signature, args):
        return context.cast(builder, args[0], signature.args[0], plain)

    return plain(value), codegen


COLD_COMPILE_SECONDS = 30
"""About how long numba takes to compile the simulator on a cold cache (2-core machine;
benchmarks/first_run.py, docs/performance.md)."""

_noticed = False


def kernel_cached(kernel) -> bool:
    """Whether numba's cache holds ``kernel`` (a cache=True dispatcher) compiled from its
    current source for this machine: its index file, where numba's own cache locator puts
    it (NUMBA_CACHE_DIR, else __pycache__ beside the source, else the user's cache), lists
    an entry with this function's bytecode hash and this CPU's codegen key. An index of an
    older source, another numba version or another CPU counts as cold, as numba would
    recompile. True when that cannot be told (no cache, another numba): better silent than
    wrong."""
    try:
        cache = kernel._cache
        entries = cache._cache_file._load_index()
        _, machine, source = cache._index_key(None, kernel.targetctx.codegen())
        return any(key[1] == machine and key[2] == source for key in entries)
    except Exception:
        return True


def notice_if_cold(kernel, what: str = "the simulator") -> bool:
    """Once per process, before the first kernel runs: if ``kernel`` is not in numba's cache,
    say on standard error that compiling starts and about how long it takes (a warm cache
    prints nothing). Returns whether it printed."""
    global _noticed
    if _noticed:
        return False
    _noticed = True
    if kernel_cached(kernel):
        return False
    print(f"bentknee_gym: compiling {what}, once per install (numba caches it), about "
          f"{COLD_COMPILE_SECONDS} s", file=sys.stderr, flush=True)
    return True
