"""The inelastic Maxwell model through the Python package: an exact test of the pipeline.

Kind: agreement with an exact result. ``sonine.transport(..., model="maxwell")`` (the CLI's
``--model maxwell``) must return the closed forms of docs/theory.md section 13 (Santos'
convention), evaluated here from the formulas independently of the Rust code, to 1e-8 relative
and within the printed bar; below alpha_c = (4-d)/(3d) kappa* and mu* have no value.
"""

import math

import pytest

import sonine


def closed_forms(d, alpha):
    """kappa*, mu*, eta*, zeta*, a2 of the IMM (kappa*, mu* None at and below alpha_c)."""
    zeta = (d + 2) * (1 - alpha**2) / (4 * d)
    a2 = 6 * (1 - alpha) ** 2 / (4 * d - 7 + 3 * alpha * (2 - alpha))
    eta = 8 * d / ((1 + alpha) * (3 * d + 2 + (d - 2) * alpha))
    if alpha <= (4 - d) / (3 * d):
        return None, None, eta, zeta, a2
    kappa = 8 * (d - 1) * (1 + 2 * a2) / ((1 + alpha) * (d - 4 + 3 * d * alpha))
    mu = 4 * d * (zeta * kappa + (d - 1) * a2 / d) / ((d - 1) * (1 + alpha) ** 2)
    return kappa, mu, eta, zeta, a2


def test_imm_transport_equals_the_closed_forms_d3_alpha05():
    (p,) = sonine.transport(dim=3, alpha=0.5, model="maxwell")
    kappa, mu, eta, zeta, a2 = closed_forms(3, 0.5)
    # the numbers of docs/theory.md section 13 at d = 3, alpha = 0.5
    assert abs(kappa - 4.308702791461412) < 1e-12 and abs(eta - 32 / 23) < 1e-15
    for q, exact in (("kappa", kappa), ("mu", mu), ("eta", eta)):
        c = p.coefficients[q]
        assert c.status == "converged", (q, c.reason)
        assert abs(c.value - exact) <= 1e-8 * abs(exact), (q, c.value, exact)
        assert abs(c.value - exact) <= c.error, (q, c.value, c.error, exact)
    # the reference state: exact a2 and zeta0 = zeta* nu0 (nu0 of docs/theory.md section 6)
    nu0 = 16 * math.sqrt(math.pi) / (5 * math.sqrt(2))
    assert p.zeta0 == pytest.approx(zeta * nu0, rel=1e-12)
    assert p.raw["a2"] == pytest.approx(a2, rel=1e-12)


def test_imm_below_alpha_c_has_no_kappa_mu():
    (p,) = sonine.transport(dim=3, alpha=0.1, model="maxwell", quantities="kappa,mu")
    for q in ("kappa", "mu"):
        c = p.coefficients[q]
        assert c.value is None and c.error is None and c.status == "broken_down"
    assert "diverges" in p.raw["maxwell"]["no_value_reason"]
