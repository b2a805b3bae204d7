"""Leaf helpers of the C99 code generators (every realisation writes its own C with these).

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
    """Return ``name`` if it is a valid C identifier (not a keyword), else raise ValueError.

    >>> check_c_name("int")
    Traceback (most recent call last):
    ...
    ValueError: name='int' is a C keyword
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
    """``text`` made safe inside a C block comment (no ``*/``).

    >>> c_comment("a */ b")
    'a * / b'
    """
    return text.replace("*/", "* /")


def c_double(v) -> str:
    """A float64 as C text that reads back to the same value (``%.17g``)."""
    return f"{float(v):.17g}"


def c_double_rows(values, per_line: int = 3, indent: str = "    ") -> str:
    """Comma-separated ``%.17g`` values, ``per_line`` to a line, for an array initialiser.

    >>> print(c_double_rows([1.0, 0.5, 0.25, 2.0], per_line=2))
        1, 0.5,
        0.25, 2
    """
    vals = [c_double(v) for v in values]
    rows = [indent + ", ".join(vals[i : i + per_line]) for i in range(0, len(vals), per_line)]
    return ",\n".join(rows)
