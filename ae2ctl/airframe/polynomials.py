"""The AE-2 aerodynamic polynomials (thesis eqs. 2.13-2.43, DATASHEET section 2) as data.

One description, three uses: the JSBSim XML generator writes each term group as a named
JSBSim function; :func:`compile_group_polynomials` turns the same description into Python
code that evaluates every group on floats or numpy arrays alike; the controller takes the
groups multiplied by a control as that control's effectiveness.

Variables inside the polynomials (degrees, as the fits were made):
``a`` alpha, ``a10`` = max(0, alpha - 10), ``bt`` the tunnel sideslip = -beta (DATASHEET
section 2: the tunnel's beta is the negative of the body-axis sideslip). Group factors:
``bt``, the deflections ``de``, ``da``, ``dr`` (deg) and the non-dimensional rates
``pb`` = b p/(2 Vt), ``qb`` = c q/(2 Vt), ``rb`` = b r/(2 Vt).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

COEFFICIENT_NAMES = ("CX", "CY", "CZ", "Cl", "Cm", "Cn")
FACTORS = (None, "a", "bt", "de", "da", "dr", "pb", "qb", "rb")


@dataclass(frozen=True)
class Term:
    """``coef * a**a_pow * a10**a10_pow * bt**bt_pow``."""

    coef: str
    a_pow: int = 0
    a10_pow: int = 0
    bt_pow: int = 0


@dataclass(frozen=True)
class TermGroup:
    """A bracket of a polynomial: (sum of terms) * factor."""

    name: str
    coefficient: str
    factor: str | None
    description: str
    terms: tuple[Term, ...]


def _t(coef: str, a: int = 0, a10: int = 0, bt: int = 0) -> Term:
    return Term(coef, a, a10, bt)


GROUPS: tuple[TermGroup, ...] = (
    # CZ = CZ0 + z10 a + z11 a10^2 + z12 a10^3 + z20 beta + z30 de + (z40 + z41 a) q_bar  (2.13 ff.)
    TermGroup("CZ_alpha", "CZ", None, "Normal force (positive up) due to alpha, with the post-10 deg terms",
              (_t("CZ0"), _t("z10", a=1), _t("z11", a10=2), _t("z12", a10=3))),
    TermGroup("CZ_beta", "CZ", "bt", "Normal force due to sideslip", (_t("z20"),)),
    TermGroup("CZ_de", "CZ", "de", "Normal force due to elevator", (_t("z30"),)),
    TermGroup("CZ_q", "CZ", "qb", "Normal force due to pitch rate", (_t("z40"), _t("z41", a=1))),
    # CX (axial force, positive aft)
    TermGroup("CX_alpha", "CX", None, "Axial force (positive aft) due to alpha",
              (_t("CX0"), _t("x10", a=1), _t("x11", a=2), _t("x12", a10=2), _t("x13", a10=3), _t("x14", a10=4))),
    TermGroup("CX_de", "CX", "de", "Axial force due to elevator",
              (_t("x20"), _t("x21", a=1), _t("x22", a10=2))),
    TermGroup("CX_q", "CX", "qb", "Axial force due to pitch rate", (_t("x30"), _t("x31", a=1))),
    # Cm
    TermGroup("Cm_0", "Cm", None, "Pitching moment at zero alpha", (_t("Cm0"),)),
    TermGroup("Cm_alpha", "Cm", "a", "Pitching moment due to alpha",
              (_t("m10"), _t("m11", a=1), _t("m12", a=2), _t("m13", a=3), _t("m14", a=4))),
    TermGroup("Cm_beta", "Cm", "bt", "Pitching moment due to sideslip (m23 of Table 2.4 is in no printed term)",
              (_t("m20"), _t("m21", bt=1), _t("m22", a=1, bt=1))),
    TermGroup("Cm_de", "Cm", "de", "Pitching moment due to elevator (with m32, DATASHEET section 2)",
              (_t("m30"), _t("m31", a=1), _t("m32", a=2))),
    TermGroup("Cm_q", "Cm", "qb", "Pitch damping", (_t("m40"), _t("m41", a=1), _t("m42", a=2))),
    # CY
    TermGroup("CY_beta", "CY", "bt", "Side force due to sideslip",
              (_t("y10"), _t("y11", a=1), _t("y12", a=2), _t("y13", a10=2), _t("y14", a10=3))),
    TermGroup("CY_dr", "CY", "dr", "Side force due to rudder (y23 multiplies alpha^3, DATASHEET section 2)",
              (_t("y20"), _t("y21", a=1), _t("y22", a=2), _t("y23", a=3), _t("y24", a10=2), _t("y25", a10=3),
               _t("y26", a10=4))),
    TermGroup("CY_da", "CY", "da", "Side force due to aileron", (_t("y30"), _t("y31", a10=2), _t("y32", a10=3))),
    TermGroup("CY_p", "CY", "pb", "Side force due to roll rate", (_t("y40"), _t("y41", a=1))),
    TermGroup("CY_r", "CY", "rb", "Side force due to yaw rate", (_t("y50"), _t("y51", a=1))),
    # Cl
    TermGroup("Cl_beta", "Cl", "bt", "Rolling moment due to sideslip",
              (_t("l10"), _t("l11", a=1), _t("l12", a=2), _t("l13", a10=2), _t("l14", a10=3))),
    TermGroup("Cl_da", "Cl", "da", "Rolling moment due to aileron",
              (_t("l20"), _t("l21", a=1), _t("l22", a=2), _t("l23", a=3), _t("l24", a10=2), _t("l25", a10=3),
               _t("l26", a10=4))),
    TermGroup("Cl_p", "Cl", "pb", "Roll damping", (_t("l30"), _t("l31", a=1), _t("l32", a=2))),
    TermGroup("Cl_r", "Cl", "rb", "Rolling moment due to yaw rate", (_t("l40"), _t("l41", a=1), _t("l42", a=2))),
    # Cn
    TermGroup("Cn_beta", "Cn", "bt", "Yawing moment due to sideslip",
              (_t("n10"), _t("n11", a=1), _t("n12", a=2), _t("n13", a10=2))),
    TermGroup("Cn_dr", "Cn", "dr", "Yawing moment due to rudder", (_t("n20"), _t("n21", a10=2), _t("n22", a10=3))),
    TermGroup("Cn_p", "Cn", "pb", "Yawing moment due to roll rate", (_t("n30"), _t("n31", a=1), _t("n32", a=2))),
    TermGroup("Cn_r", "Cn", "rb", "Yaw damping", (_t("n40"), _t("n41", a=1), _t("n42", a=2))),
)

# Table 2.4 lists m23, which no printed term uses (DATASHEET section 2): accepted, unused.
UNUSED_COEFFICIENTS = frozenset({"m23"})
USED_COEFFICIENTS = frozenset(term.coef for group in GROUPS for term in group.terms)
REQUIRED_COEFFICIENTS = USED_COEFFICIENTS | UNUSED_COEFFICIENTS


def _monomial(term: Term, values: dict[str, float]) -> str:
    parts = [repr(values[term.coef])]
    for var, power in (("a", term.a_pow), ("a10", term.a10_pow), ("bt", term.bt_pow)):
        if power:
            parts.append(var if power == 1 else f"{var}{power}")
    return "*".join(parts)


CONTROLS = ("de", "da", "dr")


def compile_coefficients(coefficients: dict[str, float], below_10_deg: bool = False) -> Callable[..., tuple]:
    """Python function evaluating every coefficient, split into free and control parts.

    ``f(a, a10, bt, de, da, dr, pb, qb, rb)`` returns
    ``(CX, CY, CZ, CY0, Cl0, Cl_de, Cl_da, Cl_dr, Cm0, Cm_de, Cm_da, Cm_dr, Cn0, Cn_de, Cn_da, Cn_dr)``:
    the force coefficients in full, CY0 the side force free of the deflections, and each moment coefficient as its part free of the
    deflections plus its derivative (per degree) with respect to each deflection, so that
    ``Cl = Cl0 + Cl_de*de + Cl_da*da + Cl_dr*dr`` (the polynomials are affine in the
    deflections' moment terms, which is what makes the inversion of eq. 3.25 exact).
    The polynomials are written out with the coefficient values as literals: one call costs a
    few microseconds on floats and works unchanged on numpy arrays (only + and * are used).

    ``below_10_deg``: the same function for a10 = 0 (alpha <= 10 deg, most of a flight), without the
    a10 terms. Every a10 term comes after its group's other terms, so leaving them out drops only
    additions of zero: the results are bit for bit those of the full function.
    """
    values = dict(coefficients)
    lines = ["def coefficients(a, a10, bt, de, da, dr, pb, qb, rb):", "    zero = 0.0 * a"]
    for var in ("a", "bt") if below_10_deg else ("a", "a10", "bt"):
        lines.append(f"    {var}2 = {var}*{var}; {var}3 = {var}2*{var}; {var}4 = {var}3*{var}")
    for group in GROUPS:
        terms = [t for t in group.terms if not (below_10_deg and t.a10_pow)]
        poly = " + ".join(_monomial(t, values) for t in terms)
        lines.append(f"    {group.name} = {poly}")

    def total(coefficient: str, factors: tuple[str | None, ...]) -> str:
        parts = [g.name if g.factor is None else f"{g.name}*{g.factor}"
                 for g in GROUPS if g.coefficient == coefficient and g.factor in factors]
        return " + ".join(parts) or "zero"

    outputs = [total(c, FACTORS) for c in ("CX", "CY", "CZ")]
    outputs.append(total("CY", tuple(f for f in FACTORS if f not in CONTROLS)))
    for c in ("Cl", "Cm", "Cn"):
        outputs.append(total(c, tuple(f for f in FACTORS if f not in CONTROLS)))
        for control in CONTROLS:
            parts = [g.name for g in GROUPS if g.coefficient == c and g.factor == control]
            outputs.append(" + ".join(parts) or "zero")
    lines.append("    return (" + ", ".join(outputs) + ",)")
    namespace: dict[str, object] = {}
    exec(compile("\n".join(lines), "<ae2ctl polynomials>", "exec"), namespace)  # noqa: S102 - from data
    return namespace["coefficients"]  # type: ignore[return-value]
