# Type stubs of the compiled extension mmrel._mmrel (the public names are re-exported by mmrel).
from typing import Callable, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class UnreachablePoseError(ValueError): ...

class Scenario:
    name: str
    source: str
    delta: float
    arms: list[str]
    joints: dict[str, int]
    def configuration(self, arm: Union[str, int]) -> np.ndarray: ...

class Estimate:
    estimator: str
    p: float
    standard_error: float
    interval: Tuple[float, float]
    confidence: float
    samples: int
    failures: int
    evaluations: int
    cov: float
    ess: float
    reliable: bool
    relative_half_width: float

class Check:
    method: str
    basis: str  # "paper", "first_order_model" or "estimate" (is / subset: the run's marginals, the model's copula)
    value: Tuple[float, float]
    verdict: str
    p_value: Optional[float]  # None where the check cannot be decided

class Figure:
    name: str
    kind: str
    estimate: Estimate
    checks: list[Check]
    verdicts: dict[str, str]  # the paper-basis checks
    model_verdicts: dict[str, str]  # the first-order model's (pair: "pf"; systems: narrow_best_order, hunter, lp, lp3)
    def check(self, method: str) -> Check: ...

class Report:
    estimator: str
    notes: list[str]
    figures: list[Figure]
    scenario: Scenario
    smallest_first_order_pf: float
    def figure(self, name: str) -> Figure: ...
    def to_json(self, indent: int = 2) -> str: ...
    def to_dict(self) -> dict: ...

def default_scenario() -> Scenario: ...
def tool_points(scenario: Scenario, arm: Union[str, int], q: Optional[npt.ArrayLike] = None) -> np.ndarray: ...
def tool_poses(scenario: Scenario, arm: Union[str, int], q: Optional[npt.ArrayLike] = None) -> np.ndarray: ...
def random_input_jacobian(scenario: Scenario, arm: Union[str, int], q: Optional[npt.ArrayLike] = None) -> np.ndarray: ...
def inverse_kinematics(scenario: Scenario, arm: Union[str, int], pose: npt.ArrayLike,
                       q_reference: Optional[npt.ArrayLike] = None) -> dict: ...
def pose_to_matrix(pose: npt.ArrayLike) -> np.ndarray: ...
def matrix_to_pose(matrix: npt.ArrayLike) -> np.ndarray: ...
def bivariate_normal_cdf(h: npt.ArrayLike, k: npt.ArrayLike, rho: npt.ArrayLike) -> np.ndarray: ...
def trivariate_normal_cdf(h1: npt.ArrayLike, h2: npt.ArrayLike, h3: npt.ArrayLike, r12: npt.ArrayLike,
                          r13: npt.ArrayLike, r23: npt.ArrayLike) -> np.ndarray: ...
def normal_cdf(x: npt.ArrayLike) -> np.ndarray: ...
def normal_quantile(p: npt.ArrayLike) -> np.ndarray: ...
