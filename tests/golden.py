"""Golden files compared at a stated precision, never on the last bit of a float.

A generated file (the packaged JSBSim directory, the 747 data files) holds numbers that come out
of eigenvalue and trim solvers; their last bits follow the LAPACK/libm build of the machine that
ran them (measured: a script end time 60.117556251625984 committed, 60.11755625162595 generated on
another machine). :func:`assert_same_text` compares the text between the numbers exactly and the
numbers to :data:`GOLDEN_RTOL`.
"""

from __future__ import annotations

import math
import re

#: Relative precision [-] of a golden file's numbers: 1e-12, four orders above the ~1e-16 of a
#: float's last bit and its propagation through a solver, far below any physical meaning.
GOLDEN_RTOL = 1e-12

_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def numbers_and_text(text: str) -> tuple[list[float], list[str]]:
    """The numbers of ``text`` and the pieces between them."""
    return [float(m) for m in _NUMBER.findall(text)], _NUMBER.split(text)


def text_difference(actual: str, expected: str, rtol: float = GOLDEN_RTOL) -> str | None:
    """None when the texts agree (numbers within ``rtol``), else the first difference, described."""
    na, ta = numbers_and_text(actual)
    ne, te = numbers_and_text(expected)
    if ta != te:
        for i, (a, e) in enumerate(zip(ta, te)):
            if a != e:
                return f"text differs near number {i}: {a[:80]!r} vs {e[:80]!r}"
        return f"text differs in length ({len(ta)} vs {len(te)} pieces)"
    for i, (a, e) in enumerate(zip(na, ne)):
        if not math.isclose(a, e, rel_tol=rtol, abs_tol=1e-300):
            return f"number {i} differs beyond {rtol:g} relative: {a!r} vs {e!r}"
    return None
