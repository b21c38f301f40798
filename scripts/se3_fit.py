"""The rigid fit `livgo eval` uses (Umeyama without scale), for the analysis scripts."""
import numpy as np


def se3_fit(estimate, truth):
    """R, t minimising |R estimate + t - truth| over matched rows (N x 3 each)."""
    mu_e, mu_t = estimate.mean(0), truth.mean(0)
    u, _, vt = np.linalg.svd((estimate - mu_e).T @ (truth - mu_t))
    d = np.eye(3)
    if np.linalg.det(vt.T @ u.T) < 0:
        d[2, 2] = -1
    rotation = vt.T @ d @ u.T
    return rotation, mu_t - rotation @ mu_e
