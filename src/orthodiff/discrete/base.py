"""The interface every discrete realisation shares (FIR, IIR Laguerre, recursive Jacobi, ...).

A realisation is immutable.  ``out[k]`` of :meth:`apply` estimates ``y^(order)(t_k - delay)``.
"""

from __future__ import annotations

import json
from abc import ABC, abstractmethod
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from ..families.base import Differentiator


@dataclass(frozen=True)
class Cost:
    """Per-sample arithmetic and storage of a realisation (as counted in Table 3.4)."""

    multiplications: int
    additions: int
    coefficients: int
    past_inputs: int
    past_outputs: int

    @property
    def operations(self) -> int:
        return self.multiplications + self.additions

    @property
    def storage(self) -> int:
        return self.coefficients + self.past_inputs + self.past_outputs

    def to_dict(self) -> dict:
        d = asdict(self)
        d["operations"] = self.operations
        d["storage"] = self.storage
        return d


class Stream(Protocol):
    """Sample-by-sample runner: the only mutable state in orthodiff."""

    def step(self, x: float) -> float: ...

    def process(self, chunk) -> np.ndarray: ...

    def reset(self, *args, **kwargs) -> None: ...


class DiscreteFilter(ABC):
    """Common interface of discrete differentiators."""

    ts: float
    order: int
    delay: float
    differentiator: Differentiator | None

    @property
    def delay_samples(self) -> float:
        """Delay in samples (may be fractional)."""
        return self.delay / self.ts

    @abstractmethod
    def apply(self, y, axis: int = -1, *, nan_policy: str = "raise") -> np.ndarray:
        """Batch application along ``axis``; same shape out."""

    @abstractmethod
    def frequency_response(self, w) -> np.ndarray:
        """Discrete-time frequency response at ``w`` (rad/s), phase referred to the sample
        instant (multiply by ``exp(1j * w * delay)`` to remove the filter's delay)."""

    @abstractmethod
    def cost(self) -> Cost:
        """Operations and storage per sample."""

    @abstractmethod
    def stream(self) -> Stream:
        """A fresh sample-by-sample runner; any chunking reproduces :meth:`apply`."""

    @abstractmethod
    def to_dict(self) -> dict:
        """JSON-ready description with a ``"type"`` key (see :func:`orthodiff.export.from_json`)."""

    def to_json(self) -> str:
        return json.dumps(self.to_dict())

    @abstractmethod
    def to_c(self, name: str) -> dict[str, str]:
        """C99 sources ``{"name.h": ..., "name.c": ...}`` with ``name_state``, ``name_init`` and
        ``name_step``."""

    def error_norm(self, db: bool = True, omega: float | None = None) -> float:
        """The error norm J of (3.12) against the continuous parent ``differentiator``
        (``omega`` defaults to the Nyquist frequency pi / ts)."""
        from .analysis import error_norm

        return error_norm(self, omega=omega, db=db)
