"""Where fonts are in the latent space: a Gaussian mixture fitted to the training fonts' codes,
for random fonts drawn where fonts are rather than anywhere in N(0, I).

The aggregate-posterior term fills the prior on average (0.95 of its variance per
dimension), but not evenly: some directions of N(0, I) decode to noise or to near-empty ink
(seeds 1 and 4 of ``docs/random_fonts_t0.8.png``). ``LatentDensity.fit`` fits scikit-learn's
``GaussianMixture`` (full covariances, a small ridge) to the style map's codes (z = μ of every
training font); ``sample(seed, temperature)`` picks a component by its weight and draws
z = mean + T · L ε with L the Cholesky factor of its covariance — T keeps its meaning, the
spread around the density (T = 1: the fitted density itself; T → 0: the components' centres,
which are averages of many fonts and never one font's code).

Stored as plain arrays (no pickles) inside the style map file (``density_weights``,
``density_means``, ``density_chol``) so that it ships with the map it was fitted to.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from sklearn.mixture import GaussianMixture

COMPONENTS = 16
RIDGE = 1e-3  # added to each covariance's diagonal: 128 dimensions, ~200 fonts a component


@dataclass
class LatentDensity:
    weights: np.ndarray  # (K,)
    means: np.ndarray  # (K, D)
    chol: np.ndarray  # (K, D, D) lower-triangular: covariance = L Lᵀ

    @classmethod
    def fit(cls, codes: np.ndarray, components: int = COMPONENTS, seed: int = 0) -> "LatentDensity":
        codes = np.asarray(codes, np.float64)
        k = max(1, min(components, len(codes) // 8))
        gm = GaussianMixture(k, covariance_type="full", reg_covar=RIDGE, random_state=seed, max_iter=200)
        gm.fit(codes)
        chol = np.linalg.cholesky(gm.covariances_)
        return cls(gm.weights_.astype(np.float32), gm.means_.astype(np.float32), chol.astype(np.float32))

    def sample(self, seed: int, temperature: float, n: int | None = None) -> np.ndarray:
        """(D,) float32, or (n, D) with ``n``; the same seed and temperature give the same codes."""
        rng = np.random.default_rng(seed)
        m = 1 if n is None else n
        comp = rng.choice(len(self.weights), size=m, p=self.weights / self.weights.sum())
        eps = rng.standard_normal((m, self.means.shape[1])).astype(np.float32)
        z = self.means[comp] + temperature * np.einsum("nij,nj->ni", self.chol[comp], eps)
        z = z.astype(np.float32)
        return z[0] if n is None else z

    def log_density(self, z: np.ndarray) -> np.ndarray:
        """log p(z) under the mixture, for (n, D) codes."""
        z = np.atleast_2d(np.asarray(z, np.float64))
        out = []
        for w, mu, L in zip(self.weights, self.means.astype(np.float64), self.chol.astype(np.float64)):
            y = np.linalg.solve(L, (z - mu).T)  # L y = z − μ
            maha = (y ** 2).sum(0)
            logdet = 2 * np.log(np.diag(L)).sum()
            out.append(np.log(w) - 0.5 * (maha + logdet + len(mu) * np.log(2 * np.pi)))
        stacked = np.stack(out)
        top = stacked.max(0)
        return top + np.log(np.exp(stacked - top).sum(0))

    def arrays(self) -> dict:
        return {"density_weights": self.weights, "density_means": self.means.astype(np.float32),
                "density_chol": self.chol.astype(np.float32)}

    @classmethod
    def from_arrays(cls, f) -> "LatentDensity | None":
        if "density_weights" not in f:
            return None
        return cls(np.asarray(f["density_weights"], np.float32), np.asarray(f["density_means"], np.float32),
                   np.asarray(f["density_chol"], np.float32))
