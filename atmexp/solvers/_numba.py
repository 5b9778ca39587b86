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

import llvmlite.binding as _llvm

_features = _llvm.get_host_cpu_features()
if "NUMBA_CPU_FEATURES" not in os.environ and "numba" not in sys.modules and _features.get("avx512f"):
    os.environ["NUMBA_CPU_FEATURES"] = _features.flatten() + ",-prefer-256-bit"

#: float32 lanes of one SIMD register as compiled here. Batches are padded to a multiple of it:
#: a loop over the reads then has no scalar remainder, which at 100 reads per programming cost
#: more than the 12 padding lanes of 112 do (``bench/bench_emulator.py``).
SIMD_LANES = 16 if "-prefer-256-bit" in os.environ.get("NUMBA_CPU_FEATURES", "") else 8

import numba  # noqa: E402

__all__ = ["SIMD_LANES", "numba"]
