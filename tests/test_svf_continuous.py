"""A state-variable filter's continuous parent system must be one system whose C and D have
one row per output: a document with a non-square continuous A (which loaded, then failed in
``continuous_frequency_response`` with a LinAlgError) is refused with the rule."""

import re

import numpy as np
import pytest

import orthodiff as od
from orthodiff.discrete.svf import StateVariableFilter

F = od.Laguerre(alpha=2, N=0, T=1e-2).state_variable_filter(1e-3, order=1)


def _msg(shapes):
    return ("continuous must be (A, B, C, D) of one system with a square A (n, n), B (n,), "
            f"C (2, n) and D (2,): one row per output; got shapes {shapes}")


@pytest.mark.parametrize(("k", "cut", "shapes"), [
    (0, lambda m: m[:2], [(2, 3), (3,), (2, 3), (2,)]),
    (1, lambda m: m[:2], [(3, 3), (2,), (2, 3), (2,)]),
    (2, lambda m: m[:1], [(3, 3), (3,), (1, 3), (2,)]),
    (3, lambda m: m[:1], [(3, 3), (3,), (2, 3), (1,)]),
])
def test_inconsistent_continuous_systems_are_refused(k, cut, shapes):
    d = F.to_dict()
    d["continuous"][k] = cut(d["continuous"][k])
    with pytest.raises(ValueError, match="^" + re.escape(_msg(shapes)) + "$"):
        StateVariableFilter.from_dict(d)


def test_a_consistent_continuous_system_round_trips():
    g = StateVariableFilter.from_dict(F.to_dict())
    w = np.array([1.0, 100.0])
    # the parent's response is the Laguerre design's: (i w)^n G(w) for n = 0, 1
    want = np.stack([F.differentiator.frequency_response(w, n) for n in (0, 1)])
    np.testing.assert_allclose(g.continuous_frequency_response(w), want, rtol=1e-10)
