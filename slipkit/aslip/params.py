"""Parameters, state and control of the active SLIP (seeds/001, Table I)."""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..errors import ParameterError
from ..params import check_ranges, check_value, param, param_table

__all__ = ["AslipParams", "ActiveApex", "AslipControl", "SensorNoise"]


class ActiveApex(NamedTuple):
    """Apex state: the vertical velocity is zero there."""

    x: float     #: forward position [m]
    y: float     #: apex height [m]
    dx: float    #: forward speed [m/s]


class AslipControl(NamedTuple):
    """Control of one jump (two-element strategy, Sec. III-B)."""

    theta_td: float   #: touchdown angle from +x, counter-clockwise [rad] (> π/2: foot ahead of the hip)
    lc1: float        #: actuator target before the bottom [m]
    lc2: float        #: actuator target after the bottom [m]


@dataclass(frozen=True, slots=True)
class AslipParams:
    """Active SLIP parameters (paper Table I; PAPER-NOTES).

    ``k`` defaults to γ M g / ℓ0 with γ = 20; use :meth:`from_gamma` for another
    relative stiffness.  ``gamma`` is derived, never stored.  ``lc_max`` bounds
    the controls ℓ_c1, ℓ_c2; ``lact_max`` and ``vact_max`` are the actuator's
    position and rate limits, applied only by maps built with ``saturation=True``.
    """

    M: float = param(80.0, unit="kg", range=(0.0, math.inf), source="Table I")
    ell0: float = param(1.0, unit="m", range=(0.0, math.inf), source="Table I (ℓ0 = ℓ_act,0 + ℓ_k,0)")
    ellk0: float = param(0.5, unit="m", range=(0.0, math.inf), source="Table I (spring rest length)")
    ellk_min: float = param(0.05, unit="m", range=(0.0, math.inf), closed="[)", source="Table I (spring bottom-out)")
    k: float = param(20 * 80 * 9.81 / 1.0, unit="N/m", range=(0.0, math.inf), source="Table I (γ = 20)")
    v_c: float = param(0.5, unit="m/s", range=(0.0, math.inf), source="Table I (ℓ_c ramp speed)")
    lc_max: float = param(0.05, unit="m", range=(0.0, math.inf), closed="[)", source="Table I (|ℓ_c| bound)")
    lact_max: float = param(0.1, unit="m", range=(0.0, math.inf), source="Table I (|ℓ_act| limit)")
    vact_max: float = param(1.0, unit="m/s", range=(0.0, math.inf), source="Table I (|v_act| limit)")
    g: float = param(9.81, unit="m/s^2", range=(0.0, math.inf), source="Table I")

    def __post_init__(self) -> None:
        check_ranges(self)
        if self.ellk0 >= self.ell0:
            raise ParameterError(f"ellk0 = {self.ellk0:g} m must be < ell0 = {self.ell0:g} m "
                                 "(ℓ0 = ℓ_act,0 + ℓ_k,0; AslipParams, Sec. II-B)")
        if self.ellk_min >= self.ellk0:
            raise ParameterError(f"ellk_min = {self.ellk_min:g} m must be < ellk0 = {self.ellk0:g} m "
                                 "(AslipParams, Sec. IV)")

    @classmethod
    def from_gamma(cls, gamma: float, base: "AslipParams | None" = None) -> "AslipParams":
        """Parameters with k = γ M g / ℓ0 (eq. 12), everything else from ``base``.

        Parameters
        ----------
        gamma : float
            Relative spring stiffness γ > 0 (the paper studies [10, 200]).
        base : AslipParams, optional
            Where the other fields come from (default: Table I).
        """
        gamma = check_value("gamma", gamma, 0.0, math.inf, "()", "", "relative stiffness, eq. 12")
        base = cls() if base is None else base
        return dataclasses.replace(base, k=gamma * base.M * base.g / base.ell0)

    @property
    def gamma(self) -> float:
        """Relative spring stiffness k ℓ0 / (M g) (eq. 12)."""
        return self.k * self.ell0 / (self.M * self.g)

    @property
    def omega(self) -> float:
        """sqrt(k / M) [rad/s]."""
        return math.sqrt(self.k / self.M)

    def _kernel_args(self) -> tuple[float, ...]:
        return (self.M, self.ell0, self.ellk0, self.ellk_min, self.k, self.v_c, self.lc_max, self.lact_max,
                self.vact_max, self.g)


AslipParams.__doc__ += "\n\nParameters\n----------\n" + param_table(AslipParams)


@dataclass(frozen=True)
class SensorNoise:
    """Measurement noise of the PFL law (paper Sec. IV-C, Fig. 12).

    The controller samples θ, θ̇, ℓ every ``period`` seconds with zero-mean Gaussian
    noise and holds ℓ_nl until the next sample (zero-order hold); ℓ_c stays
    continuous.  A jump uses the seed ``seed`` unless a per-row seed is passed
    (``AslipExactMap.step(..., seed=)``, ``step_batch(..., seeds=)``), so a batch row equals
    the scalar step of the same inputs.
    """

    sigma_theta: float = 0.1      #: σ of θ [rad]
    sigma_thetadot: float = 0.1   #: σ of θ̇ [rad/s]
    sigma_ell: float = 0.01       #: σ of ℓ [m]
    period: float = 1e-3          #: controller period [s] (1000 Hz)
    seed: int = 0                 #: seed of the noise

    def __post_init__(self) -> None:
        for name in ("sigma_theta", "sigma_thetadot", "sigma_ell"):
            check_value(name, getattr(self, name), 0.0, math.inf, "[)", "", "SensorNoise")
        check_value("period", self.period, 1e-6, 1.0, "[]", "s", "SensorNoise")

    def _array(self) -> np.ndarray:
        return np.array([self.sigma_theta, self.sigma_thetadot, self.sigma_ell, self.period])
