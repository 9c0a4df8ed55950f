r"""The starred (augmented) system of Li, Mazzoni, Song & Qian 2018, eqs 2.1–2.6.

The plant and its senses (β_i, γ_j, δ_s scalar and ω, ξ_s vector Wiener processes)::

    dx    = (A x + B u) dt + Σ_i F_i x dβ_i + Σ_j Y_j u dγ_j + G dω              (2.1)
    dy_s  = C_s x_s dt + Z_s x_s dδ_s + D_s dξ_s,      s = 1..f                   (2.2)
    τ_s dx_s = (x - x_s) dt                 (low-pass delay; τ_s = None: x_s = x)  (2.3)

stacked into x* = [x; x_1; ...; x_f] (one copy per delayed modality) with the matrices A*, B*,
C*, D*, F_i*, Y_j*, Z_s*, G* of eqs 2.4–2.6. Z_s* is Z_s on the rows of modality s and the
columns of x_s, zero elsewhere: each modality has its own δ_s.
"""

from __future__ import annotations

import numbers

import numpy as np
import scipy.linalg

from .._checks import as_array, check_shape

__all__ = ["augment"]


def _stack(name, mats, shape) -> np.ndarray:
    if mats is None:
        return np.zeros((0,) + shape)
    if isinstance(mats, np.ndarray) and mats.ndim == 2:
        mats = [mats]
    out = []
    for i, M in enumerate(mats):
        M = as_array(f"{name}[{i}]", M, ndim=2)
        check_shape(f"{name}[{i}]", M, shape)
        out.append(M)
    return np.stack(out) if out else np.zeros((0,) + shape)


def _per_modality(name: str, value, what: str) -> list:
    """``value`` (a sequence with one ``what`` matrix per sensory modality) as a list."""
    if isinstance(value, np.ndarray) and value.ndim != 3:
        raise ValueError(f"{name} must be a sequence of {what} matrices, one per sensory modality; got a "
                         f"single array of shape {value.shape}. For one modality pass {name}=[M]")
    if isinstance(value, (str, bytes, dict)) or not hasattr(value, "__iter__"):
        raise TypeError(f"{name} must be a sequence (e.g. a list) of {what} matrices, one per sensory "
                        f"modality; got {type(value).__name__}")
    return list(value)


def _matrix(name: str, value, seq: str, what: str) -> np.ndarray:
    """One 2-D entry ``name`` of the per-modality sequence ``seq``."""
    M = as_array(name, value)
    if M.ndim != 2:
        raise ValueError(f"{name} must be a {what} matrix ({seq} is a sequence of them, one per modality); "
                         f"got shape {M.shape}")
    return M


def augment(A, B, C, D, Z, tau, F=None, Y=None, G=None):
    """The starred system of eqs 2.4–2.6; returns a dict of A*, B*, C*, D*, F*, Y*, Z*, G*, the
    modality column slices and N. C, D (and Z) are sequences with one matrix per modality;
    ``tau[s] = None`` observes x directly (no delay state); a single ``tau`` (a number or None)
    applies to every modality."""
    A = as_array("A", A, ndim=2)
    n = A.shape[0]
    check_shape("A", A, (n, n), "square")
    if n == 0:
        raise ValueError("A must be n × n with n >= 1 states; got shape (0, 0)")
    B = as_array("B", B, ndim=2)
    check_shape("B", B, (n, None), "n × m")
    m = B.shape[1]
    if m == 0:
        raise ValueError(f"B must be n × m with m >= 1 controls; got shape {B.shape}")
    Cs = [_matrix(f"C[{s}]", c, "C", "p_s × n") for s, c in enumerate(_per_modality("C", C, "p_s × n"))]
    f = len(Cs)
    if not f:
        raise ValueError("C needs at least one modality (a sequence of p_s × n matrices)")
    D = _per_modality("D", D, "p_s × k_s")
    if len(D) != f:
        raise ValueError(f"D must have one entry per modality ({f}); got {len(D)}")
    Z = [None] * f if Z is None else _per_modality("Z", Z, "p_s × n (or None)")
    if isinstance(tau, np.ndarray) and tau.ndim == 0:
        tau = tau.item()
    if tau is None or (isinstance(tau, numbers.Real) and not isinstance(tau, (bool, np.bool_))):
        tau = [tau] * f
    elif isinstance(tau, (str, bytes, dict)) or not hasattr(tau, "__iter__"):
        raise TypeError(f"tau must be a number (seconds), None, or a sequence of them, one per modality; "
                        f"got {type(tau).__name__}")
    tau = list(tau)
    if len(Z) != f or len(tau) != f:
        raise ValueError(f"Z and tau must have one entry per modality ({f}); got {len(Z)} and {len(tau)}")
    Ds, Zs = [], []
    for s in range(f):
        check_shape(f"C[{s}]", Cs[s], (None, n), "p_s × n")
        p = Cs[s].shape[0]
        Ds_ = _matrix(f"D[{s}]", D[s], "D", "p_s × k_s")
        check_shape(f"D[{s}]", Ds_, (p, None), "p_s × k_s (sensor noise scaling)")
        Zs_ = np.zeros((p, n)) if Z[s] is None else _matrix(f"Z[{s}]", Z[s], "Z", "p_s × n")
        check_shape(f"Z[{s}]", Zs_, (p, n), "p_s × n (state-dependent sensor noise)")
        if isinstance(tau[s], np.ndarray) and tau[s].ndim == 0:
            tau[s] = tau[s].item()
        if tau[s] is not None:
            if isinstance(tau[s], (bool, np.bool_)) or not isinstance(tau[s], numbers.Real):
                raise TypeError(f"tau[{s}] must be a time constant in seconds (a number) or None; "
                                f"got {type(tau[s]).__name__} {tau[s]!r}")
            if not (np.isfinite(tau[s]) and tau[s] > 0):
                raise ValueError(f"tau[{s}] must be a positive time constant in seconds (or None); got {tau[s]!r}")
        Ds.append(Ds_), Zs.append(Zs_)
    delayed = [s for s in range(f) if tau[s] is not None]
    N = n * (1 + len(delayed))
    As = np.zeros((N, N))
    As[:n, :n] = A
    block = {}
    for i, s in enumerate(delayed):
        sl = slice(n * (1 + i), n * (2 + i))
        block[s] = sl
        As[sl, :n] = np.eye(n) / tau[s]
        As[sl, sl] = -np.eye(n) / tau[s]
    Bs = np.zeros((N, m))
    Bs[:n] = B
    ps = [c.shape[0] for c in Cs]
    P_tot = sum(ps)
    Cst = np.zeros((P_tot, N))
    Zst = np.zeros((f, P_tot, N))
    columns, row = [], 0
    for s in range(f):
        rows = slice(row, row + ps[s])
        cols = block.get(s, slice(0, n))
        Cst[rows, cols] = Cs[s]
        Zst[s, rows, cols] = Zs[s]
        columns.append(rows)
        row += ps[s]
    Dst = scipy.linalg.block_diag(*Ds)
    Fs = _stack("F", F, (n, n))
    Ys = _stack("Y", Y, (n, m))
    Fst = np.zeros((len(Fs), N, N))
    Fst[:, :n, :n] = Fs
    Yst = np.zeros((len(Ys), N, m))
    Yst[:, :n] = Ys
    if G is None:
        Gst = np.zeros((N, 1))
    else:
        G = as_array("G", G, ndim=2)
        check_shape("G", G, (n, None), "n × k")
        Gst = np.zeros((N, G.shape[1]))
        Gst[:n] = G
    return dict(A_star=As, B_star=Bs, C_star=Cst, D_star=Dst, F_star=Fst, Y_star=Yst, Z_star=Zst,
                G_star=Gst, columns=tuple(columns), N=N, n=n, m=m)
