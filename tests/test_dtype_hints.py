"""A refused dtype's hint names the input the user passed (``chunk.astype(float)`` for a
stream's chunk, ``y`` for a signal), not always ``y``."""

import re

import numpy as np
import pytest

import orthodiff as od
from orthodiff._validation import SampleTypeError, as_signal, signal_dtype

FIR = od.Jacobi(alpha=2, beta=2, N=0, T=1e-2).discretize(1e-3, order=1)


@pytest.mark.parametrize(("value", "hint"), [
    (np.array([True, False]), "booleans are not samples: pass {v}.astype(float) if 0/1 "
                              "values are meant"),
    (np.array(["1", "2"]), "parse the text first, e.g. np.asarray({v}, dtype=float)"),
    (np.array([1, None], dtype=object), "convert with np.asarray({v}, dtype=float) (pandas: "
                                        ".to_numpy(dtype=float, na_value=np.nan))"),
    (np.array([1, 2], dtype="m8[s]"), "convert durations to seconds first, e.g. "
                                      "{v} / np.timedelta64(1, 's')"),
])
def test_the_stream_hint_names_the_chunk(value, hint):
    with pytest.raises(SampleTypeError) as info:
        FIR.stream().process(value)
    assert str(info.value).endswith(hint.format(v="chunk"))
    with pytest.raises(SampleTypeError) as info:
        FIR.apply(value)
    assert str(info.value).endswith(hint.format(v="y"))


@pytest.mark.parametrize(("name", "v"), [("Phi", "Phi"), ("t", "t"), ("Y[3]", "y"),
                                         ("y[:, 0]", "y")])
def test_the_hint_is_a_variable_name_or_y(name, v):
    with pytest.raises(SampleTypeError, match=re.escape(
            f"{name} has dtype complex128; a signal must hold real numbers (integer or "
            f"floating dtypes): filter {v}.real and {v}.imag separately") + "$"):
        signal_dtype(name, np.complex128)
    with pytest.raises(SampleTypeError, match=re.escape(
            f"{name}='1.5' is text") + ".*" + re.escape(f"np.asarray({v}, dtype=float)") + "$"):
        as_signal(name, "1.5")
