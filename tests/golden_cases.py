"""The designs and realisations whose JSON and C output is frozen in ``tests/golden/``.

``python tests/golden_cases.py`` rewrites the files (only do this for a deliberate, explained
change of the output format); ``tests/test_golden.py`` checks that the library still writes them
byte for byte.
"""

from __future__ import annotations

import warnings
from pathlib import Path

GOLDEN = Path(__file__).parent / "golden"


def cases():
    """name -> object with ``to_json()`` (and ``to_c(name)`` for realisations)."""
    import orthodiff as od
    from orthodiff.detection import NotchFilter

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        jac = od.Jacobi(alpha=3, beta=3, N=1, T=3.6e-3)
        lag = od.Laguerre(alpha=3, N=1, T=6e-4)
        her = od.Hermite(N=1, T=2e-3, mu=2e-2)
        out = {
            "design_jacobi": jac,
            "design_jacobi_delay_free": od.Jacobi(alpha=2.5, beta=4, N=2, T=1e-2,
                                                  theta="delay-free"),
            "design_laguerre": lag,
            "design_hermite": her,
            "fir_midpoint": jac.discretize(2e-4, order=1),
            "fir_trapezoidal_doe": jac.discretize(2e-4, order=1, method="trapezoidal",
                                                  normalize="doe"),
            "fir_zoh_moment": lag.discretize(1e-4, order=1, method="zoh", normalize="moment"),
            "fir_foh_hermite": her.discretize(1e-4, order=2, method="foh"),
            "iir_bilinear": od.Laguerre(alpha=5, N=0, T=2.8e-3).to_iir(1e-4, order=1),
            "iir_zoh": od.Laguerre(alpha=3, N=1, T=1e-2).to_iir(1e-3, order=1, method="zoh"),
            "svf": od.Laguerre(alpha=3, N=1, T=1e-2).state_variable_filter(1e-3, order=2),
            "recursive": od.Jacobi(alpha=2, beta=2, N=1, T=2e-2).to_recursive(1e-3, order=1),
            "recursive_lsb": od.Jacobi(alpha=3, beta=3, N=0, T=1e-2).to_recursive(
                1e-3, order=2, lsb=1e-3),
            "notch": NotchFilter(w0=2 * 3.141592653589793 * 50, Q=2.0, ts=1e-3),
        }
    return out


def render(name, obj) -> dict[str, str]:
    files = {f"{name}.json": obj.to_json()}
    if hasattr(obj, "to_c"):
        files.update(obj.to_c(name))
    return files


def write() -> None:
    GOLDEN.mkdir(exist_ok=True)
    for name, obj in cases().items():
        for fname, text in render(name, obj).items():
            (GOLDEN / fname).write_text(text)


if __name__ == "__main__":
    write()
