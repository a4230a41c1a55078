"""A wave Function ``(x, t, p, L) → outputs`` evaluated on NumPy arrays: in expanded blocks of
:data:`BLOCK` samples, :data:`CHUNK_BLOCKS` blocks per buffered call, padded to whole chunks.

Pure CasADi and NumPy; :meth:`symfish.waves.registry.Family.evaluate` checks the inputs and outputs.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

__all__ = ["BLOCK", "CHUNK_BLOCKS", "chunk_function", "run_chunks"]

BLOCK = 64  #: samples inlined per expanded SX block
CHUNK_BLOCKS = 16  #: blocks per buffered call (1024 samples)


def chunk_function(f: ca.Function, derivatives: bool) -> ca.Function:
    """``f`` (scalar x, t) mapped over one chunk of samples; without ``derivatives`` its first output only."""
    if not derivatives:
        f = f.slice(f.name() + "_h", [0, 1, 2, 3], [0])
    xb, tb = ca.SX.sym("x", 1, BLOCK), ca.SX.sym("t", 1, BLOCK)
    pb, Lb = ca.SX.sym("p", f.size1_in(2)), ca.SX.sym("L")
    block = ca.Function("block", [xb, tb, pb, Lb], f.map(BLOCK).call([xb, tb, pb, Lb]))
    return block.expand().map(f.name() + "_chunk", "serial", CHUNK_BLOCKS, [2, 3], [])


def run_chunks(fc: ca.Function, x: np.ndarray, t: np.ndarray, p: np.ndarray, L: float, rows: int) -> np.ndarray:
    """``fc`` (a :func:`chunk_function`) at the flat samples ``x``, ``t``: an array (outputs, samples, rows)."""
    n, size = x.size, BLOCK * CHUNK_BLOCKS
    npad = max(size, -(-n // size) * size)
    xs, ts = np.zeros(npad), np.zeros(npad)
    xs[:n], ts[:n] = x, t
    outs = np.zeros((fc.n_out(), npad, rows))  # CasADi's column-major 2×n is (n, 2) C-order
    Lv = np.array([float(L)])
    buf, run = fc.buffer()
    buf.set_arg(2, memoryview(p))
    buf.set_arg(3, memoryview(Lv))
    for s in range(0, npad, size):
        buf.set_arg(0, memoryview(xs[s : s + size]))
        buf.set_arg(1, memoryview(ts[s : s + size]))
        for i in range(fc.n_out()):
            buf.set_res(i, memoryview(outs[i, s : s + size].reshape(-1)))
        run()
    return outs[:, :n]
