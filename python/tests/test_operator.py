"""Tests of ``sonine.operator`` (the Galerkin operator as numpy arrays, through the library API).

Kind: agreement of two routes (the arrays against the ``spectrum`` binary's JSON dump, bit for
bit; kappa*, mu*, eta* from numpy solves on the arrays against the library's Galerkin values of
``sonine transport`` at the same fixed N), exact identities (the eigen-decomposition reproduces
the matrix; the basis is orthonormal in its pairing, by an independent trapezoid quadrature),
and bad input. The binaries are SONINE_BIN / SPECTRUM_BIN, default target/release/ of the
repository.
"""

import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

import sonine

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = os.environ.get("SONINE_BIN", str(ROOT / "target" / "release" / "sonine"))
SPECTRUM = os.environ.get("SPECTRUM_BIN", str(ROOT / "target" / "release" / "spectrum"))
CASES = [(3, 0.8, 8, 1.0, "sonine1"), (2, 0.5, 6, 2.0, "hcs:3")]


@pytest.mark.skipif(not pathlib.Path(SPECTRUM).exists(), reason="release binary not built")
@pytest.mark.parametrize("dim,alpha,n,theta,ref", CASES)
def test_arrays_equal_the_spectrum_dump_bit_for_bit(dim, alpha, n, theta, ref):
    args = [SPECTRUM, "--dim", str(dim), "--alpha", repr(alpha), "--basis", str(n), "--theta",
            repr(theta), "--reference", ref, "--blocks", "0,1,2", "--vectors", "--matrix", "--json"]
    dump = json.loads(subprocess.run(args, capture_output=True, check=True).stdout)
    op = sonine.operator(dim=dim, alpha=alpha, basis=n, theta=theta, blocks=[0, 1, 2], reference=ref)
    assert op.zeta0 == dump["zeta0"]
    for blk in dump["blocks"]:
        b = op.blocks[blk["l"]]
        assert b.matrix.tolist() == blk["matrix"]
        assert [[v.real, v.imag] for v in b.eigenvalues] == blk["eigenvalues"]
        for mine, theirs in ((b.right, blk["right_eigenvectors"]), (b.left, blk["left_eigenvectors"])):
            cols = [[[x.real, x.imag] for x in mine[:, j]] for j in range(n)]
            assert cols == theirs
        assert b.condition.tolist() == blk["condition"]
        # the decomposition reproduces the matrix, and Lambda = A + (zeta0/2) D
        recon = b.right @ np.diag(b.eigenvalues) @ np.linalg.inv(b.right)
        assert np.allclose(recon, b.matrix, atol=1e-10 * abs(b.matrix).max())
        assert np.allclose(b.collision + op.zeta0 / 2 * b.drift, b.matrix, rtol=0, atol=1e-14 * abs(b.matrix).max())


@pytest.mark.skipif(not pathlib.Path(BIN).exists(), reason="release binary not built")
def test_numpy_solves_on_the_arrays_give_the_library_values():
    dim, alpha, n = 3, 0.8, 8
    op = sonine.operator(dim=dim, alpha=alpha, basis=n, blocks=[1, 2])
    b1, b2, v, z = op.blocks[1], op.blocks[2], op.vectors, op.zeta0
    m = np.argmin(abs(b1.eigenvalues - z / 2))
    r, y = b1.right[:, m], b1.left[:, m]
    proj = lambda x: (x - r * (y.conj() @ x) / (y.conj() @ r)).real
    kt = -0.5 * v.y_sigma @ np.linalg.solve(b1.matrix + z / 2 * np.eye(n), proj(v.x3))
    mt = -v.y_sigma @ np.linalg.solve(b1.matrix, proj(v.x1)) + 2 * kt
    pre = 4 * math.pi / (dim * (dim + 2))
    et = -pre * v.y_d @ np.linalg.solve(b2.matrix - z / 2 * np.eye(n), v.x2)
    out = subprocess.run([BIN, "transport", "--dim", str(dim), "--alpha", repr(alpha), "--basis", str(n),
                          "--reference", "sonine1", "--no-reference-part", "--json", "--quiet"],
                         capture_output=True, check=True).stdout
    g = json.loads(out)[0]["galerkin"]
    for name, x, want in (("kappa", kt / op.kappa0, g["kappa"]), ("mu", mt / op.kappa0, g["mu"]),
                          ("eta", et / op.eta0, g["eta"])):
        assert abs(x - want) <= 1e-11 * abs(want), (name, x, want)
    # the module docstring's example prints this value
    assert round(float(kt / op.kappa0), 6) == 1.19687


@pytest.mark.parametrize("dim,l,theta", [(3, 0, 1.0), (3, 2, 1.0), (2, 1, 2.0)])
def test_radial_functions_are_orthonormal_in_their_pairing(dim, l, theta):
    n = 6
    c = np.linspace(0.0, 14.0 * math.sqrt(theta), 40001)
    r = sonine.radial_functions(dim, l, n, theta, c)
    w = theta ** (-dim / 2) * math.pi ** (-dim / 2) * np.exp(-c * c / theta) * c ** (dim - 1)
    gram = np.trapezoid(w[:, None, None] * r[:, :, None] * r[:, None, :], c, axis=0)
    assert np.allclose(gram, np.eye(n), atol=1e-8)


@pytest.mark.parametrize("call", [
    lambda: sonine.operator(dim=4),
    lambda: sonine.operator(alpha=1.5),
    lambda: sonine.operator(basis=0),
    lambda: sonine.operator(reference="nonsense"),
    lambda: sonine.operator(blocks=[99]),
    lambda: sonine.radial_functions(3, 0, 4, 0.1, [1.0]),
])
def test_bad_input_raises_value_error(call):
    with pytest.raises(ValueError) as e:
        call()
    assert "\n" not in str(e.value)
