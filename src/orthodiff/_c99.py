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

__all__ = [
    "C_KEYWORDS",
    "MAX_C_NAME",
    "RESERVED_FILE_NAMES",
    "STANDARD_HEADERS",
    "check_c_name",
    "c_comment",
    "c_double",
    "c_double_rows",
]

#: Keywords of C99, C11 and C23 (those of C11 that start with ``_`` + a capital letter are
#: also refused as reserved identifiers).
C_KEYWORDS = frozenset(
    [
        "auto", "break", "case", "char", "const", "continue", "default", "do", "double",
        "else", "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long",
        "register", "restrict", "return", "short", "signed", "sizeof", "static", "struct",
        "switch", "typedef", "union", "unsigned", "void", "volatile", "while", "_Bool",
        "_Complex", "_Imaginary",
        # C11
        "_Alignas", "_Alignof", "_Atomic", "_Generic", "_Noreturn", "_Static_assert",
        "_Thread_local",
        # C23
        "alignas", "alignof", "bool", "constexpr", "false", "nullptr", "static_assert",
        "thread_local", "true", "typeof", "typeof_unqual",
    ]
)

#: The headers of the C standard library (C99, C11, C23): a generated ``name.h`` of one of
#: these names next to the code would hide the system header from ``#include <name.h>``
#: (compared case-insensitively: some file systems fold case).
STANDARD_HEADERS = frozenset(
    [
        "assert", "complex", "ctype", "errno", "fenv", "float", "inttypes", "iso646",
        "limits", "locale", "math", "setjmp", "signal", "stdalign", "stdarg", "stdatomic",
        "stdbit", "stdbool", "stdckdint", "stddef", "stdint", "stdio", "stdlib",
        "stdnoreturn", "string", "tgmath", "threads", "time", "uchar", "wchar", "wctype",
    ]
)

#: Device names that Windows refuses as file names whatever the extension (``con.h``).
RESERVED_FILE_NAMES = frozenset(
    ["con", "prn", "aux", "nul"] + [f"com{i}" for i in range(1, 10)]
    + [f"lpt{i}" for i in range(1, 10)]
)

#: Longest accepted ``name``: with the longest suffix the generators append
#: (``_init_steady``, ``_step_counts``: 12 characters) every generated identifier and macro
#: stays within the 63 significant initial characters C99 guarantees for internal
#: identifiers and macro names (5.2.4.1).  External identifiers are guaranteed only 31; every
#: current toolchain (gcc, clang, MSVC) distinguishes far longer names, so only names of at
#: most 19 characters are portable to a strict C99 linker.
MAX_C_NAME = 51
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def check_c_name(name) -> str:
    """Return ``name`` if it can prefix the generated C symbols, else raise ``ValueError``.

    Every generated file is named ``name.h``/``name.c`` and declares ``name_state``,
    ``name_init`` and ``name_step``, so ``name`` must be a C identifier of at most
    :data:`MAX_C_NAME` (51) characters that is neither a keyword (:data:`C_KEYWORDS`) nor
    reserved to the implementation (a leading ``__`` or ``_`` followed by a capital letter),
    nor, compared case-insensitively, the name of a standard C header
    (:data:`STANDARD_HEADERS`: a ``math.h`` next to the code hides the system one) or of a
    Windows device (:data:`RESERVED_FILE_NAMES`).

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
        ``_``, is too long, is a C keyword, is reserved, or names a standard header.

    Examples
    --------
    >>> check_c_name("djac")
    'djac'
    >>> check_c_name("int")
    Traceback (most recent call last):
    ...
    ValueError: name='int' is a C keyword; choose another prefix (e.g. 'int_filter')
    >>> check_c_name("_State")
    Traceback (most recent call last):
    ...
    ValueError: name='_State' is reserved in C (leading '__' or '_' + capital); drop the leading '_'
    >>> check_c_name("Math")
    Traceback (most recent call last):
    ...
    ValueError: name='Math' would write Math.h, which hides the standard header <math.h> ...
    """
    if not isinstance(name, str):
        raise ValueError(f"name={name!r} must be a string (a C identifier)")
    if len(name) > MAX_C_NAME:
        raise ValueError(
            f"name={name[:20]!r}... has {len(name)} characters; at most {MAX_C_NAME} are "
            "allowed (every generated identifier must stay within the 63 significant "
            "characters C99 guarantees)"
        )
    if not _IDENT.match(name):
        raise ValueError(
            f"name={name!r} must be a C identifier (a letter or '_' followed by letters, digits "
            "or '_')"
        )
    if name in C_KEYWORDS:
        raise ValueError(f"name={name!r} is a C keyword; choose another prefix (e.g. "
                         f"'{name}_filter')")
    if name.startswith("__") or (name.startswith("_") and name[1:2].isupper()):
        raise ValueError(f"name={name!r} is reserved in C (leading '__' or '_' + capital); "
                         "drop the leading '_'")
    low = name.lower()
    if low in STANDARD_HEADERS:
        raise ValueError(
            f"name={name!r} would write {name}.h, which hides the standard header <{low}.h> "
            "(file names are compared case-insensitively); choose another prefix (e.g. "
            f"'{name}_filter')"
        )
    if low in RESERVED_FILE_NAMES:
        raise ValueError(f"name={name!r} is a device name on Windows ({name}.h cannot be "
                         f"created there); choose another prefix (e.g. '{name}_filter')")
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
