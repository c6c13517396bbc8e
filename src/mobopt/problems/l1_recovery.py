"""Recovery of compressed sensor readings by l1 minimisation (thesis ch. 6)."""

from __future__ import annotations

from mobopt.core.options import SOLVER_OPTIONS, THREADS, Option, Options
from mobopt.core.problem import Generator, Method, Model, Problem
from mobopt.instances import l1_recovery as data
from mobopt.models.l1_recovery import build_basis_pursuit, formulations
from mobopt.plotting.l1_recovery import plot_l1_recovery
from mobopt.solvers import l1_recovery as solvers

__all__ = ["PROBLEM"]

OUTPUT = Option(
    "output",
    str,
    None,
    "file or folder for the recovered matrix (CSV); default: "
    "$MOBOPT_OUTPUT_DIR, else nothing is written",
)
CONIC = Option("solver", str, "clarabel", "cvxpy back-end", choices=("clarabel", "scs"))

GENERATOR_OPTIONS = Options(
    Option("nodes", int, 128, "sensor nodes N", min=1, max=1_000_000),
    Option("measurements", int, 64, "measurements M", min=1, max=1_000_000),
    Option("sparsity", int, None, "nonzeros k per slot (default: a quarter of M)", min=0),
    Option("slots", int, 8, "time slots T", min=1, max=1_000_000),
    Option("basis", str, "dct", "sparsifying basis Psi", choices=data.BASES),
    Option("matrix", str, "gaussian", "random measurement matrix", choices=data.MATRICES),
    Option("amplitudes", str, "gaussian", "nonzero amplitudes", choices=data.AMPLITUDES),
    Option("noise", float, 0.0, "measurement noise standard deviation", min=0.0),
    Option("clusters", int, 1, "clusters whose measurements the sink adds up", min=1),
    Option("time_basis", str, "none", "second basis along time", choices=data.TIME_BASES),
    Option("matrix_seed", int, None, "seed of the measurement matrix (default: seed)", min=0),
    Option("name", str, None, "instance name"),
)

PROBLEM = Problem(
    id="l1-recovery",
    sense="min",
    description="recovery of sensor readings from compressive measurements (basis pursuit, thesis ch. 6)",
    read=data.read_l1_recovery,
    write=data.write_l1_recovery,
    evaluate=data.evaluate_l1_recovery,
    summary=data.summarize_l1_recovery,
    methods=(
        Method(
            "bp-highs",
            solvers.bp_highs_l1_recovery,
            "exact",
            "basis pursuit LP per column, HiGHS dual simplex, model built once (certificate)",
            default=True,
            options=Options(
                Option(
                    "warm", str, "auto", "basis reuse across columns", choices=solvers.WARM_MODES
                ),
                OUTPUT,
                THREADS,
                SOLVER_OPTIONS,
            ),
        ),
        Method(
            "bp-clarabel",
            solvers.bp_clarabel_l1_recovery,
            "exact",
            "basis pursuit per column, cvxpy + Clarabel with a Parameter for y (certificate)",
            options=Options(OUTPUT, CONIC, SOLVER_OPTIONS),
            preload=("cvxpy",),
        ),
        Method(
            "socp",
            solvers.socp_l1_recovery,
            "exact",
            "basis pursuit denoising ||As-y|| <= eps per column, cvxpy + Clarabel (certificate)",
            options=Options(OUTPUT, CONIC, SOLVER_OPTIONS),
            preload=("cvxpy",),
        ),
        Method(
            "lasso",
            solvers.lasso_l1_recovery,
            "exact",
            "LASSO per column with OSQP, lambda searched so that ||As-y|| meets eps (certificate)",
            options=Options(
                OUTPUT,
                Option("lam", float, None, "fixed lambda (default: searched)", min=0.0),
                Option(
                    "lam_ratio",
                    float,
                    0.001,
                    "first lambda as a share of lambda_max",
                    min=0.0,
                    min_exclusive=True,
                ),
                Option("max_solves", int, 12, "lambda search steps", min=1),
                Option("rtol", float, 0.01, "relative tolerance of the residual target", min=0.0),
                SOLVER_OPTIONS,
            ),
            preload=("cvxpy",),
        ),
        Method(
            "omp",
            solvers.omp_l1_recovery,
            "heuristic",
            "orthogonal matching pursuit, batched over columns, support cap ~ rho_W(delta) M",
            options=Options(
                OUTPUT,
                Option(
                    "support_cap",
                    float,
                    1.0,
                    "cap factor on rho_W(delta) M",
                    min=0.0,
                    min_exclusive=True,
                ),
                Option("max_support", int, None, "explicit support cap", min=1),
            ),
        ),
        Method(
            "cosamp",
            solvers.cosamp_l1_recovery,
            "heuristic",
            "CoSaMP (Needell-Tropp), batched proxies, iteration cap",
            options=Options(
                OUTPUT,
                Option("sparsity", int, None, "target sparsity (default: by M and N)", min=1),
                Option("max_iter", int, 50, "iteration cap", min=1),
            ),
        ),
    ),
    model=Model(build_basis_pursuit, formulations),
    generator=Generator(
        data.generate_l1_recovery, "synthetic sparse-signal instance", GENERATOR_OPTIONS
    ),
    plot=plot_l1_recovery,
    examples=("l1-tiny-dct", "l1-noisy-haar", "l1-intel-temperature"),
    aliases=("l1",),
)
