"""Tests of the Python package.

Kind: agreement of two routes (the in-process package against the release binary's JSON, bit
for bit; a dask sweep against the serial calls), exact identities (the replica combination
against its formula), and behaviour (bad input raises, results pickle, the GIL is released).
The binary is SONINE_BIN, default target/release/sonine of the repository.
"""

import json
import math
import os
import pathlib
import pickle
import subprocess
import threading
import time

import numpy as np
import pytest

import sonine

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = os.environ.get("SONINE_BIN", str(ROOT / "target" / "release" / "sonine"))

CASES = [
    ("transport", {"dim": 3, "alpha": [0.5, 0.8, 1.0]}),
    ("transport", {"dim": 2, "alpha": 0.6, "basis": 10, "theta": 2.0}),
    ("spectrum", {"dim": 2, "alpha": 0.7, "basis": 5}),
    ("hcs", {"dim": 3, "alpha": 0.6, "terms": 5}),
    ("profile", {"dim": 2, "alpha": 0.9, "points": 11}),
    ("modes", {"dim": 3, "alpha": 0.8, "basis": 4, "lmax": 3, "k": [0.0, 0.5]}),
    ("dsmc_hcs", {"dim": 2, "alpha": 0.8, "particles": 2000, "collisions": 10, "burn_in": 2, "terms": 3}),
]
COMMAND = {"dsmc_hcs": ["dsmc", "hcs"], "dsmc_vibrated": ["dsmc", "vibrated"]}
QUIET = {"transport", "spectrum", "modes", "dsmc_hcs", "dsmc_vibrated"}


def cli_json(scene, options):
    opts = dict(options, json=True)
    if scene in QUIET:
        opts["quiet"] = True
    args = sonine.build_args(COMMAND.get(scene, [scene]), opts)
    out = subprocess.run([BIN, *args], capture_output=True, check=True)
    return args, out.stdout


@pytest.mark.skipif(not pathlib.Path(BIN).exists(), reason="release binary not built")
@pytest.mark.parametrize("scene,options", CASES, ids=[c[0] for c in CASES])
def test_same_bytes_and_values_as_the_binary(scene, options):
    args, stdout = cli_json(scene, options)
    # the in-process run prints exactly what the binary prints
    assert (sonine.run_text(args) + "\n").encode() == stdout
    # and the typed result holds the same numbers, bit for bit
    result = getattr(sonine, scene)(**options)
    raw = [p.raw for p in result] if isinstance(result, sonine.Transport) else result.raw
    assert raw == json.loads(stdout)


def test_transport_result_is_typed():
    t = sonine.transport(dim=3, alpha=[0.8, 1.0])
    assert len(t) == 2 and np.allclose(t.alpha, [0.8, 1.0])
    elastic = t[1]
    # elastic Chapman-Enskog values of the Sonine series (physics notes, section 8)
    assert elastic.kappa.status == "converged"
    assert abs(elastic.kappa.value - 1.0252182) <= elastic.kappa.error + 5e-8
    assert abs(elastic.eta.value - 1.0160339) <= elastic.eta.error + 5e-8
    assert elastic.mu.estimate.covers(0.0) or abs(elastic.mu.value) < 1e-10
    cols = t.columns()
    assert cols["kappa_star"].shape == (2,) and cols["kappa_status"][1] == "converged"
    df = t.to_pandas()
    assert list(df["alpha"]) == [0.8, 1.0]
    assert math.isclose(df["kappa_first_sonine"][1], 1.0)  # first Sonine kappa* = 1 at alpha = 1


def test_arrays_of_the_scenes():
    s = sonine.spectrum(dim=3, alpha=0.8, basis=4)
    ev = s.blocks[0].eigenvalues
    assert ev.dtype == complex
    # the l = 0 block holds the exact density eigenvalue 0, and the temperature eigenvalue near
    # -zeta0/2 (exactly -zeta0/2 only around the exact cooling state; sonine1 is first Sonine)
    assert np.min(np.abs(ev)) < 1e-12
    assert np.min(np.abs(ev + s.zeta0 / 2)) < 1e-2 * s.zeta0
    assert any(h["mode"] == "density" for h in s.blocks[0].hydrodynamic)
    p = sonine.profile(dim=2, alpha=0.9, points=21)
    assert p.z.shape == p.temperature.shape == p.density.shape == p.heat_flux.shape == (21,)
    assert p.temperature[0] == 1.0 and p.density[0] == 7.0  # T~(0) = 1, n~(0) = Nz
    h = sonine.hcs(dim=3, alpha=0.9, terms=6)
    assert abs(h.a2 - (-0.01579)) < 5e-6  # the brief's K = 6 check value (physics notes, section 2)
    m = sonine.modes(dim=3, alpha=0.8, basis=4, lmax=3, k=[0.0, 0.25])
    assert all(b.k.shape == (2,) for b in m.branches)


@pytest.mark.parametrize(
    "call",
    [
        lambda: sonine.transport(alpha=0.0),
        lambda: sonine.transport(alpha=1.5),
        lambda: sonine.transport(dim=4),
        lambda: sonine.transport(theta=-1.0),
        lambda: sonine.transport(samples=100),  # Monte Carlo option with the Gauss engine
        lambda: sonine.transport(no_such_option=1),
        lambda: sonine.spectrum(basis=0),
        lambda: sonine.dsmc_hcs(particles=10, collisions=1),
        lambda: sonine.transport(alpha=float("nan")),
    ],
)
def test_bad_input_raises_value_error(call):
    with pytest.raises(ValueError) as e:
        call()
    assert "\n" not in str(e.value) and str(e.value)


def test_a_failed_computation_raises_runtime_error():
    # the full operator at d = 2, alpha = 0.2 around first-Sonine chi gives
    # mu*/(kappa* - mu*) = 5.5 >= 4: no steady profile
    with pytest.raises(RuntimeError, match="no steady profile"):
        sonine.profile(dim=2, alpha=0.2, points=3, reference="sonine1")


def test_results_pickle():
    objs = [
        sonine.transport(dim=2, alpha=[0.7, 0.9]),
        sonine.spectrum(basis=3),
        sonine.hcs(terms=4),
        sonine.profile(points=5),
        sonine.dsmc_hcs(dim=2, particles=2000, collisions=10, burn_in=2, terms=2),
        sonine.combine([sonine.Estimate(1.0, 0.1), sonine.Estimate(1.2, 0.1)]),
    ]
    for o in objs:
        back = pickle.loads(pickle.dumps(o))
        assert type(back) is type(o)
        raw = getattr(o, "raw", None)
        if raw is not None:
            assert back.raw == raw
    t = objs[0]
    assert pickle.loads(pickle.dumps(t)).points[0].kappa == t.points[0].kappa


def test_the_gil_is_released_during_a_computation():
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(1)
            time.sleep(0.002)

    counter = threading.Thread(target=count)
    counter.start()
    time.sleep(0.01)
    before = len(ticks)
    # a computation of a few tenths of a second: with the GIL held, the counter could not run
    sonine.dsmc_hcs(dim=3, particles=20000, collisions=20, burn_in=2, terms=2)
    during = len(ticks) - before
    done.set()
    counter.join()
    assert during >= 5, during


def test_combine_is_the_between_replica_bar():
    ests = [sonine.Estimate(x, 0.5) for x in (1.0, 2.0, 4.0)]
    c = sonine.combine(ests)
    mean = 7.0 / 3.0
    s = math.sqrt(sum((x - mean) ** 2 for x in (1.0, 2.0, 4.0)) / 2)
    assert c.value == pytest.approx(mean, abs=1e-15)
    assert c.error == pytest.approx(s / math.sqrt(3), abs=1e-15)
    assert c.error_within == pytest.approx(math.sqrt(3 * 0.25) / 3, abs=1e-15)
    with pytest.raises(ValueError):
        sonine.combine(ests[:1])


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True) as cluster:
        with distributed.Client(cluster) as c:
            yield c


def test_sweep_on_two_workers_equals_the_serial_calls(client):
    alphas = [0.5, 0.7, 0.9]
    s = sonine.sweep("transport", [{"alpha": a} for a in alphas], client=client, dim=2)
    assert len(client.scheduler_info()["workers"]) == 2
    for a, r in zip(alphas, s.results):
        serial = sonine.transport(dim=2, alpha=a)
        assert [p.raw for p in r] == [p.raw for p in serial]
    rows = s.rows()
    assert [r["alpha"] for r in rows] == alphas and all(r["param_dim"] == 2 for r in rows)
    assert len(s.to_pandas()) == 3
    with pytest.raises(ValueError):
        sonine.sweep("no_such_scene", [{}], client=client)


def test_dsmc_replicas_combine_independent_seeds(client):
    opts = dict(dim=2, alpha=0.8, particles=2000, collisions=10, burn_in=2, terms=2)
    r = sonine.dsmc_replicas("dsmc_hcs", replicas=3, seed=5, client=client, **opts)
    assert r.seeds == [5, 6, 7]
    serial = [sonine.dsmc_hcs(seed=x, **opts) for x in r.seeds]
    assert [x.raw for x in r.runs] == [x.raw for x in serial]
    want = sonine.combine([x.a2 for x in serial])
    assert r.combined["a2"] == want
    # independent seeds: the runs differ
    assert len({x.a2.value for x in serial}) == 3


def test_errors_name_keyword_arguments_not_flags():
    # the library refuses --auto-climb-basis 49; the Python message names the keyword argument
    with pytest.raises(ValueError) as e:
        sonine.transport(dim=3, alpha=0.8, auto_climb_basis=49)
    msg = str(e.value)
    assert "auto_climb_basis=" in msg and "--" not in msg, msg


def test_a_missing_optional_dependency_names_its_extra(monkeypatch):
    import builtins

    real = builtins.__import__

    def no_pandas(name, *a, **k):
        if name == "pandas" or name.startswith("pandas."):
            raise ImportError("no pandas here")
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_pandas)
    monkeypatch.delitem(__import__("sys").modules, "pandas", raising=False)
    t = sonine.transport(dim=3, alpha=1.0, basis=4, reference="sonine1", no_reference_part=True)
    with pytest.raises(ImportError) as e:
        t.to_pandas()
    assert "sonine[table]" in str(e.value)


@pytest.mark.skipif(not pathlib.Path(BIN).exists(), reason="release binary not built")
def test_converge_and_green_kubo_scenes_equal_the_binary():
    for scene, cmd, options in (
        (sonine.converge, ["converge"], {"dim": 3, "alpha": 0.8}),
        (sonine.dsmc_green_kubo, ["dsmc", "green-kubo"],
         {"dim": 2, "alpha": 0.7, "particles": 400, "replicas": 4, "time": 120.0}),
    ):
        r = scene(**options)
        args = sonine.build_args(cmd, dict(options, json=True, quiet=True))
        out = subprocess.run([BIN, *args], capture_output=True, check=True).stdout
        assert r.raw == json.loads(out)
    g = sonine.dsmc_green_kubo(dim=2, alpha=0.7, particles=400, replicas=4, time=120.0)
    for q in ("eta", "kappa", "mu"):
        # the printed bar is the total: tail bound + finite-size bound + 2 standard errors
        fs = g.raw[q]["reported"]["parts"]["finite_size"]
        assert getattr(g, q).error == pytest.approx(g.raw[q]["tail_bound"] + fs + 2 * g.stderr[q].error, rel=1e-12)
        assert g.full[q].error is not None
    c = sonine.converge(dim=3, alpha=0.8)
    assert set(c.verdicts) == {"kappa", "mu", "eta"} and c.note


RESPONSE = dict(dim=3, alpha=0.7, particles=200, replicas=4, pool=2000, no_default_reference=True)


def test_dsmc_response_scene():
    r = sonine.dsmc_response(**RESPONSE)
    assert (r.dim, r.alpha) == (3, 0.7)
    for q in ("eta", "kappa", "mu"):
        # the printed bar is the total: tail bound + finite-size bound + 2 standard errors
        parts = r.raw[q]["reported"]["parts"]
        want = parts["truncation"] + parts["finite_size"] + 2 * r.stderr[q].error
        assert getattr(r, q).error == pytest.approx(want, rel=1e-12)
        assert getattr(r, q).value == r.raw[q]["reported"]["value"]
        assert r.full[q].value is not None and r.full[q].error is not None
        n = len(r.raw["run"]["s"])
        assert r.curves[q].shape == r.curves[q + "_err"].shape == r.spectral[q].shape == (n,)
    # no_default_reference: the default reference's full operator is not computed
    assert r.full_default == {} and r.raw["full_default"] is None
    assert r.green_kubo is None and "green_kubo" not in r.raw
    assert set(r.first_sonine) >= {"eta_star", "kappa_star", "mu_star"}
    # seeded: the same numbers again
    assert sonine.dsmc_response(**RESPONSE).raw == r.raw


@pytest.mark.skipif(not pathlib.Path(BIN).exists(), reason="release binary not built")
def test_dsmc_response_scene_equals_the_binary():
    r = sonine.dsmc_response(**RESPONSE)
    args = sonine.build_args(["dsmc", "response"], dict(RESPONSE, json=True, quiet=True))
    out = subprocess.run([BIN, *args], capture_output=True, check=True).stdout
    assert r.raw == json.loads(out)


def test_dsmc_response_green_kubo_is_the_green_kubo_scene_at_the_same_n():
    r = sonine.dsmc_response(green_kubo=True, green_kubo_replicas=4, green_kubo_time=300, **RESPONSE)
    g = sonine.dsmc_green_kubo(dim=3, alpha=0.7, particles=200, replicas=4, time=300)
    assert r.green_kubo == g and r.green_kubo.raw == g.raw
    assert {k: v for k, v in r.raw.items() if k != "green_kubo"} == sonine.dsmc_response(**RESPONSE).raw


def test_dsmc_response_errors_name_keyword_arguments():
    # the library's one-line refusals, as ValueError
    with pytest.raises(ValueError, match="amplitude eps must be finite and positive"):
        sonine.dsmc_response(amplitude=-0.1)
    with pytest.raises(ValueError, match="pool"):
        sonine.dsmc_response(particles=500, pool=400)
    # flags of the command line are named as the keyword arguments that set them
    for bad, name in ((dict(bogus_option=1), "bogus_option="), (dict(green_kubo_replicas=4), "green_kubo=")):
        with pytest.raises(ValueError) as e:
            sonine.dsmc_response(**bad)
        msg = str(e.value)
        assert name in msg and "--" not in msg, msg
