"""numba, imported for the compiled sampling kernels with 512-bit vectors where the CPU has them.

LLVM's tuning for recent Xeons (``prefer-256-bit``) keeps loops on 256-bit registers; the
emulator's batch loops are long, independent lane-by-lane float32 arithmetic, which measured
15-25 % faster on 512-bit registers here (``bench/bench_emulator.py``) with bit-identical samples
(no ``fastmath``: the same IEEE operations per lane, whatever the width). So, unless the user set
``NUMBA_CPU_FEATURES`` or numba is already imported (its target is then fixed), the host's
features are passed with ``-prefer-256-bit`` on a CPU with AVX-512. numba's on-disk cache is keyed
by the target's features, so no cached kernel is ever run on a CPU it was not built for.
"""

from __future__ import annotations

import os
import sys
import threading

import llvmlite.binding as _llvm
import llvmlite.ir

_features = _llvm.get_host_cpu_features()
# Intel's SVML (when icc_rt is installed) would vectorise libm calls with its own last bits, per
# CPU; the synthetic day's generator needs the C library's (:mod:`atmexp.data.libm`), and the
# sampling kernels call no vectorisable libm function, so nothing here gains from it.
if "numba" not in sys.modules:
    os.environ.setdefault("NUMBA_DISABLE_INTEL_SVML", "1")
if "NUMBA_CPU_FEATURES" not in os.environ and "numba" not in sys.modules and _features.get("avx512f"):
    os.environ["NUMBA_CPU_FEATURES"] = _features.flatten() + ",-prefer-256-bit"

#: float32 lanes of one SIMD register as compiled here. Batches are padded to a multiple of it:
#: a loop over the reads then has no scalar remainder, which at 100 reads per programming cost
#: more than the 12 padding lanes of 112 do (``bench/bench_emulator.py``).
SIMD_LANES = 16 if "-prefer-256-bit" in os.environ.get("NUMBA_CPU_FEATURES", "") else 8

import numba  # noqa: E402
import numba.extending  # noqa: E402

_COMPILE_LOCK = threading.Lock()


def interleaved(dispatcher, count: int = 2):
    """``dispatcher`` (an ``@njit`` function) compiled with LLVM's loop vectoriser interleaving
    ``count`` vectors per iteration of every vectorised loop.

    The emulator's loops over the reads are independent lane by lane, but each iteration is one
    long chain of dependent float operations; two vectors per iteration give the core two chains
    to overlap, which measured some 15 % faster on a Zen 3 core (``bench/bench_emulator.py``).
    Interleaving copies lanes, it reorders nothing within one, so the samples are bit-identical.
    numba has no per-function switch for it, and LLVM's option is process-wide: it is set only
    while this wrapper compiles a new signature (or loads it from numba's cache), under a lock, and
    then handed back to LLVM's own choice (0).
    """

    def call(*args):
        sig = tuple(numba.typeof(a) for a in args)
        if sig not in dispatcher.overloads:
            with _COMPILE_LOCK:
                if sig not in dispatcher.overloads:
                    _llvm.set_option("", f"-force-vector-interleave={count}")
                    try:
                        dispatcher.compile(sig)
                    finally:
                        _llvm.set_option("", "-force-vector-interleave=0")
        return dispatcher(*args)

    call.__doc__ = dispatcher.__doc__
    call.dispatcher = dispatcher
    return call


@numba.extending.intrinsic
def fma32(typingctx, a, b, c):
    """a·b + c in float32 with one rounding (LLVM's ``llvm.fma``, in jitted code only): IEEE's
    fusedMultiplyAdd, so the same bits on every CPU, and it vectorises. It is one instruction where
    the CPU has FMA (x86-64 since 2013, every arm64), else a call to the C library's correctly
    rounded ``fmaf``, the same result much more slowly. (``fastmath={"contract"}`` would fuse
    whatever LLVM chooses, and only on CPUs with FMA.)"""
    f32 = numba.types.float32
    if not all(t == f32 for t in (a, b, c)):
        return None

    def codegen(context, builder, signature, args):
        f = llvmlite.ir.FloatType()
        fn = builder.module.declare_intrinsic("llvm.fma", [f], llvmlite.ir.FunctionType(f, [f, f, f]))
        return builder.call(fn, args)

    return f32(f32, f32, f32), codegen


__all__ = ["SIMD_LANES", "fma32", "interleaved", "numba"]
