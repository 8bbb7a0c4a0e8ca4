"""State-space models whose matrices are polynomials of degree two in airspeed.

Strip-theory aeroelastic models, with or without actuator states, have
A(V) = A0 + V A1 + V^2 A2 (aerodynamic damping ~ V, stiffness ~ V^2) and an input matrix
of the same form. Holding the coefficients lets a sweep build every A(V) of a speed grid
in one array operation: this is the fast path of the flutter sweep.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["AirspeedModel"]


@dataclass(frozen=True)
class AirspeedModel:
    """x' = A(V) x + B(V) u, y = C x + D u, with A and B quadratic in the airspeed V [m/s]."""

    a: np.ndarray  # (3, n_states, n_states): A(V) = a[0] + V a[1] + V^2 a[2]
    b: np.ndarray  # (3, n_states, n_inputs): B(V) = b[0] + V b[1] + V^2 b[2]
    c: np.ndarray  # (n_outputs, n_states)
    d: np.ndarray  # (n_outputs, n_inputs)
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    state_groups: tuple[str, ...]  # physical coordinate each state belongs to (mode labels)
    energy_weights: np.ndarray  # (n_states,): modal energy of a state is weight * |x_i|^2

    def __post_init__(self) -> None:
        ns, ni, no = len(self.states), len(self.inputs), len(self.outputs)
        expected = {
            "a": (3, ns, ns),
            "b": (3, ns, ni),
            "c": (no, ns),
            "d": (no, ni),
            "energy_weights": (ns,),
        }
        for name, shape in expected.items():
            if getattr(self, name).shape != shape:
                raise ValueError(f"AirspeedModel.{name}: shape {getattr(self, name).shape}, expected {shape}")
        if len(self.state_groups) != ns:
            raise ValueError(f"AirspeedModel.state_groups: {len(self.state_groups)} labels for {ns} states")

    @property
    def n_states(self) -> int:
        return len(self.states)

    @staticmethod
    def _evaluate(coefficients: np.ndarray, speed: ArrayLike) -> np.ndarray:
        v = np.asarray(speed, dtype=float)[..., None, None]
        return coefficients[0] + v * coefficients[1] + v * v * coefficients[2]

    def state_matrix(self, speed: ArrayLike) -> np.ndarray:
        """A(V); a speed array of shape (n,) gives a stack of shape (n, n_states, n_states)."""
        return self._evaluate(self.a, speed)

    def input_matrix(self, speed: ArrayLike) -> np.ndarray:
        """B(V), stacked like :meth:`state_matrix`."""
        return self._evaluate(self.b, speed)

    def group_energy(self, vectors: np.ndarray) -> dict[str, np.ndarray]:
        """Share of each coordinate group in the modal energy of eigenvectors (columns)."""
        energy = self.energy_weights[:, None] * np.abs(vectors) ** 2
        total = energy.sum(axis=0)
        total = np.where(total > 0, total, 1.0)
        groups: dict[str, np.ndarray] = {}
        for i, group in enumerate(self.state_groups):
            groups[group] = groups.get(group, 0.0) + energy[i] / total
        return groups
