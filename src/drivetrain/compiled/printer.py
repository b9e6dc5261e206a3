"""Print sympy expressions as numba-compatible Python source.

Only a closed set of node types is accepted, so that anything the kernels cannot
evaluate is reported when the system is compiled, not when it runs.  Numbers are
printed as float literals with full precision, so the generated code never mixes
integer and floating-point arithmetic.
"""

from __future__ import annotations

import math

import sympy

from drivetrain.errors import ModelError

__all__ = ["SUPPORTED_FUNCTIONS", "NumbaPrinter", "check_supported"]

# Functions a caller may use in right-hand sides and outputs, with the
# expression the printer writes for them (``{0}`` is the printed argument).
_UNARY_MATH = {
    sympy.exp: "math.exp({0})",
    sympy.log: "math.log({0})",
    sympy.sin: "math.sin({0})",
    sympy.cos: "math.cos({0})",
    sympy.tan: "math.tan({0})",
    sympy.tanh: "math.tanh({0})",
    sympy.sinh: "math.sinh({0})",
    sympy.cosh: "math.cosh({0})",
    sympy.atan: "math.atan({0})",
    sympy.asin: "math.asin({0})",
    sympy.acos: "math.acos({0})",
    sympy.Abs: "abs({0})",
    sympy.sign: "_sign({0})",
}

# The same functions for numpy arrays (a module whose parameters are columns of
# many variants): every name numpy spells otherwise, and the two helpers.
_ARRAY_NAMES = {
    "math.atan(": "np.arctan(",
    "math.asin(": "np.arcsin(",
    "math.acos(": "np.arccos(",
    "math.": "np.",
    "abs(": "np.abs(",
    "_sign(": "np.sign(",
}

#: Names of the functions accepted in expressions given to ``compile_system``.
SUPPORTED_FUNCTIONS = tuple(
    sorted(
        [f.__name__ for f in _UNARY_MATH]
        + ["sqrt", "Pow", "Min", "Max", "Piecewise", "Heaviside", "atan2"]
    )
)

# Integer powers up to this magnitude are written as products: exact to rounding
# and several times faster than a call to pow().
_MAX_EXPANDED_POWER = 4

_RELATIONAL_OPERATORS = {
    sympy.StrictLessThan: "<",
    sympy.LessThan: "<=",
    sympy.StrictGreaterThan: ">",
    sympy.GreaterThan: ">=",
    sympy.Equality: "==",
    sympy.Unequality: "!=",
}


def _float_literal(value: float) -> str:
    if math.isnan(value):
        return "math.nan"
    if math.isinf(value):
        return "math.inf" if value > 0 else "(-math.inf)"
    text = repr(float(value))
    if value < 0:
        return f"({text})"
    return text


def check_supported(expr: sympy.Basic, what: str) -> None:
    """Raise :class:`ModelError` if `expr` uses a function the kernels cannot evaluate.

    Parameters
    ----------
    expr : sympy.Basic
        Expression given by the caller.
    what : str
        Description of the expression for the message, e.g. ``"rhs[2]"``.
    """
    for node in sympy.preorder_traversal(expr):
        if isinstance(node, (sympy.Derivative, sympy.Integral, sympy.Subs)):
            raise ModelError(
                f"{what} contains the unevaluated {type(node).__name__} {node}; "
                "give explicit expressions only"
            )
        if isinstance(node, sympy.Function):
            func = node.func
            if func in _UNARY_MATH or func in (sympy.Min, sympy.Max, sympy.Piecewise,
                                               sympy.Heaviside, sympy.atan2):
                continue
            raise ModelError(
                f"{what} uses the function {func.__name__}, which compiled kernels do not "
                f"support; allowed are: {', '.join(SUPPORTED_FUNCTIONS)}"
            )


class NumbaPrinter:
    """Turn a sympy expression into a Python expression string for numba.

    Parameters
    ----------
    names : dict
        Maps every sympy symbol that may occur to the variable name it has in the
        generated function.  Any other symbol is an error.
    zero_dirac : bool
        Print ``DiracDelta`` as ``0.0``.  Derivatives of ``Heaviside``, ``sign`` and
        ``Abs`` contain it; a Jacobian evaluated off the discontinuity is zero there.
    arrays : bool
        Print for numpy arrays instead of floats: numpy's functions, ``np.where``
        for a ``Piecewise`` (every branch is evaluated), element-wise logic and
        ``np.minimum``/``np.maximum``, so that one evaluation serves many
        parameter vectors (a sweep's variants).
    """

    def __init__(self, names: dict[sympy.Symbol, str], zero_dirac: bool = False,
                 arrays: bool = False):
        self.names = dict(names)
        self.zero_dirac = zero_dirac
        self.arrays = arrays

    def __call__(self, expr: sympy.Basic) -> str:
        return self._print(sympy.sympify(expr))

    # -- dispatch -----------------------------------------------------------
    def _print(self, e: sympy.Basic) -> str:
        if isinstance(e, sympy.Symbol):
            try:
                return self.names[e]
            except KeyError:
                raise ModelError(
                    f"symbol {e} is neither a state, a parameter nor the time symbol"
                ) from None
        if e is sympy.S.true:
            return "True"
        if e is sympy.S.false:
            return "False"
        if isinstance(e, sympy.Number) or e in (sympy.pi, sympy.E):
            if e is sympy.pi:
                return "math.pi"
            if e is sympy.E:
                return "math.e"
            if e is sympy.S.ComplexInfinity:
                raise ModelError("expression contains a division by zero (zoo)")
            return _float_literal(float(e))
        if isinstance(e, sympy.NumberSymbol):
            return _float_literal(float(e))
        if isinstance(e, sympy.Add):
            return "(" + " + ".join(self._print(a) for a in e.args) + ")"
        if isinstance(e, sympy.Mul):
            return self._print_mul(e)
        if isinstance(e, sympy.Pow):
            return self._print_pow(e.base, e.exp)
        if isinstance(e, sympy.Piecewise):
            return self._print_piecewise(e)
        if isinstance(e, sympy.Rel):
            op = _RELATIONAL_OPERATORS[type(e)]
            return f"({self._print(e.lhs)} {op} {self._print(e.rhs)})"
        if isinstance(e, (sympy.And, sympy.Or)):
            args = [self._print(a) for a in e.args]
            if self.arrays:
                name = "np.logical_and" if isinstance(e, sympy.And) else "np.logical_or"
                return _nested(name, args)
            return "(" + (" and " if isinstance(e, sympy.And) else " or ").join(args) + ")"
        if isinstance(e, sympy.Not):
            arg = self._print(e.args[0])
            return f"np.logical_not({arg})" if self.arrays else f"(not {arg})"
        if isinstance(e, (sympy.Min, sympy.Max)):
            args = [self._print(a) for a in e.args]
            if self.arrays:
                return _nested("np.minimum" if isinstance(e, sympy.Min) else "np.maximum", args)
            return ("min(" if isinstance(e, sympy.Min) else "max(") + ", ".join(args) + ")"
        if isinstance(e, sympy.Heaviside):
            h0 = e.args[1] if len(e.args) > 1 else sympy.S.Half
            h0_text = "math.nan" if h0 is sympy.S.NaN else self._print(h0)
            name = "np.heaviside" if self.arrays else "_heaviside"
            return f"{name}({self._print(e.args[0])}, {h0_text})"
        if isinstance(e, sympy.DiracDelta):
            if self.zero_dirac:
                return "0.0"
            raise ModelError(f"DiracDelta cannot be evaluated in a kernel: {e}")
        if isinstance(e, sympy.atan2):
            name = "np.arctan2" if self.arrays else "math.atan2"
            return f"{name}({self._print(e.args[0])}, {self._print(e.args[1])})"
        if isinstance(e, sympy.Function) and e.func in _UNARY_MATH:
            return self._function(_UNARY_MATH[e.func]).format(self._print(e.args[0]))
        raise ModelError(
            f"cannot compile the expression {e} (type {type(e).__name__}); allowed "
            f"functions are: {', '.join(SUPPORTED_FUNCTIONS)}"
        )

    # -- helpers --------------------------------------------------------------
    def _print_mul(self, e: sympy.Mul) -> str:
        coeff, factors = e.as_coeff_mul()
        numer: list[str] = []
        denom: list[str] = []
        for f in factors:
            if (
                isinstance(f, sympy.Pow)
                and f.exp.is_number
                and f.exp.is_extended_real
                and f.exp < 0
            ):
                denom.append(self._print_pow(f.base, -f.exp))
            else:
                numer.append(self._print(f))
        sign = ""
        if coeff == -1:
            sign = "-"
        elif coeff != 1:
            numer.insert(0, self._print(coeff))
        num = "*".join(numer) if numer else "1.0"
        if denom:
            den = denom[0] if len(denom) == 1 else "(" + "*".join(denom) + ")"
            return f"({sign}{num}/{den})"
        return f"({sign}{num})"

    def _print_pow(self, base: sympy.Basic, exp: sympy.Basic) -> str:
        b = self._print(base)
        if exp.is_Integer:
            n = int(exp)
            if n == 0:
                return "1.0"
            if 0 < abs(n) <= _MAX_EXPANDED_POWER:
                prod = "(" + "*".join([b] * abs(n)) + ")"
                return prod if n > 0 else f"(1.0/{prod})"
            return f"({b}**{n})"
        if exp == sympy.S.Half:
            return self._function("math.sqrt({0})").format(b)
        if exp == -sympy.S.Half:
            return "(1.0/" + self._function("math.sqrt({0})").format(b) + ")"
        if exp.is_number:
            return f"({b}**{_float_literal(float(exp))})"
        return f"({b}**{self._print(exp)})"

    def _function(self, template: str) -> str:
        """`template` (``"math.exp({0})"``) for floats, or its numpy spelling."""
        if not self.arrays:
            return template
        for name, array_name in _ARRAY_NAMES.items():
            if template.startswith(name):
                return array_name + template[len(name):]
        return template

    def _print_piecewise(self, e: sympy.Piecewise) -> str:
        # Nested conditional expressions: only the selected branch is evaluated
        # (for arrays every branch is, and np.where picks element-wise).
        text = "math.nan"
        for value, cond in reversed(e.args):
            if cond is sympy.S.true:
                text = self._print(value)
            elif self.arrays:
                text = f"np.where({self._print(cond)}, {self._print(value)}, {text})"
            else:
                text = f"({self._print(value)} if {self._print(cond)} else {text})"
        return text


def _nested(name: str, args: list[str]) -> str:
    """``name(a, name(b, c))``: a binary numpy function over several arguments."""
    text = args[-1]
    for a in reversed(args[:-1]):
        text = f"{name}({a}, {text})"
    return text
