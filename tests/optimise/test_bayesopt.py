"""The BO loop: finds a known minimum, survives failures, and resumes exactly after a SIGKILL."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
from crosswind.optimise.bayesopt import BOSettings, fit_surrogate, run, unique_rows
from crosswind.optimise.log import EvaluationLog, line_digest


def branin(u):
    x1, x2 = 15 * u[0] - 5, 15 * u[1]
    return (x2 - 5.1 / (4 * math.pi**2) * x1**2 + 5 / math.pi * x1 - 6) ** 2 + 10 * (1 - 1 / (8 * math.pi)) * math.cos(x1) + 10


BRANIN_MIN = 0.397887


@pytest.mark.parametrize("batch", [1, 2])
def test_finds_the_branin_minimum_within_budget(tmp_path, batch):
    """Six seeds, not one: a single lucky seed hid proposals that walked in small steps and stalled."""
    gaps = []
    for seed in range(1, 7):
        result = run(lambda pts: [(branin(p), {}) for p in pts], 2, BOSettings(budget=50, batch=batch, seed=seed),
                     EvaluationLog(tmp_path / f"log-{seed}.jsonl"), lambda x: True)
        assert len(result.entries) == 50
        gaps.append(result.best.J - BRANIN_MIN)
    assert max(gaps) < 0.05 and float(np.median(gaps)) < 0.005, gaps


def test_a_failing_region_does_not_stop_the_run(tmp_path):
    def objective(pts):
        return [(float("nan") if p[0] > 0.6 else branin(p), {}) for p in pts]

    result = run(objective, 2, BOSettings(budget=24, seed=1), EvaluationLog(tmp_path / "log.jsonl"), lambda x: True)
    assert len(result.entries) == 24
    assert result.failed > 0
    assert all(e.J is None for e in result.entries if e.status == "failed")
    assert result.best.x_unit[0] <= 0.6 and result.best.J < 2.0  # the minimum near (0.12, 0.82) is found
    log = [json.loads(line) for line in (tmp_path / "log.jsonl").read_text().splitlines()]
    assert len(log) == 24 and sum(e["status"] == "failed" for e in log) == result.failed


def test_proposals_respect_the_feasible_region(tmp_path):
    def feasible(x):
        return x[0] + x[1] <= 1.0

    def violation(x):
        return max(0.0, x[0] + x[1] - 1.0)

    result = run(lambda pts: [(float((p[0] - 0.7) ** 2 + (p[1] - 0.7) ** 2), {}) for p in pts], 2,
                 BOSettings(budget=16, seed=2), EvaluationLog(tmp_path / "log.jsonl"), feasible, violation)
    assert all(feasible(np.array(e.x_unit)) for e in result.entries)
    assert result.best.J < 0.1  # the constrained optimum (0.5, 0.5) has J = 0.08


def test_duplicates_are_dropped_before_fitting():
    x = np.array([[0.1, 0.2], [0.5, 0.5], [0.1, 0.2], [0.9, 0.1]])
    assert list(unique_rows(x)) == [0, 1, 3]
    _, dropped = fit_surrogate(x, np.array([1.0, 2.0, 1.0, 3.0]), BOSettings(), np.random.default_rng(0))
    assert dropped == 1


SCRIPT = textwrap.dedent("""
    import math, sys, time
    from pathlib import Path
    from crosswind.optimise.bayesopt import BOSettings, run
    from crosswind.optimise.log import EvaluationLog

    def branin(u):
        x1, x2 = 15 * u[0] - 5, 15 * u[1]
        return (x2 - 5.1 / (4 * math.pi**2) * x1**2 + 5 / math.pi * x1 - 6) ** 2 + 10 * (1 - 1 / (8 * math.pi)) * math.cos(x1) + 10

    def objective(points):
        out = []
        for p in points:
            time.sleep(float(sys.argv[3]))
            out.append((branin(p), {}))
        return out

    run(objective, 2, BOSettings(budget=14, batch=2, seed=5, initial_points=5), EvaluationLog(Path(sys.argv[1])),
        lambda x: True, resume=sys.argv[2] == "resume")
""")


def _essential(path):
    return [(e["index"], e["batch"], e["source"], e["x_unit"], e["J"], e["status"])
            for e in EvaluationLog(path).read()]


def test_killed_and_resumed_run_equals_an_uninterrupted_one(tmp_path):
    script = tmp_path / "bo.py"
    script.write_text(SCRIPT)
    whole = tmp_path / "whole.jsonl"
    subprocess.run([sys.executable, str(script), str(whole), "fresh", "0"], check=True, timeout=300)
    killed = tmp_path / "killed.jsonl"
    proc = subprocess.Popen([sys.executable, str(script), str(killed), "fresh", "0.2"])
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        if killed.exists() and len(killed.read_text().splitlines()) >= 7:
            break
        time.sleep(0.01)
    assert proc.poll() is None, "the run ended before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    k = len(EvaluationLog(killed).read())
    assert 7 <= k < 14
    subprocess.run([sys.executable, str(script), str(killed), "resume", "0"], check=True, timeout=300)
    assert _essential(killed) == _essential(whole)


def test_a_run_resumed_from_any_point_of_its_log_equals_the_uninterrupted_one(tmp_path):
    """Every cut of the log (between batches, inside one, out of completion order) resumes to the same run;
    the refits go through an executor, as in stage 1, so a refit in flight at the cut is recomputed."""
    from concurrent.futures import ThreadPoolExecutor

    settings = BOSettings(budget=20, batch=2, seed=4, initial_points=5)

    def go(path, resume):
        with ThreadPoolExecutor(1) as pool:
            return run(lambda pts: [(branin(p), {}) for p in pts], 2, settings, EvaluationLog(path), lambda x: True,
                       resume=resume, executor=pool)

    whole = go(tmp_path / "whole.jsonl", False)
    assert any(e.gp is not None and e.gp.n > 5 for e in whole.entries)  # refits did happen and were used
    lines = (tmp_path / "whole.jsonl").read_text().splitlines()
    # batches: 0 = evaluations 0-4, then 5-6, 7-8, 9-10, ...
    for cut in (6, 8, 9, 11, 13, 14, 17):
        kept = lines[:cut]  # the first ``cut`` evaluations
        if cut in (9, 13):  # a complete batch whose two evaluations finished in the other order
            kept[-2], kept[-1] = kept[-1], kept[-2]
        (tmp_path / f"cut{cut}.jsonl").write_text("\n".join(kept) + "\n")
        EvaluationLog(tmp_path / f"cut{cut}.jsonl").records.write_text("".join(line_digest(k) + "\n" for k in kept))
        go(tmp_path / f"cut{cut}.jsonl", True)
        assert _essential(tmp_path / f"cut{cut}.jsonl") == _essential(tmp_path / "whole.jsonl"), cut


@pytest.mark.parametrize("kind", ["ei", "lcb"])
def test_acquisition_gradient_matches_finite_differences(kind):
    from crosswind.optimise.bayesopt import acquisition

    rng = np.random.default_rng(4)
    x = rng.random((12, 3))
    j = np.array([branin(p[:2]) + p[2] for p in x])
    settings = BOSettings(acquisition=kind)
    s, _ = fit_surrogate(x, j, settings, rng, failed=rng.random((2, 3)))
    best = s.best
    for p in rng.random((5, 3)):
        value, grad = acquisition(s, p[None, :], best, settings, with_gradient=True)
        h = 1e-6
        fd = [(acquisition(s, (p + h * e)[None, :], best, settings)[0] - value[0]) / h for e in np.eye(3)]
        assert np.allclose(grad[0], fd, rtol=1e-3, atol=1e-6)


def _gpy_twin(s):
    """GPy's own model with the surrogate's data and hyperparameters."""
    import GPy

    kernel = GPy.kern.Matern52(s.x.shape[1], variance=s.params[0], lengthscale=s.params[1:-1], ARD=True)
    return GPy.models.GPRegression(s.x, s.y[:, None], kernel, noise_var=s.params[-1])


def test_closed_form_prediction_matches_gpy():
    rng = np.random.default_rng(9)
    x = rng.random((25, 4))
    j = np.array([branin(p[:2]) * (1 + p[2]) + p[3] for p in x])
    s, _ = fit_surrogate(x, j, BOSettings(), rng)
    assert np.ptp(s.params[1:-1]) > 0  # ARD: a fitted lengthscale per input
    model = _gpy_twin(s)
    xq = np.vstack([rng.random((7, 4)), x[:2]])  # and two training points
    mu_gpy, var_gpy = model.predict_noiseless(xq)
    dmu_gpy, dvar_gpy = model.predictive_gradients(xq)
    one = [s.predict_with_gradient(q[None, :]) for q in xq]  # the single-point path of the L-BFGS-B search
    for mu, var, dmu, dvar in (s.predict_with_gradient(xq), [np.concatenate(c) for c in zip(*one)]):
        assert np.allclose(mu, mu_gpy.ravel(), rtol=1e-8, atol=1e-10)
        assert np.allclose(var, var_gpy.ravel(), rtol=1e-6, atol=1e-10)
        assert np.allclose(dmu, dmu_gpy[:, :, 0], rtol=1e-6, atol=1e-8)
        assert np.allclose(dvar, dvar_gpy, rtol=1e-5, atol=1e-8)
    mu, var, _, _ = s.predict_with_gradient(xq, gradient=False)  # the candidates' path
    assert np.allclose(mu, mu_gpy.ravel(), rtol=1e-8, atol=1e-10)
    assert np.allclose(var, var_gpy.ravel(), rtol=1e-6, atol=1e-10)


def test_a_pending_point_conditions_the_posterior_like_gpy():
    rng = np.random.default_rng(3)
    x = rng.random((20, 3))
    s, _ = fit_surrogate(x, np.array([branin(p[:2]) + p[2] for p in x]), BOSettings(), rng)
    model = _gpy_twin(s)
    extra = rng.random(3)
    s.condition_on(extra, -1.5)
    model.set_XY(np.vstack([model.X, extra]), np.vstack([model.Y, [[-1.5]]]))
    xq = np.vstack([rng.random((6, 3)), extra])
    mu, sd = s.predict(xq)
    mu_gpy, var_gpy = model.predict_noiseless(xq)
    assert np.allclose(mu, mu_gpy.ravel(), rtol=1e-8, atol=1e-10)
    assert np.allclose(sd**2, var_gpy.ravel(), rtol=1e-6, atol=1e-10)
    assert abs(mu[-1] + 1.5) < 1e-3  # the pending point's assumed value is (almost) interpolated
