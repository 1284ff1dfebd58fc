"""The minimum-β NLP of a `sailcycler.Problem` as a pygmo user-defined problem.

>>> import pygmo, sailcycler, sailcycler.pygmo
>>> udp = sailcycler.pygmo.UDP(sailcycler.Problem.from_toml("examples/earth_self_cycler.toml"))
>>> pop = pygmo.population(pygmo.problem(udp))
>>> pop.push_back(udp.start)          # e.g. a Rust solution's decision vector
>>> pop = pygmo.algorithm(pygmo.ipopt()).evolve(pop)

Fitness = [f, equality constraints, inequality constraints] in pygmo's convention: the rows
with g_l = g_u become g − g_l = 0; every finite bound of the other rows one inequality
(g − g_u ≤ 0, g_l − g ≤ 0). `gradient` and `gradient_sparsity` are the analytic sparse
derivatives (pygmo's IPOPT then approximates the Hessian by L-BFGS).
"""
from __future__ import annotations

from typing import List, Optional, Sequence, Tuple

import numpy as np

from . import Problem

_BIG = 1e19


class UDP:
    """pygmo user-defined problem of the minimum-β NLP."""

    def __init__(self, problem: Problem, start: Optional[Sequence[float]] = None) -> None:
        self._problem = problem
        self._nlp = problem.nlp()
        nlp = self._nlp
        gl, gu = nlp.g_lower, nlp.g_upper
        eq = np.flatnonzero(gl == gu)
        upper = np.flatnonzero((gl != gu) & (gu < _BIG))
        lower = np.flatnonzero((gl != gu) & (gl > -_BIG))
        self._eq, self._upper, self._lower = eq, upper, lower
        grad = nlp.gradient()
        self._obj_cols = np.flatnonzero(grad != 0.0)
        self._obj_vals = grad[self._obj_cols]
        # fitness row of every Jacobian entry: constraint r appears once as an equality or
        # up to twice as an inequality (sign −1 for the lower bound)
        rows, cols = nlp.jacobian_rows, nlp.jacobian_cols
        fit_row = {}
        for k, r in enumerate(eq):
            fit_row[r] = [(1 + k, 1.0)]
        base = 1 + len(eq)
        for k, r in enumerate(upper):
            fit_row.setdefault(r, []).append((base + k, 1.0))
        base += len(upper)
        for k, r in enumerate(lower):
            fit_row.setdefault(r, []).append((base + k, -1.0))
        entries = [(0, int(c), -1, 1.0) for c in self._obj_cols]
        for e, (r, c) in enumerate(zip(rows, cols)):
            for fr, sign in fit_row.get(int(r), []):
                entries.append((fr, int(c), e, sign))
        entries.sort(key=lambda t: (t[0], t[1]))
        self._sparsity = [(fr, c) for fr, c, _, _ in entries]
        self._src = np.array([e for _, _, e, _ in entries], dtype=np.int64)
        self._sign = np.array([s for _, _, _, s in entries])
        self.start = None if start is None else np.asarray(start, dtype=float)

    def __getstate__(self) -> dict:
        # pygmo copies its problem: rebuild from the problem's TOML text
        return {"problem": self._problem, "start": self.start}

    def __setstate__(self, state: dict) -> None:
        self.__init__(state["problem"], state["start"])

    def get_bounds(self) -> Tuple[List[float], List[float]]:
        return list(self._nlp.x_lower), list(self._nlp.x_upper)

    def get_nec(self) -> int:
        return len(self._eq)

    def get_nic(self) -> int:
        return len(self._upper) + len(self._lower)

    def get_name(self) -> str:
        return "sailcycler minimum-β NLP"

    def fitness(self, x: Sequence[float]) -> List[float]:
        g = self._nlp.constraints(x)
        gl, gu = self._nlp.g_lower, self._nlp.g_upper
        return [self._nlp.objective(x),
                *(g[self._eq] - gl[self._eq]),
                *(g[self._upper] - gu[self._upper]),
                *(gl[self._lower] - g[self._lower])]

    def gradient(self, x: Sequence[float]) -> List[float]:
        jac = self._nlp.jacobian(x)
        vals = np.where(self._src >= 0, jac[np.maximum(self._src, 0)], 0.0) * self._sign
        obj = dict(zip(self._obj_cols.tolist(), self._obj_vals.tolist()))
        out = vals.tolist()
        for k, ((fr, c), s) in enumerate(zip(self._sparsity, self._src)):
            if fr == 0 and s < 0:
                out[k] = obj[c]
        return out

    def gradient_sparsity(self) -> List[Tuple[int, int]]:
        return list(self._sparsity)
