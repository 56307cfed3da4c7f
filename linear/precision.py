"""The precision of a printed number: half a unit of its last significant digit.

One rule for every comparison with printed values: the seed report's tables
(:mod:`rq4verify.compare.reference.tables`) and the derivatives of an aircraft
data file, whose printed precision bounds how well the data determine a
near-neutral mode (:mod:`rq4verify.linear.determinacy`).
"""

from __future__ import annotations

__all__ = ["printed_tolerance"]


def printed_tolerance(printed: str) -> float:
    """Half a unit of the last significant digit of a printed number.

    Digits after the decimal point are significant, trailing zeros included:
    "0.20" -> 0.005, "5.342" -> 0.0005, "0.0" -> 0.05, "-13.777" -> 0.0005;
    an exponent scales the unit: "4.8e-3" -> 0.00005, "1e-3" -> 0.0005;
    "196" -> 0.5, "6" -> 0.5; "19730" -> 5 (a trailing zero of an integer of
    four or more digits is not taken as significant: the seed report prints
    3-4 significant digits, so 19730 s and 4210 are 4-figure values);
    "~-37" -> 1 (an approximate value, good to one unit). TOML's digit
    separators are ignored ("1_000.5" -> 0.05).

    Parameters
    ----------
    printed : str
        The number as printed (a TOML float's text, a table cell).

    Returns
    -------
    float
        The half-width [same unit as the number].
    """
    s = printed.strip().replace("_", "")
    approx = s.startswith("~")
    s = s.lstrip("~").lstrip("+-")
    mant, _, exp = s.lower().partition("e")
    exponent = int(exp) if exp else 0
    if "." in mant:
        unit = 10.0 ** (-len(mant.split(".")[1]))
    else:
        digits = mant.lstrip("0") or "0"
        zeros = len(digits) - len(digits.rstrip("0")) if len(digits) >= 4 else 0
        unit = 10.0 ** zeros
    unit *= 10.0 ** exponent
    return unit if approx else 0.5 * unit
