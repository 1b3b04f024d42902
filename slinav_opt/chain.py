"""Linear-Gaussian algebra on the OD chain: forward Kalman filter and RTS smoother.

The chain state at node k is s_k = [dx_k (6), dw_k (3), dp (n_est)]:
deviations of the node state, of the interval's stochastic acceleration and
of the estimated parameters from a linearization point. The transition is
dx_{k+1} = A dx + B dw + C dp + defect, w_{k+1} fresh from N(0, Q), p
constant; measurements at node k see dx_k, dw_k and dp. The CKF is this
filter about the a priori reference; the batch estimator runs it about its
own solution to obtain covariances (the smoother's covariance equals the
Gauss-Newton inverse of the batch problem restricted to each node).

Considered parameters enter through sensitivities: the smoothed mean is
linear in the data, so rerunning the stored gains on each consider
parameter's partials gives d(estimate)/d(p_consider).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np


@dataclass
class ChainResult:
    mean: np.ndarray  # (N+1, n) smoothed (or filtered) deviations
    cov: np.ndarray  # (N+1, n, n)
    filt_mean: np.ndarray
    filt_cov: np.ndarray
    prefit: list  # per node: normalized prefit residuals of the rows processed
    nis: np.ndarray  # (N+1,) normalized innovation squared per node (nan without rows)
    rows_used: int
    rows_edited: int
    consider_sens: np.ndarray | None = None  # (n_con, N+1, n) smoothed d(mean)/d(p_consider)
    smoother_s: float = 0.0


def _rows(lin, est_idx, n):
    """All active measurement rows sorted by node: node, H (R, n), residual, sigma, and the
    partials w.r.t. all five parameters (R, 5), which consider analysis needs in the same order."""
    nodes, hs, ys, sig, hp_all = [], [], [], [], []
    for index, resid, Hx, Hw, Hp, sigma, active in lin.rows:
        for c in range(resid.shape[1]):
            H = np.zeros((int(active.sum()), n))
            H[:, :6] = Hx[active, c, :]
            H[:, 6:9] = Hw[active, c, :]
            if est_idx:
                H[:, 9:] = Hp[active, c][:, est_idx]
            nodes.append(index[active])
            hs.append(H)
            ys.append(resid[active, c])
            sig.append(sigma[active, c])
            hp_all.append(Hp[active, c, :])
    if not nodes:
        return np.zeros(0, int), np.zeros((0, n)), np.zeros(0), np.zeros(0), np.zeros((0, 5))
    nodes = np.concatenate(nodes)
    order = np.argsort(nodes, kind="stable")
    return (nodes[order], np.vstack(hs)[order], np.concatenate(ys)[order], np.concatenate(sig)[order],
            np.vstack(hp_all)[order])


def run(lin, prob, smooth: bool = True, edit_sigma: float | None = None, consider=None) -> ChainResult:
    est = list(prob.estimated)
    ne = len(est)
    n = 9 + ne
    N = len(lin.x) - 1
    q = prob.sigma_w**2
    node, H, y, sig, hp_all = _rows(lin, est, n)
    bounds = np.searchsorted(node, np.arange(N + 2))

    m0 = np.zeros(n)
    m0[:6] = prob.x0_prior - lin.x[0]
    m0[6:9] = -lin.w[0] if N > 0 else 0.0
    if ne:
        m0[9:] = -lin.p[est]
    P0 = np.zeros((n, n))
    P0[:6, :6] = np.diag(prob.sigma0**2)
    P0[6:9, 6:9] = np.diag(q)
    if ne:
        P0[9:, 9:] = np.diag(prob.param_sigma[est] ** 2)

    mf = np.empty((N + 1, n)); Pf = np.empty((N + 1, n, n))
    mp = np.empty((N + 1, n)); Pp = np.empty((N + 1, n, n))
    gains = [None] * (N + 1)
    nis = np.full(N + 1, np.nan)
    prefit = [None] * (N + 1)
    m, P = m0, P0
    used = edited = 0
    eye = np.eye(n)
    for k in range(N + 1):
        mp[k], Pp[k] = m, P
        lo, hi = bounds[k], bounds[k + 1]
        if hi > lo:
            Hk, yk, Rk = H[lo:hi], y[lo:hi], sig[lo:hi] ** 2
            nu = yk - Hk @ m
            S = Hk @ P @ Hk.T + np.diag(Rk)
            z = nu / np.sqrt(np.diag(S))
            keep = np.ones(hi - lo, dtype=bool) if edit_sigma is None else np.abs(z) <= edit_sigma
            edited += int((~keep).sum())
            if keep.any():
                Hk, nu, Rk, S = Hk[keep], nu[keep], Rk[keep], S[np.ix_(keep, keep)]
                K = np.linalg.solve(S, Hk @ P).T
                m = m + K @ nu
                IKH = eye - K @ Hk
                P = IKH @ P @ IKH.T + (K * Rk) @ K.T
                P = 0.5 * (P + P.T)
                nis[k] = float(nu @ np.linalg.solve(S, nu))
                gains[k] = (K, Hk, lo + np.flatnonzero(keep))
                used += int(keep.sum())
            prefit[k] = (lo, z)
        mf[k], Pf[k] = m, P
        if k == N:
            break
        F = _transition(lin, k, est, n)
        m = F @ m
        m[:6] += lin.defect[k]
        m[6:9] = -lin.w[k + 1] if k + 1 < N else 0.0
        P = F @ P @ F.T
        P[6:9, 6:9] += np.diag(q)
    if not smooth:
        res = ChainResult(mf, Pf, mf, Pf, prefit, nis, used, edited)
        return _with_consider(res, lin, consider, gains, None, est, n, hp_all) if consider else res
    t_smooth = time.perf_counter()
    ms, Ps = mf.copy(), Pf.copy()
    G = [None] * N
    for k in range(N - 1, -1, -1):
        F = _transition(lin, k, est, n)
        Gk = np.linalg.solve(Pp[k + 1], F @ Pf[k]).T
        G[k] = Gk
        ms[k] = mf[k] + Gk @ (ms[k + 1] - mp[k + 1])
        Ps[k] = Pf[k] + Gk @ (Ps[k + 1] - Pp[k + 1]) @ Gk.T
        Ps[k] = 0.5 * (Ps[k] + Ps[k].T)
    res = ChainResult(ms, Ps, mf, Pf, prefit, nis, used, edited, smoother_s=time.perf_counter() - t_smooth)
    return _with_consider(res, lin, consider, gains, G, est, n, hp_all) if consider else res


def _transition(lin, k, est, n):
    F = np.zeros((n, n))
    F[:6, :6] = lin.A[k]
    F[:6, 6:9] = lin.B[k]
    if est:
        F[:6, 9:] = lin.C[k][:, est]
        F[9:, 9:] = np.eye(len(est))
    return F


def _with_consider(res, lin, consider, gains, G, est, n, hp_all):
    """Sensitivity of the estimate to each considered parameter, through the stored gains."""
    N = len(lin.x) - 1
    sens = []
    for j in consider:
        hp = hp_all[:, j]  # partials of every measurement row w.r.t. p_j, in the chain's row order
        mf = np.empty((N + 1, n)); mp = np.empty((N + 1, n))
        m = np.zeros(n)
        for k in range(N + 1):
            mp[k] = m
            if gains[k] is not None:
                K, Hk, rows = gains[k]
                m = m + K @ (-hp[rows] - Hk @ m)
            mf[k] = m
            if k < N:
                F = _transition(lin, k, est, n)
                m = F @ m
                m[:6] += lin.C[k][:, j]
                m[6:9] = 0.0
        if G is None:
            sens.append(mf)
            continue
        ms = mf.copy()
        for k in range(N - 1, -1, -1):
            ms[k] = mf[k] + G[k] @ (ms[k + 1] - mp[k + 1])
        sens.append(ms)
    res.consider_sens = np.array(sens)
    return res


def consider_covariance(res: ChainResult, prob) -> np.ndarray:
    """Smoothed covariance including the considered parameters' uncertainty."""
    cov = res.cov.copy()
    if res.consider_sens is None:
        return cov
    for s, j in zip(res.consider_sens, prob.considered):
        cov += prob.param_sigma[j] ** 2 * np.einsum("ki,kj->kij", s, s)
    return cov
