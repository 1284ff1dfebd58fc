"""sailcycler: the weakest solar sail (minimum lightness number β) that makes a cycler exist.

>>> import sailcycler
>>> p = sailcycler.Problem.from_toml("examples/earth_self_cycler.toml")
>>> s = p.solve(trials=2)
>>> round(s.beta, 6), s.converged
(0.043574, True)

`Problem.from_toml` takes a path or a TOML text (the schema of the Rust crate's
`sailcycler::config`); `Problem.solve` runs the seeded multi-start and returns a `Solution`
(β, the decision vector as a numpy array, every trial, the independent validation and the
whole report of `solution.json` as a dict). `Problem.nlp()` exposes the NLP — bounds,
objective, constraints, sparse Jacobian, the Hessian of the Lagrangian — as numpy arrays;
`sailcycler.Leg` one ZOH_α leg with its mismatch, Jacobian and Hessian; `sailcycler.pygmo.UDP`
hands the NLP to pygmo. All quantities of the NLP and the leg are non-dimensional (1 AU,
μ_star = 1, TU = sqrt(AU³/μ_star)); the report names its units. Errors raise `ValueError`
with the library's message (the field, the value and the allowed range).
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _sailcycler

__all__ = ["Problem", "Solution", "Nlp", "Leg", "__version__"]
__version__ = _sailcycler.__version__


@dataclass
class Solution:
    """The outcome of `Problem.solve`."""

    beta: float
    """The minimised value: β, or with separate sails their objective."""
    converged: bool
    """Whether the reported trial passed the minimum-β stop test."""
    stop: str
    """Why the reported trial stopped (`converged`, `round_cap`, `solver_failure`, …)."""
    x: np.ndarray
    """The decision vector (non-dimensional)."""
    validation: Dict[str, Any]
    """The independent re-validation: `max_violation`, `feasible`, per-leg misses."""
    trials: List[Dict[str, Any]]
    """Every trial: status, stop, β, iterations, rounds, wall time, violation."""
    best: int
    """Index of the reported trial."""
    report: Dict[str, Any] = field(repr=False)
    """The whole `solution.json`: encounters, legs, segments in named units, the config."""

    def to_json(self) -> str:
        """`solution.json` as text."""
        return json.dumps(self.report, indent=2)


class Nlp:
    """The minimum-β NLP of a problem: min f(x) s.t. g_l ≤ g(x) ≤ g_u, x_l ≤ x ≤ x_u."""

    def __init__(self, core: "_sailcycler.Problem") -> None:
        self._core = core
        self.n: int = core.n
        self.m: int = core.m
        lo, hi = core.x_bounds()
        self.x_lower, self.x_upper = np.array(lo), np.array(hi)
        lo, hi = core.g_bounds()
        self.g_lower, self.g_upper = np.array(lo), np.array(hi)
        rows, cols = core.jacobian_structure()
        self.jacobian_rows, self.jacobian_cols = np.array(rows, dtype=np.int64), np.array(cols, dtype=np.int64)

    def objective(self, x: Sequence[float]) -> float:
        """f(x): β (linear in x)."""
        return self._core.objective(_vec(x))

    def gradient(self, x: Optional[Sequence[float]] = None) -> np.ndarray:
        """∇f (constant: the objective is linear)."""
        return np.array(self._core.gradient())

    def constraints(self, x: Sequence[float]) -> np.ndarray:
        """g(x)."""
        return np.array(self._core.constraints(_vec(x)))

    def jacobian(self, x: Sequence[float]) -> np.ndarray:
        """The values of ∂g/∂x at the structure (`jacobian_rows`, `jacobian_cols`)."""
        return np.array(self._core.jacobian(_vec(x)))

    def jacobian_dense(self, x: Sequence[float]) -> np.ndarray:
        """∂g/∂x as a dense m × n array."""
        out = np.zeros((self.m, self.n))
        np.add.at(out, (self.jacobian_rows, self.jacobian_cols), self.jacobian(x))
        return out

    def hessian_structure(self) -> Tuple[np.ndarray, np.ndarray]:
        """(rows, cols) of the lower triangle of the Hessian of the Lagrangian."""
        r, c = self._core.hessian_structure()
        return np.array(r, dtype=np.int64), np.array(c, dtype=np.int64)

    def hessian_lagrangian(self, x: Sequence[float], weights: Sequence[float]) -> np.ndarray:
        """The values of Σ_r λ_r ∇²g_r(x) at `hessian_structure()` (exact)."""
        return np.array(self._core.hessian_lagrangian(_vec(x), _vec(weights)))


class Problem:
    """A minimum-β cycler problem."""

    def __init__(self, toml_text: str) -> None:
        self.toml_text = toml_text
        """The problem's TOML text (pickling and copies rebuild the problem from it)."""
        self._core = _sailcycler.Problem.from_toml_text(toml_text)

    @classmethod
    def from_toml(cls, path_or_text: str) -> "Problem":
        """The problem of a TOML file (a path that exists) or of a TOML text."""
        if "\n" not in path_or_text and os.path.exists(path_or_text):
            with open(path_or_text, encoding="utf-8") as f:
                path_or_text = f.read()
        return cls(path_or_text)

    def __getstate__(self) -> Dict[str, Any]:
        return {"toml_text": self.toml_text}

    def __setstate__(self, state: Dict[str, Any]) -> None:
        self.__init__(state["toml_text"])

    def solve(self, trials: Optional[int] = None, seed: Optional[int] = None,
              warm_start: Optional[str] = None) -> Solution:
        """Solve by the seeded multi-start (trials as threads of this process).

        `warm_start`: `"default"`, `"ballistic"`, `"mit"` or the path of a solution.json.
        Raises ValueError when no trial is validated feasible, naming every trial's status.
        """
        out = json.loads(self._core.solve_json(trials, seed, warm_start))
        report, best = out["report"], out["best"]
        t = out["trials"][best]
        return Solution(beta=t["beta"], converged=t["converged"], stop=t["stop"],
                        x=np.array(report["decision_vector"]), validation=report["validation"],
                        trials=out["trials"], best=best, report=report)

    def nlp(self) -> Nlp:
        """The NLP with its derivatives as numpy arrays."""
        return Nlp(self._core)


class Leg:
    """One ZOH_α solar-sail leg, non-dimensional (1 AU, μ = 1).

    Inputs w = (x0 (6), x1 (6), t_0 … t_n, (cone_i, clock_i) for each segment, β): boundary
    states (position, velocity), grid times, per-segment steering angles [rad], the lightness
    number. The first `round(cut · n)` segments are propagated forward from x0, the others
    backward from x1; `mismatch()` is x_bck − x_fwd at the match point.
    """

    def __init__(self, x0: Sequence[float], x1: Sequence[float], times: Sequence[float],
                 controls: Sequence[Sequence[float]], beta: float, cut: float = 0.5,
                 tol: float = 1e-12) -> None:
        ctrl = [(float(a), float(c)) for a, c in np.asarray(controls, dtype=float).reshape(-1, 2)]
        self._core = _sailcycler.Leg(_vec(x0), _vec(x1), _vec(times), ctrl, float(beta), cut, tol)
        self.n_inputs: int = self._core.n_inputs

    def mismatch(self) -> np.ndarray:
        """mc = x_bck − x_fwd (6,)."""
        return np.array(self._core.mismatch())

    def jacobian(self) -> np.ndarray:
        """∂mc/∂w (6, n_inputs), analytic."""
        return np.array(self._core.jacobian())

    def hessian_lagrangian(self, weights: Sequence[float]) -> np.ndarray:
        """∇²_w (λᵀ mc) (n_inputs, n_inputs) for the 6 weights λ, exact."""
        return np.array(self._core.hessian_lagrangian(_vec(weights)))


def _vec(x: Sequence[float]) -> List[float]:
    return [float(v) for v in np.asarray(x, dtype=float).ravel()]
