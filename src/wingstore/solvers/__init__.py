"""wingstore.solvers: generic structural solvers on generalised coordinates ``q``.

They never see elements: the structure is given by callables
(``internal(q) -> (f_int, K_t)``) and constant sparse matrices. See
docs/solvers.md.
"""

from wingstore.solvers._linalg import (
    Factorization,
    LowRank,
    Precision,
    SparsePlusLowRank,
    factorize,
)
from wingstore.solvers.arclength import ArcConstraint, ArcLengthOptions, solve_arclength
from wingstore.solvers.damping import (
    rayleigh_coefficients,
    rayleigh_damping_ratio,
    rayleigh_matrix,
)
from wingstore.solvers.dynamics import (
    STEPPERS,
    AlphaParameters,
    DynamicProblem,
    ExternalForce,
    SpectralProperties,
    State,
    StepInfo,
    Stepper,
    StepperConfig,
    Trajectory,
    amplification_matrix,
    initial_state,
    integrate,
    spectral_properties,
    step,
    stepper_parameters,
    taylor_predictor,
)
from wingstore.solvers.eigen import EigenMethod, ModalResult, default_shift, solve_modes
from wingstore.solvers.newton import (
    EquilibriumPath,
    LineSearch,
    LoadStepping,
    NewtonInfo,
    NewtonOptions,
    StaticProblem,
    newton_solve,
    solve_static,
    static_residual,
)

__all__ = [
    "STEPPERS",
    "AlphaParameters",
    "ArcConstraint",
    "ArcLengthOptions",
    "DynamicProblem",
    "EigenMethod",
    "EquilibriumPath",
    "ExternalForce",
    "Factorization",
    "LineSearch",
    "LoadStepping",
    "LowRank",
    "ModalResult",
    "NewtonInfo",
    "NewtonOptions",
    "SparsePlusLowRank",
    "SpectralProperties",
    "State",
    "StaticProblem",
    "StepInfo",
    "Stepper",
    "StepperConfig",
    "Trajectory",
    "amplification_matrix",
    "default_shift",
    "factorize",
    "Precision",
    "initial_state",
    "integrate",
    "newton_solve",
    "rayleigh_coefficients",
    "rayleigh_damping_ratio",
    "rayleigh_matrix",
    "solve_arclength",
    "solve_modes",
    "solve_static",
    "spectral_properties",
    "static_residual",
    "step",
    "stepper_parameters",
    "taylor_predictor",
]
