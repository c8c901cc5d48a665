"""Shared machinery: argument building, the in-process call, value-with-error types.

Every scene runs the library's command line inside this process (``sonine._sonine.run``), with
``--json``: the Python results carry exactly the numbers, defaults, refusals and verdicts of the
``sonine`` binary (the same inputs give the same bytes). The typed result classes of
``sonine.scenes`` read that JSON; the untouched document stays available as ``result.raw``.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from typing import Any, Dict, Iterable, List, Optional, Sequence, Union

from . import _sonine

Number = Union[int, float]


def _fmt(value: Any) -> str:
    """One CLI value: floats in shortest round-trip form, sequences comma-joined."""
    if isinstance(value, bool):
        raise TypeError("booleans are flags, not values")
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"non-finite value {value!r}")
        return repr(value)
    if isinstance(value, (list, tuple)):
        return ",".join(_fmt(v) for v in value)
    try:  # numpy scalars and arrays
        import numpy as np

        if isinstance(value, np.ndarray):
            return ",".join(_fmt(v) for v in value.tolist())
        if isinstance(value, np.generic):
            return _fmt(value.item())
    except ImportError:  # pragma: no cover - numpy is a dependency
        pass
    return str(value)


def build_args(command: Sequence[str], options: Dict[str, Any]) -> List[str]:
    """``["transport"], {"dim": 3, "auto_max": 16, "json": True}`` ->
    ``["transport", "--dim", "3", "--auto-max", "16", "--json"]``. ``None`` drops an option,
    ``True`` is a flag, ``False`` leaves it out."""
    args = list(command)
    for key, value in options.items():
        if value is None or value is False:
            continue
        flag = "--" + key.replace("_", "-")
        if value is True:
            args.append(flag)
        else:
            args.extend([flag, _fmt(value)])
    return args


def _optional(module: str, extra: str):
    """Import an optional dependency, or raise ImportError naming the extra that installs it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as e:
        raise ImportError(
            f"this needs {module}, an optional dependency: pip install 'sonine[{extra}]' (or pip install {module})"
        ) from e


_FLAG = re.compile(r"--([a-z][a-z0-9-]*)")


def _keywords(message: str) -> str:
    """The library's message with command-line flags named as keyword arguments
    (``--auto-climb-basis`` -> ``auto_climb_basis=``)."""
    return _FLAG.sub(lambda m: m.group(1).replace("-", "_") + "=", message)


def _run(args: List[str]) -> str:
    try:
        return _sonine.run(args)
    except ValueError as e:
        raise ValueError(_keywords(str(e))) from None
    except RuntimeError as e:
        raise RuntimeError(_keywords(str(e))) from None


def run_json(command: Sequence[str], options: Dict[str, Any], quiet: bool = True) -> Any:
    """Run ``sonine COMMAND --json [options]`` in-process and parse its JSON.

    Raises ``ValueError`` for bad input and ``RuntimeError`` when the computation fails, each with
    the library's one-line message. The GIL is released while the library computes.
    """
    opts = dict(options)
    opts["json"] = True
    if quiet:
        opts.setdefault("quiet", True)
    return json.loads(_run(build_args(command, opts)))


def run_text(args: Iterable[str]) -> str:
    """Run ``sonine ARGS...`` in-process and return what the binary prints on stdout."""
    return _sonine.run([str(a) for a in args])


@dataclass(frozen=True)
class Estimate:
    """A value with its error bar (one standard error for statistics, a bound for studies);
    ``error`` is None where no bar exists and ``value`` None where no value is given."""

    value: Optional[float]
    error: Optional[float] = None

    def __float__(self) -> float:
        return math.nan if self.value is None else float(self.value)

    def covers(self, x: float, k: float = 1.0) -> bool:
        """True if |x - value| <= k error (False without a value or a bar)."""
        if self.value is None or self.error is None:
            return False
        return abs(x - self.value) <= k * self.error


def estimate(doc: Dict[str, Any], key: str) -> Estimate:
    """``doc[key]`` with ``doc[key + "_err"]``."""
    return Estimate(doc.get(key), doc.get(key + "_err"))


def nan(x: Optional[float]) -> float:
    return math.nan if x is None else float(x)
