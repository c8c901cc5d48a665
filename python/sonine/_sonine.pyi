"""Extension module (Rust, PyO3): the library's command line run in-process."""

from typing import Any, Dict, List

__version__: str

def run(args: List[str]) -> str:
    """Run ``sonine ARGS...`` (without the program name) in this process, GIL released; returns
    stdout. ValueError for bad input, RuntimeError for a failed computation."""

def operator(dim: int, alpha: float, basis: int, theta: float, blocks: List[int], reference: str) -> Dict[str, Any]:
    """The Galerkin operator as little-endian f64 buffers (``sonine.operator`` wraps them)."""

def radial_functions(dim: int, l: int, basis: int, theta: float, c: List[float]) -> bytes:
    """R_nl(c/sqrt(theta)) as row-major f64 bytes of shape (len(c), basis)."""
