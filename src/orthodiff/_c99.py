"""Leaf helpers of the C99 code generators: C names, comments and float64 literals.

Every realisation writes its own C and checks its ``name`` with :func:`check_c_name`; the FIR
and recursive generators also use :func:`c_comment` and :func:`c_double_rows`, while the IIR,
state-variable and notch generators still format their numbers themselves (the same
``%.17g`` as :func:`c_double`).

Examples
--------
>>> from orthodiff._c99 import check_c_name, c_double
>>> check_c_name("djac"), c_double(0.1)
('djac', '0.10000000000000001')
"""

from __future__ import annotations

import re

__all__ = ["C_KEYWORDS", "check_c_name", "c_comment", "c_double", "c_double_rows"]

C_KEYWORDS = frozenset(
    [
        "auto", "break", "case", "char", "const", "continue", "default", "do", "double",
        "else", "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long",
        "register", "restrict", "return", "short", "signed", "sizeof", "static", "struct",
        "switch", "typedef", "union", "unsigned", "void", "volatile", "while", "_Bool",
        "_Complex", "_Imaginary",
    ]
)
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def check_c_name(name) -> str:
    """Return ``name`` if it can prefix the generated C symbols, else raise ``ValueError``.

    Every generated file is named ``name.h``/``name.c`` and declares ``name_state``,
    ``name_init`` and ``name_step``, so ``name`` must be a C identifier that is neither a
    keyword (:data:`C_KEYWORDS`) nor reserved to the implementation (a leading ``__`` or
    ``_`` followed by a capital letter).

    Parameters
    ----------
    name : str
        The prefix of the generated symbols and files.

    Returns
    -------
    str
        ``name`` unchanged.

    Raises
    ------
    ValueError
        If ``name`` is not a string of letters, digits and ``_`` starting with a letter or
        ``_``, is a C keyword, or is reserved.

    Examples
    --------
    >>> check_c_name("djac")
    'djac'
    >>> check_c_name("int")
    Traceback (most recent call last):
    ...
    ValueError: name='int' is a C keyword
    >>> check_c_name("_State")
    Traceback (most recent call last):
    ...
    ValueError: name='_State' is reserved in C (leading '__' or '_' + capital)
    """
    if not isinstance(name, str) or not _IDENT.match(name):
        raise ValueError(
            f"name={name!r} must be a C identifier (a letter or '_' followed by letters, digits "
            "or '_')"
        )
    if name in C_KEYWORDS:
        raise ValueError(f"name={name!r} is a C keyword")
    if name.startswith("__") or (name.startswith("_") and name[1:2].isupper()):
        raise ValueError(f"name={name!r} is reserved in C (leading '__' or '_' + capital)")
    return name


def c_comment(text: str) -> str:
    """``text`` made safe inside a C block comment: every ``*/`` becomes ``* /``.

    Parameters
    ----------
    text : str
        Free text (e.g. a design's repr) to place between ``/*`` and ``*/``.

    Returns
    -------
    str

    Examples
    --------
    >>> c_comment("a */ b")
    'a * / b'
    """
    return text.replace("*/", "* /")


def c_double(v) -> str:
    """A float64 as C text that reads back to the same value (``%.17g``).

    Seventeen significant digits identify every double, so a coefficient written by the C
    generators equals the Python one bit for bit once the C compiler parses it.

    Parameters
    ----------
    v : float
        Any value ``float()`` accepts (numpy scalars included); must be finite for valid C.

    Returns
    -------
    str

    Examples
    --------
    >>> c_double(0.1), c_double(2), c_double(1 / 3)
    ('0.10000000000000001', '2', '0.33333333333333331')
    >>> float(c_double(0.1)) == 0.1
    True
    """
    return f"{float(v):.17g}"


def c_double_rows(values, per_line: int = 3, indent: str = "    ") -> str:
    """Comma-separated ``%.17g`` values, ``per_line`` to a line, for an array initialiser.

    Parameters
    ----------
    values : iterable of float
        The coefficients, in the order of the C array.
    per_line : int
        Values per output line (>= 1).
    indent : str
        Prefix of every line.

    Returns
    -------
    str
        The lines joined by ``",\\n"``, without a trailing comma (ready for ``{ ... }``).

    Examples
    --------
    >>> print(c_double_rows([1.0, 0.5, 0.25, 2.0], per_line=2))
        1, 0.5,
        0.25, 2
    """
    vals = [c_double(v) for v in values]
    rows = [indent + ", ".join(vals[i : i + per_line]) for i in range(0, len(vals), per_line)]
    return ",\n".join(rows)
