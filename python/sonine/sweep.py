"""Sweeps past one machine: map a scene over parameter points through a dask.distributed Client.

Each point is an independent, deterministic computation (the DSMC is seeded), so a sweep is an
embarrassingly parallel map; dask does the scheduling (no scheduler of our own). Results come
back in the order of the points and are the same objects, with the same numbers, as the serial
calls. ``dsmc_replicas`` runs independent seeds of a DSMC scene and combines them with the
between-replica error bar.

    from dask.distributed import Client, LocalCluster
    import sonine
    with Client(LocalCluster(n_workers=2, threads_per_worker=1)) as client:
        s = sonine.sweep("transport", [{"dim": 2, "alpha": a} for a in (0.5, 0.7, 0.9)], client=client)
        table = s.to_pandas()
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass, fields, is_dataclass
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Union

import numpy as np

from . import scenes
from ._core import _optional, Estimate

SCENES: Dict[str, Callable[..., Any]] = {
    "transport": scenes.transport,
    "converge": scenes.converge,
    "dsmc_green_kubo": scenes.dsmc_green_kubo,
    "dsmc_response": scenes.dsmc_response,
    "spectrum": scenes.spectrum,
    "hcs": scenes.hcs,
    "profile": scenes.profile,
    "modes": scenes.modes,
    "dsmc_hcs": scenes.dsmc_hcs,
    "dsmc_vibrated": scenes.dsmc_vibrated,
}


def _call(scene: str, kwargs: Dict[str, Any]) -> Any:
    return SCENES[scene](**kwargs)


@contextlib.contextmanager
def _client(client: Any, n_workers: int):
    if client is not None:
        yield client
        return
    distributed = _optional("dask.distributed", "sweep")
    Client, LocalCluster = distributed.Client, distributed.LocalCluster

    with LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True) as cluster:
        with Client(cluster) as c:
            yield c


def _scalars(obj: Any, prefix: str = "") -> Dict[str, Any]:
    """Flatten the scalar attributes of a result (Estimates become value and _err columns)."""
    out: Dict[str, Any] = {}
    if not is_dataclass(obj):
        return out
    for f in fields(obj):
        if f.name == "raw":
            continue
        v = getattr(obj, f.name)
        name = prefix + f.name
        if isinstance(v, Estimate):
            out[name] = v.value
            out[name + "_err"] = v.error
        elif isinstance(v, (int, float, str)) or v is None:
            out[name] = v
    return out


@dataclass
class Sweep:
    """The points of a sweep and their results, in order."""

    scene: str
    points: List[Dict[str, Any]]
    results: List[Any]

    def rows(self) -> List[Dict[str, Any]]:
        """One row per result (per alpha for transport), with the point's parameters first."""
        rows: List[Dict[str, Any]] = []
        for p, r in zip(self.points, self.results):
            if isinstance(r, scenes.Transport):
                cols = r.columns()
                for i in range(len(r)):
                    row = {f"param_{k}": v for k, v in p.items()}
                    row.update({k: (v[i].item() if isinstance(v, np.ndarray) else v[i]) for k, v in cols.items()})
                    rows.append(row)
            else:
                row = {f"param_{k}": v for k, v in p.items()}
                row.update(_scalars(r))
                rows.append(row)
        return rows

    def to_pandas(self):
        """All rows in one pandas DataFrame (needs pandas)."""
        pd = _optional("pandas", "table")

        return pd.DataFrame(self.rows())


def sweep(
    scene: str,
    points: Iterable[Dict[str, Any]],
    client: Any = None,
    n_workers: int = 2,
    **common: Any,
) -> Sweep:
    """Run ``scene`` (a name of ``SCENES``) at every point (a dict of keyword arguments, merged
    over ``common``) through ``client`` (a dask.distributed Client; default: a LocalCluster of
    ``n_workers`` processes, closed afterwards). Results are gathered in the order of the
    points; a failed point raises its exception here."""
    if scene not in SCENES:
        raise ValueError(f"unknown scene {scene!r}: one of {', '.join(SCENES)}")
    pts = [{**common, **p} for p in points]
    if not pts:
        raise ValueError("a sweep needs at least one point")
    with _client(client, n_workers) as c:
        futures = c.map(_call, [scene] * len(pts), pts, pure=False)
        results = c.gather(futures)
    return Sweep(scene, pts, list(results))


@dataclass(frozen=True)
class Combined:
    """One quantity over R independent replicas: the mean, its error bar from the spread between
    replicas (s/sqrt(R), s the sample standard deviation), and for comparison the bar the runs'
    own error bars give for the mean (sqrt(sum e_i^2)/R)."""

    value: float
    error: float
    error_within: Optional[float]
    replicas: int

    @property
    def estimate(self) -> Estimate:
        return Estimate(self.value, self.error)


def combine(estimates: Sequence[Estimate]) -> Combined:
    """Combine independent replica estimates of one quantity (needs at least two values)."""
    vals = np.array([e.value for e in estimates if e.value is not None], dtype=float)
    if len(vals) < 2:
        raise ValueError("combining replicas needs at least two values for an error bar")
    errs = [e.error for e in estimates if e.value is not None]
    within = None if any(x is None for x in errs) else math.sqrt(sum(x * x for x in errs)) / len(vals)
    return Combined(float(vals.mean()), float(vals.std(ddof=1) / math.sqrt(len(vals))), within, len(vals))


@dataclass
class Replicas:
    """R independent runs of a DSMC scene (seeds ``seed``, ``seed + 1``, ...), and the combined
    value of each of its Estimate attributes."""

    scene: str
    seeds: List[int]
    runs: List[Any]
    combined: Dict[str, Combined]


def dsmc_replicas(
    scene: str = "dsmc_hcs",
    replicas: int = 4,
    seed: int = 1,
    client: Any = None,
    n_workers: int = 2,
    **options: Any,
) -> Replicas:
    """Run ``replicas`` independent seeds of ``dsmc_hcs`` or ``dsmc_vibrated`` through dask and
    combine every Estimate attribute (a2, a3, zeta0, mu_star, ...) with ``combine``."""
    if scene not in ("dsmc_hcs", "dsmc_vibrated"):
        raise ValueError(f"dsmc_replicas runs dsmc_hcs or dsmc_vibrated, not {scene!r}")
    if replicas < 2:
        raise ValueError("at least two replicas are needed for an error bar")
    seeds = [seed + i for i in range(replicas)]
    s = sweep(scene, [{"seed": x} for x in seeds], client=client, n_workers=n_workers, **options)
    names = [f.name for f in fields(s.results[0]) if isinstance(getattr(s.results[0], f.name), Estimate)]
    combined = {}
    for n in names:
        ests = [getattr(r, n) for r in s.results]
        if sum(e.value is not None for e in ests) >= 2:
            combined[n] = combine(ests)
    return Replicas(scene, seeds, s.results, combined)
