"""Extension module (Rust, PyO3): the library's command line run in-process."""

from typing import List

__version__: str

def run(args: List[str]) -> str:
    """Run ``sonine ARGS...`` (without the program name) in this process, GIL released; returns
    stdout. ValueError for bad input, RuntimeError for a failed computation."""
