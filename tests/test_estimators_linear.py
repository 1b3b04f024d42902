"""Batch = smoother on a linear-Gaussian problem; the batch covariance = the KKT inverse."""

from types import SimpleNamespace

import casadi as ca
import numpy as np
import pytest

from slinav_opt.estimation import batch, kalman, odproblem
from slinav_opt.config import BatchSettings


def linear_problem(n=40, seed=0, h=10.0, noise_scale=None, blocks=("range", "accelerometer")):
    """A linear-Gaussian OD chain with its truth.

    noise_scale: {type: k} draws that type's noise at k x its configured sigma.
    blocks: range (two random linear combinations of the state at even nodes),
    doppler (two more at odd nodes), accelerometer (w measured every 3rd interval).
    """
    scale = {"range": 1.0, "doppler": 1.0, "accelerometer": 1.0, **(noise_scale or {})}
    rng = np.random.default_rng(seed)
    x, w, env, gm, k = ca.SX.sym("x", 6), ca.SX.sym("w", 3), ca.SX.sym("env", 1), ca.SX.sym("gm"), ca.SX.sym("k")
    om2 = 1e-6
    a = np.block([[np.eye(3), h * np.eye(3)], [-om2 * h * np.eye(3), np.eye(3)]])
    rot = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    b = np.vstack([0.5 * h * h * rot, h * rot])
    step = ca.Function("lin_step", [x, w, env, gm, k], [ca.mtimes(ca.DM(a), x) + ca.mtimes(ca.DM(b), w)])
    sigma0 = np.array([1.0, 1.0, 1.0, 1e-2, 1e-2, 1e-2])
    sigma_w = np.full(3, 1e-3)
    x0_prior = np.array([100.0, -50.0, 20.0, 0.1, 0.2, -0.1])
    x_true = [x0_prior + sigma0 * rng.standard_normal(6)]
    ws = sigma_w * rng.standard_normal((n, 3))
    for i in range(n):
        x_true.append(a @ x_true[-1] + b @ ws[i])
    x_true = np.array(x_true)
    x_ref = [x0_prior]
    for i in range(n):
        x_ref.append(a @ x_ref[-1])
    # node measurements: two random linear combinations of the state at every other node
    xs, ws_, ps, me = ca.SX.sym("x", 6), ca.SX.sym("w", 3), ca.SX.sym("p", 5), ca.SX.sym("me", 6)
    hnode = ca.Function("h_lin", [xs, ws_, ps, me], [ca.dot(me, xs)])
    idx = np.repeat(np.arange(0, n + 1, 2), 2)
    rows = rng.normal(size=(len(idx), 6))
    sig = np.full((len(idx), 1), 0.5)
    obs = np.einsum("ij,ij->i", rows, x_true[idx])[:, None] + scale["range"] * sig * rng.standard_normal((len(idx), 1))
    blk = odproblem.MeasBlock("range", "node", idx, rows, obs, sig, idx * h, hnode)
    idx_d = np.repeat(np.arange(1, n + 1, 2), 2)
    rows_d = rng.normal(size=(len(idx_d), 6))
    sig_d = np.full((len(idx_d), 1), 0.3)
    obs_d = (np.einsum("ij,ij->i", rows_d, x_true[idx_d])[:, None]
             + scale["doppler"] * sig_d * rng.standard_normal((len(idx_d), 1)))
    blk_d = odproblem.MeasBlock("doppler", "node", idx_d, rows_d, obs_d, sig_d, idx_d * h, hnode)
    # interval measurements of the stochastic acceleration (an accelerometer)
    me4 = ca.SX.sym("me", 4)
    hacc = ca.Function("h_acc", [xs, ws_, ps, me4], [ws_ * me4[3]])
    kk = np.arange(0, n, 3)
    sig_a = np.full((len(kk), 3), 5e-3)
    obs_a = ws[kk] * h + scale["accelerometer"] * sig_a * rng.standard_normal((len(kk), 3))
    blk2 = odproblem.MeasBlock("accelerometer", "interval", kk, np.column_stack([np.zeros((len(kk), 3)), np.full(len(kk), h)]),
                               obs_a, sig_a, kk * h, hacc)
    chosen = [b_ for b_ in (blk, blk_d, blk2) if b_.name in blocks]
    prob = odproblem.ODProblem(np.arange(n + 1) * h, h, step, np.zeros((n, 1)), np.array(x_ref), x0_prior, sigma0, sigma_w,
                               1.0, np.ones(5), (), (), chosen)
    return prob, x_true


@pytest.fixture(scope="module")
def solved():
    prob, x_true = linear_problem()
    b = batch.estimate(prob, BatchSettings(tol=1e-12))
    s = kalman.estimate(prob, smoother=True)
    return prob, b, s


def test_batch_equals_rts_smoother(solved):
    prob, b, s = solved
    assert b.converged
    sig = np.sqrt(np.einsum("kii->ki", s.cov_x))
    rel = np.abs(b.x - s.x) / sig
    print(f"max |batch - smoother| / sigma = {rel.max():.2e}")
    assert rel.max() < 1e-8
    assert np.abs(b.cov_x - s.cov_x).max() / np.abs(s.cov_x).max() < 1e-8
    assert np.allclose(b.w_sc_mps2, s.w_sc_mps2, atol=1e-8 * prob.sigma_w[0])


def test_batch_equals_a_dense_weighted_least_squares_solve():
    """A reference that is neither the chain nor the NLP: the states written out as x_k = A^k x0 + sum A^(k-1-j) B w_j,
    every prior and measurement row stacked into one dense whitened system in (x0, w), solved by numpy's lstsq."""
    prob, _ = linear_problem(n=30, seed=5, blocks=("range", "doppler", "accelerometer"))
    b = batch.estimate(prob, BatchSettings(tol=1e-12))
    assert b.converged
    n, nz = prob.n_intervals, 6 + 3 * prob.n_intervals
    A = np.array(prob.step(ca.DM.eye(6), ca.DM.zeros(3, 6), 0, 1.0, 1.0))  # linear: step(I, 0) is A, step(0, I) is B
    B = np.array(prob.step(ca.DM.zeros(6, 3), ca.DM.eye(3), 0, 1.0, 1.0))
    T = [np.hstack([np.eye(6), np.zeros((6, 3 * n))])]  # x_k = T[k] @ z
    for k in range(n):
        nxt = A @ T[-1]
        nxt[:, 6 + 3 * k: 9 + 3 * k] += B
        T.append(nxt)
    rows, rhs = [np.eye(nz)[:6] / prob.sigma0[:, None]], [prob.x0_prior / prob.sigma0]
    rows.append(np.eye(nz)[6:] / np.tile(prob.sigma_w, n)[:, None])
    rhs.append(np.zeros(3 * n))
    for blk in prob.blocks:
        for i, k in enumerate(blk.index):
            if blk.anchor == "node":
                rows.append((blk.menv[i] @ T[k])[None, :] / blk.sigma[i, 0])
            else:
                h_w = np.zeros((3, nz))
                h_w[:, 6 + 3 * k: 9 + 3 * k] = blk.menv[i, 3] * np.eye(3)
                rows.append(h_w / blk.sigma[i][:, None])
            rhs.append(blk.obs[i] / blk.sigma[i])
    H, y = np.vstack(rows), np.concatenate(rhs)
    z_hat = np.linalg.lstsq(H, y, rcond=None)[0]
    P = np.linalg.inv(H.T @ H)
    x_ref = np.array([t @ z_hat for t in T])
    cov_ref = np.array([t @ P @ t.T for t in T])
    sig = np.sqrt(np.einsum("kii->ki", cov_ref))
    assert np.abs(b.x - x_ref).max() / sig.min() < 1e-7
    assert np.abs(b.cov_x - cov_ref).max() / np.abs(cov_ref).max() < 1e-8
    np.testing.assert_allclose(b.w_sc_mps2.ravel(), z_hat[6:], atol=1e-7 * prob.sigma_w[0])


def test_batch_covariance_is_the_kkt_inverse(solved):
    """The chain sweep's node covariances equal the top-left block of the inverse KKT matrix."""
    prob, b, _ = solved
    z, wts, r, g, *_ = batch.build_nlp(prob)
    jr = ca.Function("jr", [z, wts], [ca.jacobian(r, z)])
    jg = ca.Function("jg", [z], [ca.jacobian(g, z)])
    z0 = np.zeros(z.numel())
    J = np.array(jr(z0, np.ones(wts.numel())))
    G = np.array(jg(z0))
    kkt = np.block([[J.T @ J, G.T], [G, np.zeros((G.shape[0], G.shape[0]))]])
    cov_z = np.linalg.inv(kkt)[: z.numel(), : z.numel()]
    n = prob.n_intervals
    s0 = np.diag(prob.sigma0)
    for k in (0, 7, n // 2, n):
        sl = slice(9 * k, 9 * k + 6) if k < n else slice(9 * n, 9 * n + 6)
        ref = s0 @ cov_z[sl, sl] @ s0
        assert np.abs(b.cov_x[k] - ref).max() / np.abs(ref).max() < 1e-8


def test_filter_is_consistent_on_the_linear_problem():
    """NEES of the smoothed state over 40 independent problems is chi-square with 6 x 40 dof; the filter's NIS
    (innovations against the covariance it predicts for them, data only) is chi-square with its row count."""
    total, nis, dof, z2, rows = 0.0, 0.0, 0, 0.0, 0
    for seed in range(40):
        prob, x_true = linear_problem(seed=100 + seed)
        s = kalman.estimate(prob, smoother=True)
        e = s.x[-1] - x_true[-1]
        total += e @ np.linalg.solve(s.cov_x[-1], e)
        nis += np.nansum(s.nis)
        dof += int(s.nis_dof.sum())
        for part in s.innovation_z2.values():
            z2 += part["mean"] * part["rows"]
            rows += part["rows"]
    from scipy import stats

    lo, hi = stats.chi2.ppf([0.005, 0.995], 240)
    assert lo < total < hi
    assert dof == rows > 100
    lo, hi = stats.chi2.ppf([0.005, 0.995], dof)
    assert lo < nis < hi
    assert abs(z2 / rows - 1.0) < 5 * np.sqrt(2.0 / rows)  # each row's innovation has the predicted variance


def test_a_diverged_reference_is_a_failed_estimate_not_an_exception():
    from slinav_opt.studies.runner import check

    prob, _ = linear_problem(n=20)
    prob.x_ref = prob.x_ref.copy()
    prob.x_ref[7, 0] = np.nan
    est = kalman.estimate(prob, smoother=True)
    assert not est.converged and "not finite" in est.message
    status, reason = check(est, SimpleNamespace(postfit_max_rms_sigma=3.0))
    assert status == "failed" and "did not converge" in reason


def test_background_kernel_compile_serves_the_filter(tmp_path):
    """First run after an install: the kernels compile in a background process (kernels.warm, through chain.run()),
    and the filter then loads them from numba's cache instead of compiling: the warm-up's argument types are the
    real ones. In a subprocess with an empty numba cache."""
    import json
    import os
    import subprocess
    import sys
    from pathlib import Path

    here = Path(__file__).resolve().parent
    code = (
        "import sys; sys.path.insert(0, %r)\n"
        "from slinav_opt.estimation import chain, kalman, kernels\n"
        "from test_estimators_linear import linear_problem\n"
        "assert not kernels.kernels_cached()\n"
        "kernels.compile_in_background()\n"
        "assert kernels._WARMER\n"
        "prob, _ = linear_problem(seed=3)\n"
        "kalman.estimate(prob, smoother=True)\n"
        "import json\n"
        "print(json.dumps([kernels.kernels_cached()] + [sum(f.stats.cache_hits.values()) + 100 * sum(f.stats.cache_misses"
        ".values()) for f in (chain._forward, chain._backward)]))\n" % str(here))
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    cached, forward, backward = json.loads(out.stdout.strip().splitlines()[-1])
    assert cached and forward == 1 and backward == 1  # each loaded once from the cache, never compiled here
    import pickle

    for index in (tmp_path / "numba").rglob("chain.*.nbi"):  # one compile per kernel: no literal-argument twin
        with index.open("rb") as fh:
            pickle.load(fh)
            _stamp, overloads = pickle.loads(fh.read())
        assert len(overloads) == 1, (index.name, [sig for sig, _target in overloads])


def test_kernels_left_by_an_older_chain_are_not_taken_for_cached(monkeypatch):
    """After an upgrade numba's index of the chain's kernels names an older chain.py: the first run must then compile
    them in the background, as after an install, not find them 'cached' and compile them on its critical path."""
    from slinav_opt.estimation import chain, kernels

    kernels.warm()  # compiled or loaded here: the index matches chain.py as it is
    assert kernels.kernels_cached()
    monkeypatch.setattr(chain._forward._cache._cache_file, "_source_stamp", (0.0, 0))  # chain.py changed since
    assert not kernels.kernels_cached()

