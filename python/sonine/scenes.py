"""The scenes: transport, spectrum, hcs, profile, modes, dsmc_hcs, dsmc_vibrated,
dsmc_green_kubo, dsmc_response.

Each function takes the command line's options as keyword arguments (``auto_max=16`` is
``--auto-max 16``; ``True`` for a flag), runs the library in-process with the CLI's defaults
(alpha = 0.8, the default study theta = 1, 1.5, 2, ...) and returns a typed result. Units are
the library's: reduced transport coefficients kappa* = kappa/kappa0, mu* = n mu/(T kappa0),
eta* = eta/eta0 (docs/theory.md); rates in units of v0/l (v0 = sqrt(2T/m), l the mean free path of the seed's (2.7); not the
collision frequency nu0); profiles in
the scaled variables z~ = z m g/T0, T~ = T/T0, n~ = n sigma^(d-1) T0/(m g), q~ = q/(kappa0 m g)
(T0 the wall's temperature; the simulated vibrated gas scales with T_wall, the temperature
extrapolated to its wall, as its ``units`` say).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from ._core import _optional, Estimate, estimate, nan, run_json

QUANTITIES = ("kappa", "mu", "eta")


@dataclass(frozen=True)
class Coefficient:
    """One transport coefficient as the library reports it (docs/verdicts.md).

    ``error`` is the printed bar: the total of the parts in ``uncertainty`` (truncation,
    reference, rounding as bounds, ``statistical`` as one standard error; the total adds the
    bounds and two standard errors). ``value`` and ``error`` are None when the verdict withholds
    the value; ``galerkin`` is the raw Galerkin value at the largest N used."""

    quantity: str
    value: Optional[float]
    error: Optional[float]
    status: str
    reason: Optional[str] = None
    theta: Optional[float] = None
    window: Optional[List[int]] = None
    model: Optional[str] = None
    breakdown_at: Optional[int] = None
    galerkin: Optional[float] = None
    uncertainty: Optional[Dict[str, Any]] = None

    @classmethod
    def from_json(cls, d: Dict[str, Any]) -> "Coefficient":
        names = cls.__dataclass_fields__
        return cls(**{k: v for k, v in d.items() if k in names})

    @property
    def estimate(self) -> Estimate:
        return Estimate(self.value, self.error)


@dataclass(frozen=True)
class TransportPoint:
    """kappa*, mu*, eta* of the full operator at one alpha, with the closed forms beside them
    (``approximations``: first_sonine, modified_sonine, single_eigenvalue, mean_free_path)."""

    dim: int
    alpha: float
    zeta0: float
    reference: str
    coefficients: Dict[str, Coefficient]
    approximations: Dict[str, Any]
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @property
    def kappa(self) -> Optional[Coefficient]:
        return self.coefficients.get("kappa")

    @property
    def mu(self) -> Optional[Coefficient]:
        return self.coefficients.get("mu")

    @property
    def eta(self) -> Optional[Coefficient]:
        return self.coefficients.get("eta")


@dataclass(frozen=True)
class Transport:
    """The points of a transport request, one per alpha; a table in columns via ``columns()`` and
    ``to_pandas()``."""

    points: List[TransportPoint]

    def __len__(self) -> int:
        return len(self.points)

    def __getitem__(self, i: int) -> TransportPoint:
        return self.points[i]

    def __iter__(self):
        return iter(self.points)

    @property
    def alpha(self) -> np.ndarray:
        return np.array([p.alpha for p in self.points])

    def value(self, q: str) -> np.ndarray:
        """Values of ``q`` (kappa, mu or eta) per alpha, NaN where withheld or not requested."""
        return np.array([nan(p.coefficients[q].value) if q in p.coefficients else np.nan for p in self.points])

    def error(self, q: str) -> np.ndarray:
        return np.array([nan(p.coefficients[q].error) if q in p.coefficients else np.nan for p in self.points])

    def status(self, q: str) -> List[Optional[str]]:
        return [p.coefficients[q].status if q in p.coefficients else None for p in self.points]

    def columns(self) -> Dict[str, Any]:
        """Column table: dim, alpha, zeta0, then value/error/status per quantity and the first
        and modified Sonine values."""
        cols: Dict[str, Any] = {
            "dim": np.array([p.dim for p in self.points]),
            "alpha": self.alpha,
            "zeta0": np.array([p.zeta0 for p in self.points]),
        }
        for q in QUANTITIES:
            if any(q in p.coefficients for p in self.points):
                cols[f"{q}_star"] = self.value(q)
                cols[f"{q}_star_err"] = self.error(q)
                cols[f"{q}_status"] = self.status(q)
                for key in ("first_sonine", "modified_sonine"):
                    cols[f"{q}_{key}"] = np.array(
                        [nan(p.approximations.get(key, {}).get(f"{q}_star")) for p in self.points]
                    )
        return cols

    def to_pandas(self):
        """The column table as a pandas DataFrame (needs pandas)."""
        pd = _optional("pandas", "table")

        return pd.DataFrame(self.columns())


def _transport_point(d: Dict[str, Any]) -> TransportPoint:
    # the reported coefficients (total bar and its parts); the truncation verdicts stay in raw
    verdicts = d.get("coefficients") or d.get("verdict") or {}
    return TransportPoint(
        dim=d["dim"],
        alpha=d["alpha"],
        zeta0=d["zeta0"],
        reference=d["reference"],
        coefficients={q: Coefficient.from_json(v) for q, v in verdicts.items() if v is not None},
        approximations=d.get("approximations") or {},
        raw=d,
    )


def transport(dim: int = 3, alpha: Union[float, Sequence[float], str] = 0.8, **options: Any) -> Transport:
    """Transport coefficients kappa*, mu*, eta* of the full operator with error bars and verdicts
    (``sonine transport``). ``alpha``: a number, a sequence, or a CLI range ``"0.1:1:0.1"``.
    Options as in ``sonine transport --help`` (basis, theta, quantities, reference, engine, ...)."""
    doc = run_json(["transport"], {"dim": dim, "alpha": alpha, **options})
    return Transport([_transport_point(d) for d in doc])


@dataclass(frozen=True)
class Block:
    """One Galerkin block: eigenvalues (complex, units of v0/l), their condition numbers, and the
    hydrodynamic modes found in it."""

    l: Any
    eigenvalues: np.ndarray
    condition: Optional[np.ndarray]
    hydrodynamic: List[Dict[str, Any]]
    raw: Dict[str, Any] = field(repr=False, compare=False)


@dataclass(frozen=True)
class Spectrum:
    dim: int
    alpha: float
    basis: int
    theta: float
    zeta0: float
    blocks: List[Block]
    raw: Dict[str, Any] = field(repr=False, compare=False)


def _complex(pairs: Sequence[Optional[Sequence[float]]]) -> np.ndarray:
    return np.array([complex(p[0], p[1]) if p is not None else complex(np.nan, np.nan) for p in pairs])


def spectrum(dim: int = 3, alpha: float = 0.8, **options: Any) -> Spectrum:
    """Eigenvalues of the Galerkin blocks of the linearized operator (``sonine spectrum``)."""
    doc = run_json(["spectrum"], {"dim": dim, "alpha": alpha, **options})
    blocks = [
        Block(
            l=b.get("l"),
            eigenvalues=_complex(b["eigenvalues"]),
            condition=None if b.get("condition") is None else np.array(b["condition"], dtype=float),
            hydrodynamic=b.get("hydrodynamic") or [],
            raw=b,
        )
        for b in doc["blocks"]
    ]
    return Spectrum(doc["dim"], doc["alpha"], doc["basis"], doc["theta"], doc["zeta0"], blocks, doc)


@dataclass(frozen=True)
class Hcs:
    """Self-consistent homogeneous cooling state: Sonine coefficients a_2.. (``a``), zeta0 (units
    of v0/l), the K-sequence and its verdict."""

    dim: int
    alpha: float
    a: np.ndarray
    zeta0: float
    by_terms: List[Dict[str, Any]]
    verdict: Dict[str, Any]
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @property
    def a2(self) -> float:
        return float(self.a[0])


def hcs(dim: int = 3, alpha: float = 0.8, **options: Any) -> Hcs:
    """The self-consistent HCS in K Sonine terms (``sonine hcs``)."""
    doc = run_json(["hcs"], {"dim": dim, "alpha": alpha, **options}, quiet=False)
    return Hcs(doc["dim"], doc["alpha"], np.array(doc["a"]), doc["zeta0"], doc["by_terms"], doc["verdict"], doc)


@dataclass(frozen=True)
class Profile:
    """Steady Navier-Stokes profile of the open vibrated gas in scaled variables: arrays ``z``,
    ``temperature``, ``density``, ``heat_flux``; summary quantities with error bars."""

    dim: int
    alpha: float
    z: np.ndarray
    temperature: np.ndarray
    density: np.ndarray
    heat_flux: np.ndarray
    kappa_star: Estimate
    mu_star: Estimate
    z_min: Estimate
    temperature_min: Estimate
    q_bottom: Estimate
    verdict: Dict[str, Any]
    raw: Dict[str, Any] = field(repr=False, compare=False)


def profile(dim: int = 2, alpha: float = 0.8, **options: Any) -> Profile:
    """The vibrated-gas Navier-Stokes profile (``sonine profile``; ``from_`` for ``--from``)."""
    if "from_" in options:
        options["from"] = options.pop("from_")
    doc = run_json(["profile"], {"dim": dim, "alpha": alpha, **options}, quiet=False)
    pts = doc["profile"]
    col = lambda k: np.array([p[k] for p in pts], dtype=float)  # noqa: E731
    return Profile(
        doc["dim"],
        doc["alpha"],
        col("z"),
        col("temperature"),
        col("density"),
        col("heat_flux"),
        estimate(doc, "kappa_star"),
        estimate(doc, "mu_star"),
        estimate(doc, "z_min"),
        estimate(doc, "temperature_min"),
        estimate(doc, "q_bottom"),
        doc["verdict"],
        doc,
    )


@dataclass(frozen=True)
class Branch:
    """One hydrodynamic branch lambda(k) (units of v0/l; k in units of 1/l): eigenvalues complex,
    NaN where the branch is not followed; ``ns`` the Navier-Stokes prediction."""

    name: str
    sector: str
    k: np.ndarray
    eigenvalues: np.ndarray
    ns: np.ndarray
    raw: Dict[str, Any] = field(repr=False, compare=False)


@dataclass(frozen=True)
class Modes:
    dim: int
    alpha: float
    branches: List[Branch]
    critical: Dict[str, Any]
    k2_coefficients: List[Dict[str, Any]]
    raw: Dict[str, Any] = field(repr=False, compare=False)


def modes(dim: int = 3, alpha: float = 0.8, **options: Any) -> Modes:
    """Hydrodynamic modes at finite wavenumber (``sonine modes``)."""
    doc = run_json(["modes"], {"dim": dim, "alpha": alpha, **options})
    branches = [
        Branch(b["name"], b["sector"], np.array(b["k"], dtype=float), _complex(b["eigenvalues"]), _complex(b["ns"]), b)
        for b in doc["branches"]
    ]
    return Modes(doc["dim"], doc["alpha"], branches, doc["critical"], doc.get("k2_coefficients") or [], doc)


@dataclass(frozen=True)
class DsmcHcs:
    """DSMC of the homogeneous cooling state: a2, a3, zeta0 (units of v0/l) with error bars, the
    speed distribution chi(c) (``histogram``), the verdict; ``seed`` and ``particles`` of the run."""

    dim: int
    alpha: float
    particles: int
    seed: int
    a2: Estimate
    a3: Estimate
    zeta0: Estimate
    histogram: Dict[str, np.ndarray]
    verdict: Dict[str, Any]
    raw: Dict[str, Any] = field(repr=False, compare=False)


def dsmc_hcs(dim: int = 3, alpha: float = 0.8, **options: Any) -> DsmcHcs:
    """DSMC of the cooling state (``sonine dsmc hcs``)."""
    doc = run_json(["dsmc", "hcs"], {"dim": dim, "alpha": alpha, **options})
    h = doc.get("histogram") or []
    hist = {k: np.array([nan(b.get(k)) for b in h]) for k in ("c_lo", "c_hi", "chi", "chi_err")}
    return DsmcHcs(
        doc["dim"],
        doc["alpha"],
        doc["particles"],
        doc["seed"],
        estimate(doc, "a2"),
        estimate(doc, "a3"),
        estimate(doc, "zeta0"),
        hist,
        doc.get("verdict") or {},
        doc,
    )


@dataclass(frozen=True)
class DsmcVibrated:
    """DSMC of the open vibrated gas: the scaled profile (arrays), mu* measured at the temperature
    minimum with its error bar, the verdict."""

    dim: int
    alpha: float
    seed: int
    profile: Dict[str, np.ndarray]
    mu_star: Estimate
    verdict: Dict[str, Any]
    raw: Dict[str, Any] = field(repr=False, compare=False)


def dsmc_vibrated(dim: int = 2, alpha: float = 0.8, **options: Any) -> DsmcVibrated:
    """DSMC of the open vibrated gas (``sonine dsmc vibrated``)."""
    doc = run_json(["dsmc", "vibrated"], {"dim": dim, "alpha": alpha, **options})
    pts = doc.get("profile") or []
    keys = sorted({k for p in pts for k, v in p.items() if isinstance(v, (int, float)) or v is None})
    prof = {k: np.array([nan(p.get(k)) for p in pts]) for k in keys}
    return DsmcVibrated(
        doc["dim"], doc["alpha"], doc.get("seed", options.get("seed", 1)), prof, estimate(doc, "mu_star"),
        doc.get("verdict") or {}, doc,
    )


@dataclass(frozen=True)
class Converge:
    """A convergence study in the basis size (``sonine converge``): the ``rows`` of Galerkin
    values per (theta, N), the ``verdicts`` per quantity (value, error: the truncation bar,
    status, reason, theta, window) and the ``note`` saying how it relates to the default study of
    ``transport``."""

    dim: int
    alpha: float
    reference: str
    note: str
    verdicts: Dict[str, Dict[str, Any]]
    rows: List[Dict[str, Any]]
    raw: Dict[str, Any] = field(repr=False, compare=False)


def converge(dim: int = 3, alpha: float = 0.8, **options: Any) -> Converge:
    """Convergence study (``sonine converge``); options as in ``sonine converge --help``."""
    doc = run_json(["converge"], {"dim": dim, "alpha": alpha, **options})
    return Converge(
        doc["dim"], doc["alpha"], doc.get("reference", ""), doc.get("note", ""),
        {v["quantity"]: v for v in doc.get("verdicts") or []}, doc.get("rows") or [], doc,
    )


@dataclass(frozen=True)
class DsmcGreenKubo:
    """n-particle Green-Kubo DSMC (``sonine dsmc green-kubo``): ``eta``, ``kappa``, ``mu`` as
    Estimates with the printed total bar (tail bound + 2 standard errors) and ``stderr`` with
    one standard error; ``full`` the full operator's values with their total bars around the
    run's measured a2, a3; the measured ``a2``, ``a3``, ``zeta0``."""

    dim: int
    alpha: float
    eta: Estimate
    kappa: Estimate
    mu: Estimate
    stderr: Dict[str, Estimate]
    full: Dict[str, Estimate]
    a2: Estimate
    a3: Estimate
    zeta0: Estimate
    raw: Dict[str, Any] = field(repr=False, compare=False)


def dsmc_green_kubo(dim: int = 3, alpha: float = 0.8, **options: Any) -> DsmcGreenKubo:
    """Green-Kubo DSMC (``sonine dsmc green-kubo``); options as in its ``--help``."""
    doc = run_json(["dsmc", "green-kubo"], {"dim": dim, "alpha": alpha, **options})
    return _green_kubo_result(doc, dim, alpha)


@dataclass(frozen=True)
class DsmcResponse:
    """DSMC linear response from molecularly chaotic states (``sonine dsmc response``): the
    Boltzmann ``eta``, ``kappa``, ``mu`` as Estimates with the printed total bar (tail bound +
    finite-size bound + 2 standard errors) and ``stderr`` with one standard error; ``full`` the
    full operator around the pool's measured moments and ``full_default`` at the default reference
    (empty with ``no_default_reference=True``), both with their total bars; ``first_sonine`` and
    ``modified_sonine`` the closed forms; ``curves`` the measured mean-relaxation integrands
    (``s`` in units l/v0; ``eta``, ``kappa``, ``mu`` and their ``*_err``) and ``spectral`` the
    spectral curves on the same grid; ``green_kubo`` the n-particle Green-Kubo scene at the same n
    when asked (``green_kubo=True``), else None; the ``verdict``."""

    dim: int
    alpha: float
    eta: Estimate
    kappa: Estimate
    mu: Estimate
    stderr: Dict[str, Estimate]
    full: Dict[str, Estimate]
    full_default: Dict[str, Estimate]
    first_sonine: Dict[str, float]
    modified_sonine: Dict[str, float]
    curves: Dict[str, np.ndarray]
    spectral: Dict[str, np.ndarray]
    green_kubo: Optional[DsmcGreenKubo]
    verdict: Dict[str, Any]
    raw: Dict[str, Any] = field(repr=False, compare=False)


def _green_kubo_result(doc: Dict[str, Any], dim: int, alpha: float) -> DsmcGreenKubo:
    run = doc["run"]

    def total(q: str) -> Estimate:
        r = doc[q].get("reported") or {}
        return Estimate(r.get("value", doc[q]["estimate"]["value"]), r.get("total"))

    full = {q: Estimate(v.get("value"), v.get("error")) for q, v in (doc["spectral"].get("full") or {}).items()}
    return DsmcGreenKubo(
        run["config"]["d"] if "config" in run else dim, alpha,
        total("eta"), total("kappa"), total("mu"),
        {q: Estimate(doc[q]["estimate"]["value"], doc[q]["estimate"]["error"]) for q in ("eta", "kappa", "mu")},
        full,
        Estimate(run["a2"]["value"], run["a2"]["error"]),
        Estimate(run["a3"]["value"], run["a3"]["error"]),
        Estimate(run["zeta0"]["value"], run["zeta0"]["error"]),
        doc,
    )


def dsmc_response(dim: int = 3, alpha: float = 0.8, **options: Any) -> DsmcResponse:
    """DSMC linear response (``sonine dsmc response``); options as in its ``--help``
    (``particles``, ``replicas``, ``amplitude``, ``time``, ``step``, ``pool``, ``seed``,
    ``no_default_reference``, ``green_kubo``, ``green_kubo_replicas``, ``green_kubo_time``)."""
    doc = run_json(["dsmc", "response"], {"dim": dim, "alpha": alpha, **options})
    run = doc["run"]

    def total(q: str) -> Estimate:
        r = doc[q].get("reported") or {}
        return Estimate(r.get("value", doc[q]["estimate"]["value"]), r.get("total"))

    full = {v["quantity"]: Estimate(v.get("value"), v.get("error")) for v in doc["spectral"].get("verdicts") or []}
    full_default = {
        q: Estimate(v.get("value"), v.get("error"))
        for q, v in zip(("eta", "kappa", "mu"), doc.get("full_default") or [])
    }
    curves: Dict[str, np.ndarray] = {"s": np.array(run["s"], dtype=float)}
    for q in ("eta", "kappa", "mu"):
        c = run[f"{q}_curve"]
        curves[q] = np.array([nan(p.get("value")) for p in c])
        curves[q + "_err"] = np.array([nan(p.get("error")) for p in c])
    spectral = {k: np.array([nan(x) for x in v]) for k, v in (doc["spectral"].get("curves") or {}).items()}
    gk = doc.get("green_kubo")
    return DsmcResponse(
        run["config"]["d"], run["config"]["alpha"],
        total("eta"), total("kappa"), total("mu"),
        {q: Estimate(doc[q]["estimate"]["value"], doc[q]["estimate"]["error"]) for q in ("eta", "kappa", "mu")},
        full, full_default,
        {k: v for k, v in doc["first_sonine"].items() if k.endswith("_star")},
        {k: v for k, v in doc["modified_sonine"].items() if k.endswith("_star")},
        curves, spectral,
        None if gk is None else _green_kubo_result(gk, dim, alpha),
        doc.get("verdict") or {},
        doc,
    )
