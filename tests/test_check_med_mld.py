"""The hybrid-MPC cross-check (tools.checks.med_mld) reports a solver's failure as that solver's
and goes on, and classifies every disagreement: the classification's branches, each with a
solver whose answer is known."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from baselines.med.mld_enum import MldSolution, solve_enumeration
from baselines.med.mld_model import MldProblem, simulate_mld
from baselines.med.mld_mpc import build_problem
from exo_env.med.params import cgb_array, load_cgb
from tools.checks.med_mld import TOE_OFF, c_crossings, compare, in_margin, main

P = cgb_array(load_cgb("kreuk2021_table2"))


def _case(N: int = 12, logic: str = "thesis"):
    prob, model = build_problem(TOE_OFF.copy(), P, 0.01, N, 0.7, 0.0, logic, False)
    return prob, model, solve_enumeration(prob)


def _solution(prob, u: np.ndarray, proven: bool = True) -> MldSolution:
    cost, switch = simulate_mld(prob, u)
    return MldSolution(np.asarray(u, float), cost, switch, None, 0, proven=proven)


def test_a_solver_that_raises_is_its_failure_and_the_check_goes_on():
    prob, model, e = _case()

    def broken(*args, **kwargs):
        raise RuntimeError("SCIP: MLD MIQP not solved to optimality (status infeasible)")

    outcome, text = compare(prob, model, e, broken, 1.0)
    assert outcome == "failed" and "status infeasible" in text


def test_the_disagreements_are_classified():
    prob, model, e = _case()
    worse = np.zeros(prob.N)  # no torque: the optimum is near full torque here
    assert _solution(prob, worse).cost > e.cost * 1.001

    def fixed(answer):
        def solver(p, *model, time_limit_s=None, fix_u=None):
            return _solution(p, e.u if fix_u is not None else answer(p))

        return solver

    assert compare(prob, model, e, fixed(lambda p: e.u), 1.0)[0] == "agree"
    # worse, and the enumeration's inputs are feasible in the solver's model: the solver missed
    assert compare(prob, model, e, fixed(lambda p: worse), 1.0)[0] == "suboptimal"

    def unproven(p, *model, time_limit_s=None, fix_u=None):
        return dataclasses.replace(_solution(p, worse), proven=False)

    assert compare(prob, model, e, unproven, 1.0)[0] == "unproven"

    def cheaper(p, *model, time_limit_s=None, fix_u=None):  # a lower cost than the optimum: impossible
        return dataclasses.replace(e, cost=0.5 * e.cost)

    assert compare(prob, model, e, cheaper, 1.0)[0] == "unexplained"


def _hand_made(theta1: list[float], theta2: list[float], logic: str = "thesis") -> MldProblem:
    """A problem whose prediction is given by hand: x(k) = F[k] (G = 0), k = 0..N."""
    F = np.zeros((len(theta1), 4))
    F[:, 0], F[:, 1] = theta1, theta2
    return MldProblem(F, np.zeros((len(theta1), 4, len(theta1) - 1)), 0.0, logic=logic)


def test_the_margin_and_the_crossings_are_read_from_the_prediction():
    eps = 1e-6
    up_down = _hand_made([-0.1, 0.2, -0.1, 0.2, 0.3], [0.0] * 5)  # θ1 rises through c = 1 mrad twice
    none = MldSolution(np.zeros(4), 0.0, None, None, 0)
    assert c_crossings(up_down, none) == 2
    assert c_crossings(up_down, dataclasses.replace(none, switch=1)) == 1  # frozen after the output step 2
    # s = θ1 + θ2 at step 2 strictly inside (−ε, 0): excluded by the MLD's rows, up to the switch only
    margin = _hand_made([0.1, 0.1, 0.1, 0.1, 0.1], [-0.2, -0.2, -0.1 - 0.5 * eps, -0.2, 0.0])
    assert in_margin(margin, none) and in_margin(margin, dataclasses.replace(none, switch=2))
    assert not in_margin(margin, dataclasses.replace(none, switch=1))
    outside = _hand_made([0.1] * 5, [-0.2, -0.2, -0.1 - 2 * eps, -0.2, 0.0])  # s = −2ε: a legal "no strike"
    assert not in_margin(outside, none)
    # thesis logic: θ1 − c inside (−ε, 0) too; the crossing logic has no c
    late = _hand_made([0.0, 1e-3 - 0.5 * eps, 0.1, 0.1, 0.1], [-0.3] * 5)
    assert in_margin(late, none) and not in_margin(dataclasses.replace(late, logic="crossing"), none)


def test_the_command_runs_and_reports(capsys):
    pytest.importorskip("highspy", reason="needs the 'highs' extra (pip install .[highs])")
    args = ["--cases", "3", "--seed", "3", "--horizons", "8", "--crossing-horizons", "8", "--solvers", "highs"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "highs: 3 of 3 agree" in out and "unexplained 0" in out
