"""The Python package: derivatives against finite differences, the pygmo route against the
Rust solve, bad input as exceptions."""
import math
import pathlib

import numpy as np
import pytest

import sailcycler

ROOT = pathlib.Path(__file__).resolve().parents[2]
SELF_CYCLER = """
system = "simple"
sequence = ["Earth", "Earth", "Earth", "Earth"]
n_seg = 4
cut = 0.5
t_max = { orbital_periods = 1 }
[vinf.Earth]
lower_km_s = 1.0
[guess]
seed = 1
trials = 2
"""


def make_leg(w, n=4):
    x0, x1, times = w[:6], w[6:12], w[12:13 + n]
    controls = w[13 + n:13 + 3 * n].reshape(n, 2)
    return sailcycler.Leg(x0, x1, times, controls, w[13 + 3 * n])


def leg_inputs():
    t1 = math.pi / 2
    return np.concatenate([[1.0, 0.0, 0.0, 0.0, 1.0, 0.0], [0.0, 1.02, 0.01, -0.99, 0.0, 0.01],
                           np.linspace(0.0, t1, 5), [0.3, 0.2, 0.5, 1.4, 0.2, -0.7, 0.6, 0.9], [0.03]])


def test_leg_jacobian_matches_finite_differences():
    w = leg_inputs()
    leg = make_leg(w)
    assert leg.n_inputs == len(w)
    jac = leg.jacobian()
    assert jac.shape == (6, len(w))
    h = 1e-6
    fd = np.zeros_like(jac)
    for i in range(len(w)):
        e = np.zeros_like(w)
        e[i] = h
        fd[:, i] = (make_leg(w + e).mismatch() - make_leg(w - e).mismatch()) / (2 * h)
    err = np.abs(jac - fd).max() / max(1.0, np.abs(jac).max())
    assert err < 1e-6, err


def test_leg_hessian_matches_finite_differences_of_the_jacobian():
    w = leg_inputs()
    lam = np.array([0.3, -0.2, 0.5, 1.0, -0.4, 0.1])
    hess = make_leg(w).hessian_lagrangian(lam)
    assert hess.shape == (len(w), len(w))
    assert np.allclose(hess, hess.T, atol=1e-9)
    h = 1e-5
    fd = np.zeros_like(hess)
    for i in range(len(w)):
        e = np.zeros_like(w)
        e[i] = h
        fd[:, i] = (lam @ make_leg(w + e).jacobian() - lam @ make_leg(w - e).jacobian()) / (2 * h)
    err = np.abs(hess - fd).max() / max(1.0, np.abs(hess).max())
    assert err < 1e-5, err


def test_nlp_jacobian_matches_finite_differences():
    p = sailcycler.Problem.from_toml(SELF_CYCLER)
    nlp = p.nlp()
    rng = np.random.default_rng(1)
    # a point off the optimum: the solution with every variable moved a little
    x = p.solve(trials=1, seed=1).x
    x = np.clip(x * (1 + 1e-3 * rng.normal(size=nlp.n)), nlp.x_lower, nlp.x_upper)
    jac = nlp.jacobian_dense(x)
    assert jac.shape == (nlp.m, nlp.n)
    h = 1e-6
    for i in rng.choice(nlp.n, 12, replace=False):
        e = np.zeros(nlp.n)
        e[i] = h
        fd = (nlp.constraints(x + e) - nlp.constraints(x - e)) / (2 * h)
        assert np.abs(jac[:, i] - fd).max() < 1e-6 * max(1.0, np.abs(fd).max()), i
    rows, cols = nlp.hessian_structure()
    vals = nlp.hessian_lagrangian(x, rng.normal(size=nlp.m))
    assert len(rows) == len(cols) == len(vals) and np.all(rows >= cols)


def test_solve_returns_arrays_and_the_report():
    s = sailcycler.Problem.from_toml(SELF_CYCLER).solve(trials=2, seed=1)
    assert 0.0 < s.beta < 0.2
    assert s.validation["feasible"] and s.validation["max_violation"] < 1e-8
    assert isinstance(s.x, np.ndarray) and s.x.ndim == 1
    assert s.report["beta"] == pytest.approx(s.beta)
    assert len(s.trials) == 2 and '"area_to_mass_m2_kg"' in s.to_json()


def test_pygmo_ipopt_reaches_the_rust_beta():
    pygmo = pytest.importorskip("pygmo")
    import sailcycler.pygmo as sp

    problem = sailcycler.Problem.from_toml(SELF_CYCLER)
    rust = problem.solve(trials=2, seed=1)
    udp = sp.UDP(problem)
    prob = pygmo.problem(udp)
    assert prob.get_nec() + prob.get_nic() > 0
    pop = pygmo.population(prob)
    pop.push_back(rust.x)
    algo = pygmo.ipopt()
    algo.set_numeric_option("tol", 1e-10)
    algo.set_numeric_option("constr_viol_tol", 1e-10)
    pop = pygmo.algorithm(algo).evolve(pop)
    x = pop.champion_x
    nlp = problem.nlp()
    g = nlp.constraints(x)
    viol = max(np.maximum(nlp.g_lower - g, 0).max(), np.maximum(g - nlp.g_upper, 0).max())
    assert viol < 1e-8, viol
    assert abs(nlp.objective(x) - rust.beta) < 1e-6, (nlp.objective(x), rust.beta)


def test_bad_input_raises_with_the_library_message():
    with pytest.raises(ValueError, match="system"):
        sailcycler.Problem.from_toml('system = "nowhere"\nsequence = ["Earth", "Earth"]\nn_seg = 4\n')
    with pytest.raises(ValueError, match="x0"):
        sailcycler.Leg([1.0, 0.0], [0.0] * 6, [0.0, 1.0], [(0.1, 0.1)], 0.01)
    with pytest.raises(ValueError, match="beta"):
        sailcycler.Leg([1.0, 0, 0, 0, 1, 0], [0.0, 1, 0, -1, 0, 0], [0.0, 1.0], [(0.1, 0.1)], float("nan"))
    nlp = sailcycler.Problem.from_toml(SELF_CYCLER).nlp()
    with pytest.raises(ValueError, match="allowed exactly"):
        nlp.constraints([0.0, 1.0])
