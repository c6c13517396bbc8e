"""Sink tracking with a topology-preserving map and a robust extended Kalman filter (thesis ch. 3).

What "objective" and "exact" mean here. A method is a filter; its solution is the estimated
trajectory (and the predictions), and the objective is the mean distance between the estimates
and the true sink positions in metres (minimised), recomputed by the evaluator from a truth it
regenerates. No filter is optimal for a realised run -- any estimator can be lucky -- so no
method carries a positive proven bound; the filters are heuristics. Because every problem must
answer ``--method exact``, the method named ``exact`` runs the corrected robust EKF and reports
the only bound valid for every estimator, 0 (status feasible, gap 1). It is not the default and
takes no part in ``compare``; the default is ``rekf``. What *is* exact in this problem lives in
the tests: the corrected Riccati equation's steady state equals scipy's algebraic Riccati
solution, the filter with epsilon = 0 equals the Kalman filter, the TPM of a grid has a closed
form. There is no declarative optimisation model, hence ``absent["model"]``.
"""

from __future__ import annotations

from mobopt.core.options import Option, Options
from mobopt.core.problem import Action, Generator, Method, Problem
from mobopt.instances import tracking as data
from mobopt.plotting.tracking import plot_tracking
from mobopt.solvers import tracking as solvers

__all__ = ["PROBLEM"]


def _opt_domain() -> Option:
    return Option(
        "domain", str, None, "physical | tpm (default: the instance's domain)", choices=data.DOMAINS
    )


def _opt_integrator() -> Option:
    return Option(
        "integrator",
        str,
        None,
        "discrete (information form) | continuous (solve_ivp); default: the instance's",
        choices=data.INTEGRATORS,
    )


def _opt_epsilon() -> Option:
    return Option(
        "epsilon", float, None, "uncertainty gain, K = epsilon I (default: the instance's)", min=0.0
    )


def _opt_horizon() -> Option:
    return Option(
        "horizon", int, None, "prediction horizon in samples (default: the instance's)", min=1
    )


def _opt_motion_seed() -> Option:
    return Option(
        "motion_seed", int, None, "seed of the random motion (default: the instance's)", min=0
    )


GENERATOR_OPTIONS = Options(
    Option("layout", str, "grid", "node layout", choices=("grid", "random")),
    Option("rows", int, 25, "grid rows", min=2),
    Option("cols", int, 22, "grid columns", min=2),
    Option("count", int, 550, "nodes of a random layout", min=3),
    Option("width", float, 30.0, "field width (m)", min=0.0, min_exclusive=True),
    Option("height", float, 30.0, "field height (m)", min=0.0, min_exclusive=True),
    Option(
        "radio_range",
        float,
        1.5,
        "radio range of the hop-count graph (m)",
        min=0.0,
        min_exclusive=True,
    ),
    Option("anchors", int, 5, "anchors chosen by the extreme-node rule", min=3),
    Option("d0", float, 1.5, "sensing range d0 (m)", min=0.0, min_exclusive=True),
    Option("a", float, 0.75, "break point a of C(d) (m), 0 < a < d0", min=0.0, min_exclusive=True),
    Option("motion", str, "random", "motion model", choices=data.MOTIONS),
    Option("duration", float, 100.0, "duration of the motion (s)", min=0.0, min_exclusive=True),
    Option("epsilon", float, 0.1, "uncertainty gain epsilon", min=0.0),
    Option("domain", str, "physical", "tracking domain", choices=data.DOMAINS),
    Option("horizon", int, 1, "prediction horizon (samples)", min=1),
    Option("name", str, None, "instance name"),
)

PROBLEM = Problem(
    id="tracking",
    sense="min",
    description="sink tracking with a topology-preserving map and a robust EKF; objective: mean "
    "estimation error in m (ch. 3)",
    read=data.read_tracking,
    write=data.write_tracking,
    evaluate=data.evaluate_tracking,
    summary=data.summarize_tracking,
    methods=(
        Method(
            "rekf",
            solvers.rekf_tracking,
            "heuristic",
            "robust EKF, corrected Riccati equation (AP + PA^T), discrete information form or solve_ivp",
            options=Options(
                _opt_domain(), _opt_integrator(), _opt_epsilon(), _opt_horizon(), _opt_motion_seed()
            ),
            default=True,
        ),
        Method(
            "rekf-thesis",
            solvers.rekf_thesis_tracking,
            "heuristic",
            "robust EKF with eq. 21 as printed (A^T P + P A): the covariance diverges; P is kept finite "
            "only by the instance's p_guard",
            options=Options(_opt_domain(), _opt_epsilon(), _opt_horizon(), _opt_motion_seed()),
        ),
        Method(
            "ekf",
            solvers.ekf_tracking,
            "heuristic",
            "extended Kalman filter (the robust EKF with epsilon = 0)",
            options=Options(_opt_domain(), _opt_integrator(), _opt_horizon(), _opt_motion_seed()),
        ),
        Method(
            "exact",
            solvers.exact_tracking,
            "exact",
            "the corrected robust EKF with the only bound valid for every estimator of a realised run, 0 "
            "(no filter is provably optimal here; see the problem's docstring)",
            options=Options(
                _opt_domain(), _opt_integrator(), _opt_epsilon(), _opt_horizon(), _opt_motion_seed()
            ),
            in_compare=False,
        ),
    ),
    generator=Generator(
        data.generate_tracking,
        "tracking instance (the thesis's 550-node setting by default)",
        GENERATOR_OPTIONS,
    ),
    plot=plot_tracking,
    actions={
        "simulate": Action(solvers.simulate_tracking, default_trials=1, trials_per_second=5.0)
    },
    examples=("tracking-small", "tracking-thesis"),
    absent={
        "model": "a filter is an algorithm, not an optimisation model: there is no declarative model to "
        "show or export, and no estimator is provably optimal for a realised run"
    },
)
