"""The Galerkin operator itself, as numpy arrays, through the library API (not the command line).

``operator(dim, alpha, basis, theta, blocks, reference)`` assembles the blocks
``Lambda^(l) = A^(l) + (zeta0/2) D^(l)`` of the linearised Boltzmann operator in the
Laguerre-Burnett basis (docs/theory.md, sections 3-5) with the exact Gauss engine and decomposes
them exactly as the ``spectrum`` binary does: the arrays equal its ``--json --vectors --matrix``
dump bit for bit. Units: eigenvalues and matrix elements in v0/l (v0 = sqrt(2T/m), l the mean
free path of the seed's (2.7)); velocities in units of v0. ``radial_functions`` evaluates the
basis. Example, kappa* of the full operator at N = 8 around the first-Sonine state (the Galerkin
value ``sonine transport --basis 8 --reference sonine1`` judges):

>>> import numpy as np, sonine
>>> op = sonine.operator(dim=3, alpha=0.8, basis=8, blocks=[1])
>>> b, v, z = op.blocks[1], op.vectors, op.zeta0
>>> m = np.argmin(abs(b.eigenvalues - z / 2))           # the momentum mode, at +zeta0/2
>>> r, y = b.right[:, m], b.left[:, m]
>>> x3 = v.x3 - r * (y.conj() @ v.x3) / (y.conj() @ r)  # project it out of the source
>>> kt = -0.5 * v.y_sigma @ np.linalg.solve(b.matrix + z / 2 * np.eye(8), x3)
>>> round(float(kt.real / op.kappa0), 6)
1.19687
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Sequence

import numpy as np

from . import _sonine


@dataclass(frozen=True)
class OperatorBlock:
    """Block l: ``matrix`` Lambda^(l), ``collision`` A^(l), ``drift`` D^(l) (N x N), the
    ``eigenvalues`` (N, complex; sorted as ``spectrum`` prints them), ``right`` and ``left``
    eigenvectors as columns (unit norm, largest component real and positive;
    ``left[:, i].conj() @ matrix == eigenvalues[i] * left[:, i].conj()``) and the eigenvalue
    ``condition`` numbers 1/|y^H x|."""

    l: int
    matrix: np.ndarray
    collision: np.ndarray
    drift: np.ndarray
    eigenvalues: np.ndarray
    right: np.ndarray
    left: np.ndarray
    condition: np.ndarray


@dataclass(frozen=True)
class GreenKuboVectors:
    """The Green-Kubo vectors of the basis (``sonine::transport::GreenKuboVectors``): in block
    l = 1 the heat-flux observable ``y_sigma`` and the sources ``x3`` (kappa) and ``x1`` (mu);
    in block l = 2 the pressure-tensor observable ``y_d`` and the source ``x2`` (eta)."""

    y_sigma: np.ndarray
    x3: np.ndarray
    x1: np.ndarray
    y_d: np.ndarray
    x2: np.ndarray


@dataclass(frozen=True)
class Operator:
    """The operator at (dim, alpha, basis, theta, reference): ``blocks`` by l, ``vectors``,
    the reference's Sonine coefficients ``a`` (a_2, a_3, ...) and cooling rate ``zeta0``
    (v0/l), and ``kappa0``, ``eta0`` (kappa~0, eta~0: kappa* = kappa~/kappa0, mu* = mu~/kappa0,
    eta* = eta~/eta0)."""

    dim: int
    alpha: float
    basis: int
    theta: float
    reference: str
    a: List[float]
    zeta0: float
    kappa0: float
    eta0: float
    blocks: Dict[int, OperatorBlock]
    vectors: GreenKuboVectors


def _real(buf: bytes, shape) -> np.ndarray:
    return np.frombuffer(buf, dtype="<f8").reshape(shape).copy()


def _complex(buf: bytes, shape) -> np.ndarray:
    return np.frombuffer(buf, dtype="<c16").reshape(shape).copy()


def operator(
    dim: int = 3,
    alpha: float = 0.8,
    basis: int = 8,
    theta: float = 1.0,
    blocks: Sequence[int] = (0, 1, 2),
    reference: str = "sonine1",
) -> Operator:
    """Assemble and decompose the blocks (module docstring). ``reference``: ``sonine1``,
    ``hcs:K`` or ``moments:a2,a3,...``. Bad input raises ValueError naming the argument's value
    as the library checks it; a failed decomposition RuntimeError."""
    raw = _sonine.operator(int(dim), float(alpha), int(basis), float(theta), [int(l) for l in blocks], str(reference))
    n = raw["basis"]
    out = {}
    for b in raw["blocks"]:
        out[b["l"]] = OperatorBlock(
            l=b["l"],
            matrix=_real(b["lambda"], (n, n)),
            collision=_real(b["collision"], (n, n)),
            drift=_real(b["drift"], (n, n)),
            eigenvalues=_complex(b["eigenvalues"], (n,)),
            right=_complex(b["right"], (n, n)),
            left=_complex(b["left"], (n, n)),
            condition=_real(b["condition"], (n,)),
        )
    v = raw["vectors"]
    return Operator(
        dim=raw["dim"],
        alpha=raw["alpha"],
        basis=n,
        theta=raw["theta"],
        reference=raw["reference"],
        a=list(raw["a"]),
        zeta0=raw["zeta0"],
        kappa0=raw["kappa0"],
        eta0=raw["eta0"],
        blocks=out,
        vectors=GreenKuboVectors(
            **{k: _real(v[k], (len(v[k]) // 8,)) for k in ("y_sigma", "x3", "x1", "y_d", "x2")}
        ),
    )


def radial_functions(dim: int, l: int, basis: int, theta: float, c) -> np.ndarray:
    """R_nl(c/sqrt(theta)) at the speeds ``c`` (units v0), shape (len(c), basis): the radial
    basis functions of block l, orthonormal in the pairing
    int M_theta(c) R_nl R_n'l c^(d-1) dc = delta (docs/theory.md section 4)."""
    c = np.asarray(c, dtype=float).ravel()
    buf = _sonine.radial_functions(int(dim), int(l), int(basis), float(theta), c.tolist())
    return _real(buf, (len(c), int(basis)))
