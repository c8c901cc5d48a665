"""sonine: the linearized inelastic Boltzmann equation of a dilute granular gas around its
homogeneous cooling state, solved by a spectral Sonine (Laguerre) Galerkin method, in-process.

Scenes (keyword options as in the ``sonine`` command line, same defaults and verdicts):
``transport``, ``converge``, ``spectrum``, ``hcs``, ``profile``, ``modes``, ``dsmc_hcs``,
``dsmc_green_kubo``, ``dsmc_response``, ``dsmc_vibrated``.
The operator itself as numpy arrays (blocks, eigenvectors, Green-Kubo vectors, basis):
``operator``, ``radial_functions`` (module ``sonine.operator``).
Sweeps through dask.distributed: ``sweep``, ``dsmc_replicas`` (module ``sonine.sweep``).
Bad input raises ``ValueError``, a failed computation ``RuntimeError``, with the library's
message. Units: docs/theory.md of the repository (reduced coefficients kappa*, mu*, eta*; rates
in units of v0/l, v0 = sqrt(2T/m) and l the mean free path of the seed's (2.7), which is
4.01 times 1/nu0 at d = 3; scaled vibrated-gas variables).
"""

from ._core import Estimate, build_args, run_text
from ._sonine import __version__
from .scenes import (
    Block,
    Branch,
    Coefficient,
    Converge,
    DsmcGreenKubo,
    DsmcHcs,
    DsmcResponse,
    DsmcVibrated,
    Hcs,
    Modes,
    Profile,
    Spectrum,
    Transport,
    TransportPoint,
    converge,
    dsmc_green_kubo,
    dsmc_hcs,
    dsmc_response,
    dsmc_vibrated,
    hcs,
    modes,
    profile,
    spectrum,
    transport,
)
from .operator import GreenKuboVectors, Operator, OperatorBlock, operator, radial_functions
from .sweep import Combined, Replicas, Sweep, combine, dsmc_replicas, sweep

__all__ = [
    "__version__", "Estimate", "build_args", "run_text",
    "Block", "Branch", "Coefficient", "Converge", "DsmcGreenKubo", "DsmcHcs", "DsmcResponse", "DsmcVibrated", "Hcs", "Modes", "Profile",
    "Spectrum", "Transport", "TransportPoint",
    "converge", "dsmc_green_kubo", "dsmc_hcs", "dsmc_response", "dsmc_vibrated", "hcs", "modes", "profile", "spectrum", "transport",
    "GreenKuboVectors", "Operator", "OperatorBlock", "operator", "radial_functions",
    "Combined", "Replicas", "Sweep", "combine", "dsmc_replicas", "sweep",
]
