"""Expressions in bond-graph values and laws, read without running any Python.

A value or a law is text written by whoever made the file. It is parsed with
:func:`ast.parse` into a syntax tree, and the sympy expression is built from that
tree node by node; only the constructs below are accepted, every other one is an
error that names the element and the offending piece. Nothing of the text is ever
evaluated, so a file cannot reach Python's attributes, imports or built-ins.

Grammar (see ``docs/bondgraph.md``):

* numbers (``2``, ``0.02``, ``1e-3``), names (``J_1``, ``k3``) and ``pi``;
* ``+ - * / **``, unary ``+ -`` and parentheses;
* calls by plain name, with positional arguments, of ``sin cos tan sinh cosh tanh
  atan atan2 exp log sqrt Abs sign Min Max Heaviside`` and ``Piecewise((expr,
  condition), ...)``, where a condition is a comparison ``< <= > >=`` (chains
  allowed), ``And``, ``Or`` or ``Not`` of conditions, or ``True``.

Limits keep the work bounded: :data:`MAX_LENGTH` characters, :data:`MAX_DEPTH`
levels of nesting, constant exponents up to :data:`MAX_EXPONENT` in magnitude, and
every number, as written or computed from constants, within double precision
(finite, magnitude below about 1.8e308).
"""

from __future__ import annotations

import ast
import keyword
import math
from collections.abc import Callable

import sympy as sp

from drivetrain.errors import BondGraphError

__all__ = [
    "CONDITION_FUNCTIONS",
    "CONSTANTS",
    "FUNCTIONS",
    "MAX_DEPTH",
    "MAX_EXPONENT",
    "MAX_LENGTH",
    "name_problem",
    "parse_expression",
    "symbol",
]

MAX_LENGTH = 2000
"""Longest expression text [characters]."""

MAX_DEPTH = 50
"""Deepest nesting of calls, powers and signs (a long sum or product counts once)."""

MAX_EXPONENT = 1000
"""Largest magnitude of a constant exponent in ``a ** n``."""

# Exact integers and fractions beyond this many bits would be printed with more digits
# than Python converts, and cost time in every later operation; 1030 bits is just
# above the largest double (about 1.8e308).
_MAX_BITS = 1030


def symbol(name: str) -> sp.Symbol:
    """The engine's symbol for ``name``: every quantity in a bond graph is real."""
    return sp.Symbol(name, real=True)


def _heaviside(x: float, at_zero: float = 0.5) -> float:
    return 0.0 if x < 0 else 1.0 if x > 0 else at_zero


def _sign(x: float) -> float:
    return float((x > 0) - (x < 0))


def _log(x: float, base: float | None = None) -> float:
    return math.log(x) if base is None else math.log(x) / math.log(base)


def _sqrt(x: float) -> float:
    return math.sqrt(x)


def _add(a: float, b: float) -> float:
    return a + b


def _multiply(a: float, b: float) -> float:
    return a * b


def _divide(a: float, b: float) -> float:
    return a / b


def _power(a: float, b: float) -> float:
    return a**b


# name -> (sympy function, fewest arguments, most arguments or None, float function).
# The float function follows constant arguments in double precision, so that a
# constant that would overflow (exp(1000)) or is not real (sqrt(-1)) is refused
# before sympy works on it.
FUNCTIONS: dict[str, tuple[Callable, int, int | None, Callable]] = {
    "sin": (sp.sin, 1, 1, math.sin),
    "cos": (sp.cos, 1, 1, math.cos),
    "tan": (sp.tan, 1, 1, math.tan),
    "sinh": (sp.sinh, 1, 1, math.sinh),
    "cosh": (sp.cosh, 1, 1, math.cosh),
    "tanh": (sp.tanh, 1, 1, math.tanh),
    "atan": (sp.atan, 1, 1, math.atan),
    "atan2": (sp.atan2, 2, 2, math.atan2),
    "exp": (sp.exp, 1, 1, math.exp),
    "log": (sp.log, 1, 2, _log),
    "sqrt": (sp.sqrt, 1, 1, _sqrt),
    "Abs": (sp.Abs, 1, 1, abs),
    "sign": (sp.sign, 1, 1, _sign),
    "Min": (sp.Min, 1, None, lambda *x: min(x)),
    "Max": (sp.Max, 1, None, lambda *x: max(x)),
    "Heaviside": (sp.Heaviside, 1, 2, _heaviside),
}
"""Functions an expression may call, with their numbers of arguments."""

CONDITION_FUNCTIONS: dict[str, tuple[Callable, int, int | None]] = {
    "And": (sp.And, 1, None),
    "Or": (sp.Or, 1, None),
    "Not": (sp.Not, 1, 1),
}
"""Functions that combine the conditions of a ``Piecewise``."""

CONSTANTS: dict[str, tuple[sp.Expr, float]] = {"pi": (sp.pi, math.pi)}
"""Names that are constants; every other name is a parameter, state or input."""

# Names that read as numbers that are not finite; a parameter of that name would hide
# a mistake (value = "inf"), so they are refused.
_NOT_FINITE = {"nan", "inf", "infinity", "oo", "zoo"}

_COMPARISONS = {ast.Lt: sp.Lt, ast.LtE: sp.Le, ast.Gt: sp.Gt, ast.GtE: sp.Ge}

_ALLOWED = (
    "allowed: numbers, names, + - * / **, parentheses and the functions "
    + ", ".join([*FUNCTIONS, "Piecewise"])
)

# what a refused syntax node is called in a message, and what to write instead
_NODE_NAMES = {
    ast.Attribute: "attribute access",
    ast.Subscript: "subscript",
    ast.Lambda: "lambda",
    ast.IfExp: "conditional expression",
    ast.BoolOp: "'and'/'or'",
    ast.Compare: "comparison",
    ast.Tuple: "tuple",
    ast.List: "list",
    ast.Set: "set",
    ast.Dict: "dict",
    ast.ListComp: "comprehension",
    ast.SetComp: "comprehension",
    ast.DictComp: "comprehension",
    ast.GeneratorExp: "generator expression",
    ast.JoinedStr: "f-string",
    ast.FormattedValue: "f-string",
    ast.NamedExpr: "assignment expression",
    ast.Starred: "starred argument",
    ast.Await: "await",
    ast.Yield: "yield",
    ast.YieldFrom: "yield",
    ast.Slice: "slice",
}
_CONSTANT_NAMES = {str: "string", bytes: "bytes", complex: "complex number"}
_OPERATOR_NAMES = {
    ast.BitXor: "'^'",
    ast.FloorDiv: "'//'",
    ast.Mod: "'%'",
    ast.MatMult: "'@'",
    ast.BitAnd: "'&'",
    ast.BitOr: "'|'",
    ast.LShift: "'<<'",
    ast.RShift: "'>>'",
    ast.Invert: "'~'",
    ast.Not: "'not'",
}
_HINTS = {
    ast.IfExp: "use Piecewise",
    ast.BoolOp: "use And(...) or Or(...) in a Piecewise condition",
    ast.Compare: "comparisons are only allowed as Piecewise conditions",
    ast.BitXor: "use ** for a power",
    ast.Not: "use Not(...) in a Piecewise condition",
}


class _Parser:
    """Builds the sympy expression of one text; every node gives (expr, float or None).

    The float is the node's value in double precision when the node is a constant
    (no names), ``None`` otherwise.
    """

    def __init__(self, text: str, where: str):
        self.text = text
        self.where = where
        # ast positions are UTF-8 byte offsets on each line
        self.lines = [line.encode() for line in text.split("\n")]

    def segment(self, node: ast.AST) -> str:
        """The text of ``node`` as written (ast.get_source_segment re-splits every call)."""
        first, last = node.lineno - 1, node.end_lineno - 1
        if first == last:
            return self.lines[first][node.col_offset : node.end_col_offset].decode()
        parts = [self.lines[first][node.col_offset :]]
        parts += self.lines[first + 1 : last]
        parts.append(self.lines[last][: node.end_col_offset])
        return b"\n".join(parts).decode()

    # -- messages -----------------------------------------------------------------
    def _shown(self) -> str:
        text = self.text if len(self.text) <= 80 else self.text[:77] + "..."
        return repr(text)

    def _piece(self, node: ast.AST) -> str:
        piece = self.segment(node)
        piece = piece if len(piece) <= 40 else piece[:37] + "..."
        return repr(piece)

    def fail(self, problem: str) -> BondGraphError:
        return BondGraphError(f"{self.where}: expression {self._shown()}: {problem}")

    def refuse(self, node: ast.AST, what: str | None = None) -> BondGraphError:
        kind = type(node.op) if isinstance(node, ast.BinOp | ast.UnaryOp) else type(node)
        if what is None:
            what = _NODE_NAMES.get(kind, type(node).__name__)
            if isinstance(node, ast.Constant):
                what = _CONSTANT_NAMES.get(type(node.value), "constant")
            elif isinstance(node, ast.BinOp | ast.UnaryOp):
                what = "operator " + _OPERATOR_NAMES.get(kind, "?") + " in"
        hint = f" ({_HINTS[kind]})" if kind in _HINTS else ""
        return self.fail(f"{what} {self._piece(node)} is not allowed{hint}; {_ALLOWED}")

    def keywords(self, node: ast.Call) -> BondGraphError:
        return self.fail(
            f"keyword argument in {self._piece(node)} is not allowed; functions take "
            "positional arguments"
        )

    def not_finite(self, node: ast.AST, why: str) -> BondGraphError:
        return self.fail(f"{self._piece(node)} is not a finite real number ({why})")

    # -- numbers ------------------------------------------------------------------
    def checked(self, node: ast.AST, value) -> float:
        """A constant's float value, or an error if it is not a finite real."""
        if isinstance(value, complex):
            raise self.not_finite(node, "not real")
        if not math.isfinite(value):
            raise self.not_finite(node, "outside the double-precision range")
        return float(value)

    def constant(self, node: ast.AST, fn: Callable, *args: float) -> float:
        try:
            return self.checked(node, fn(*args))
        except ZeroDivisionError:
            raise self.not_finite(node, "division by zero") from None
        except OverflowError:
            raise self.not_finite(node, "outside the double-precision range") from None
        except ValueError:
            raise self.not_finite(node, "outside the function's domain") from None

    def bounded(self, node: ast.AST, expr: sp.Basic, value: float | None):
        """Check what sympy made of a node: numbers in range, constants known."""
        for atom in expr.atoms(sp.Number):
            if isinstance(atom, sp.Rational):
                if max(abs(atom.p).bit_length(), atom.q.bit_length()) > _MAX_BITS:
                    raise self.not_finite(node, "outside the double-precision range")
            elif atom.is_finite is not True:
                raise self.not_finite(node, "undefined or infinite")
            elif not math.isfinite(float(atom)):
                raise self.not_finite(node, "outside the double-precision range")
        if isinstance(expr, sp.Expr) and value is None and not expr.free_symbols:
            # names cancelled (x - x): the constant left must be a plain number, whose
            # value can be checked without sympy evaluating an arbitrary expression
            if not expr.is_Number:
                raise self.fail(
                    f"{self._piece(node)} reduces to a constant; write the constant instead"
                )
            value = self.checked(node, float(expr))
        return expr, value

    # -- expressions --------------------------------------------------------------
    def expr(self, node: ast.AST, depth: int) -> tuple[sp.Expr, float | None]:
        if depth > MAX_DEPTH:
            raise self.fail(f"nesting deeper than {MAX_DEPTH} levels")
        if isinstance(node, ast.Constant):
            return self.number(node)
        if isinstance(node, ast.Name):
            return self.name(node)
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add | ast.Sub):
            return self.chain(node, depth, additive=True)
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Mult | ast.Div):
            return self.chain(node, depth, additive=False)
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
            return self.power(node, depth)
        if isinstance(node, ast.BinOp):
            raise self.refuse(node)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.UAdd | ast.USub):
            arg, value = self.expr(node.operand, depth + 1)
            if isinstance(node.op, ast.UAdd):
                return arg, value
            return self.bounded(node, -arg, None if value is None else -value)
        if isinstance(node, ast.UnaryOp):
            raise self.refuse(node)
        if isinstance(node, ast.Call):
            return self.call(node, depth)
        raise self.refuse(node)

    def number(self, node: ast.Constant) -> tuple[sp.Expr, float]:
        value = node.value
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.refuse(node)
        try:
            as_float = float(value)
        except OverflowError:
            raise self.not_finite(node, "outside the double-precision range") from None
        self.checked(node, as_float)
        return (sp.Integer(value) if isinstance(value, int) else sp.Float(value)), as_float

    def name(self, node: ast.Name) -> tuple[sp.Expr, float | None]:
        # ast normalises identifiers (NFKC), so the text itself is checked
        written = self.segment(node)
        if written in CONSTANTS:
            return CONSTANTS[written]
        if written in FUNCTIONS or written in CONDITION_FUNCTIONS or written == "Piecewise":
            raise self.fail(f"function {written!r} is used without arguments")
        if written.lower() in _NOT_FINITE:
            raise self.not_finite(node, "a name reserved for a non-finite number")
        problem = name_problem(written)
        if problem:
            raise self.fail(f"name {written!r} is not allowed; {problem}")
        return symbol(written), None

    def chain(self, node: ast.BinOp, depth: int, *, additive: bool):
        """A sum (or product) of any length, walked without recursing into its spine."""
        whole = node
        ops = (ast.Add, ast.Sub) if additive else (ast.Mult, ast.Div)
        parts: list[tuple[ast.AST, bool]] = []  # (operand, subtracted or divided by)
        while isinstance(node, ast.BinOp) and isinstance(node.op, ops):
            parts.append((node.right, isinstance(node.op, ast.Sub | ast.Div)))
            node = node.left
        parts.append((node, False))
        terms: list[sp.Expr] = []
        # the constant part, as sympy will combine it: it must stay a finite double
        known: float | None = 0.0 if additive else 1.0
        all_known = True
        for operand, inverse in reversed(parts):
            term, value = self.expr(operand, depth + 1)
            if inverse and not additive and term == 0:
                raise self.not_finite(whole, "division by zero")
            if inverse:
                term = -term if additive else 1 / term
            terms.append(term)
            if value is None:
                all_known = False
            elif additive:
                known = self.constant(whole, _add, known, -value if inverse else value)
            else:
                known = self.constant(whole, _divide if inverse else _multiply, known, value)
        expr = sp.Add(*terms) if additive else sp.Mul(*terms)
        return self.bounded(whole, expr, known if all_known else None)

    def power(self, node: ast.BinOp, depth: int):
        base, b = self.expr(node.left, depth + 1)
        exponent, n = self.expr(node.right, depth + 1)
        if n is not None and abs(n) > MAX_EXPONENT:
            raise self.fail(
                f"exponent {self._piece(node.right)} is too large (at most {MAX_EXPONENT} "
                "in magnitude)"
            )
        value = None
        if b is not None and n is not None:
            value = self.constant(node, _power, b, n)
        if base == 0 and n is not None and n < 0:
            raise self.not_finite(node, "division by zero")
        return self.bounded(node, sp.Pow(base, exponent), value)

    def call(self, node: ast.Call, depth: int):
        if not isinstance(node.func, ast.Name):
            # the callee is itself refused: an attribute, a lambda, a call ...
            if isinstance(node.func, ast.Call | ast.Constant):
                raise self.refuse(node.func, "call of")
            raise self.refuse(node.func)
        name = node.func.id
        if node.keywords:
            raise self.keywords(node)
        if name == "Piecewise":
            return self.piecewise(node, depth)
        if name in CONDITION_FUNCTIONS:
            raise self.fail(f"{name!r} is only allowed in a Piecewise condition")
        if name not in FUNCTIONS:
            raise self.fail(f"{name!r} is not a known function; {_ALLOWED}")
        fn, lo, hi, as_float = FUNCTIONS[name]
        self.arity(node, name, lo, hi)
        args = [self.expr(a, depth + 1) for a in node.args]
        value = None
        if all(v is not None for _, v in args):
            value = self.constant(node, as_float, *(v for _, v in args))
        return self.bounded(node, self.build(node, fn, *(a for a, _ in args)), value)

    def arity(self, node: ast.Call, name: str, lo: int, hi: int | None) -> None:
        for arg in node.args:
            if isinstance(arg, ast.Starred):
                raise self.refuse(arg)
        n = len(node.args)
        if n < lo or (hi is not None and n > hi):
            want = f"{lo}" if lo == hi else f"{lo} or more" if hi is None else f"{lo} to {hi}"
            raise self.fail(f"{name} takes {want} argument(s), got {n}")

    def build(self, node: ast.AST, fn: Callable, *args):
        try:
            return fn(*args)
        except (TypeError, ValueError, ZeroDivisionError, ArithmeticError) as exc:
            # e.g. a comparison of a number that is not real
            raise self.fail(f"{self._piece(node)} cannot be formed ({exc})") from None

    # -- Piecewise and its conditions ---------------------------------------------------
    def piecewise(self, node: ast.Call, depth: int):
        self.arity(node, "Piecewise", 1, None)
        pairs = []
        values = {}
        for arg in node.args:
            if not (isinstance(arg, ast.Tuple) and len(arg.elts) == 2):
                raise self.fail(
                    f"Piecewise takes (expression, condition) pairs, got {self._piece(arg)}"
                )
            piece, value = self.expr(arg.elts[0], depth + 1)
            pairs.append((piece, self.condition(arg.elts[1], depth + 1)))
            if value is not None:
                values[piece] = value
        expr = self.build(node, sp.Piecewise, *pairs)
        return self.bounded(node, expr, values.get(expr))

    def condition(self, node: ast.AST, depth: int):
        if depth > MAX_DEPTH:
            raise self.fail(f"nesting deeper than {MAX_DEPTH} levels")
        if isinstance(node, ast.Constant) and isinstance(node.value, bool):
            return sp.true if node.value else sp.false
        if isinstance(node, ast.Compare):
            left, _ = self.expr(node.left, depth + 1)
            parts = []
            for op, right_node in zip(node.ops, node.comparators, strict=True):
                if type(op) not in _COMPARISONS:
                    raise self.fail(
                        f"comparison {self._piece(node)} is not allowed; conditions use "
                        "<, <=, > and >="
                    )
                right, _ = self.expr(right_node, depth + 1)
                parts.append(self.build(node, _COMPARISONS[type(op)], left, right))
                left = right
            return parts[0] if len(parts) == 1 else self.build(node, sp.And, *parts)
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id in CONDITION_FUNCTIONS
        ):
            if node.keywords:
                raise self.keywords(node)
            fn, lo, hi = CONDITION_FUNCTIONS[node.func.id]
            self.arity(node, node.func.id, lo, hi)
            args = [self.condition(a, depth + 1) for a in node.args]
            return self.build(node, fn, *args)
        raise self.fail(
            f"condition {self._piece(node)} is not allowed; a Piecewise condition is a "
            "comparison (<, <=, >, >=), And/Or/Not of conditions, or True"
        )


def name_problem(name: str) -> str | None:
    """Why ``name`` cannot be a parameter, input or state name; ``None`` if it can.

    A name is ASCII letters, digits and underscores and starts with a letter (names
    with a leading underscore are the engine's own placeholders); it is not a
    function, ``pi``, or a name that reads as a non-finite number (``nan``, ``inf``).
    """
    if not (name.isascii() and name.isidentifier()):
        return "names are ASCII letters, digits and underscores"
    if name.startswith("_"):
        return "names start with a letter (a leading underscore is reserved)"
    if name in FUNCTIONS or name in CONDITION_FUNCTIONS or name in ("Piecewise", *CONSTANTS):
        return "it is the name of a function or constant"
    if name.lower() in _NOT_FINITE:
        return "it is reserved for a non-finite number"
    if keyword.iskeyword(name):
        return "it is a reserved word"
    return None


def parse_expression(text: str | float | int | sp.Expr, *, where: str = "expression") -> sp.Expr:
    """Turn a number, an expression string or a sympy expression into a sympy expression.

    Strings are read by a parser that accepts only the grammar of the module
    docstring; no part of the text is evaluated as Python. Every name that is not
    a function or ``pi`` becomes a real :func:`symbol`, so parameter names such as
    ``I`` or ``E`` are parameters, not sympy's constants.

    Parameters
    ----------
    text : str, float, int or sympy.Expr
        The expression. A sympy expression is returned as it is.
    where : str
        Where the expression comes from (e.g. ``"element 'J'"``), for the message.

    Returns
    -------
    sympy.Expr

    Raises
    ------
    BondGraphError
        If the value is not a number or a string, the string does not parse, uses
        anything outside the grammar, exceeds a limit, or a number in it is not a
        finite real. The message names ``where`` and the offending piece.
    """
    if isinstance(text, sp.Basic):
        return text
    if isinstance(text, bool) or not isinstance(text, int | float | str):
        raise BondGraphError(
            f"{where}: expected a number or an expression string, got {_short(text)} "
            f"({type(text).__name__})"
        )
    if isinstance(text, int | float):
        if isinstance(text, float) and not math.isfinite(text):
            raise BondGraphError(f"{where}: value must be a finite real number, got {text!r}")
        try:
            as_float = float(text)
        except OverflowError:
            as_float = math.inf
        if not math.isfinite(as_float):
            raise BondGraphError(
                f"{where}: {_short(text)} is not a finite real number (outside the "
                "double-precision range)"
            )
        return sp.Integer(text) if isinstance(text, int) else sp.Float(text)
    if len(text) > MAX_LENGTH:
        raise BondGraphError(
            f"{where}: expression of {len(text)} characters is too long "
            f"(at most {MAX_LENGTH})"
        )
    source = text.strip().replace("\r\n", "\n").replace("\r", "\n")
    if not source:
        raise BondGraphError(f"{where}: expression {text!r} is empty")
    parser = _Parser(source, where)
    try:
        tree = ast.parse(source, mode="eval")
    except SyntaxError as exc:
        raise parser.fail(f"cannot parse ({exc.msg}, column {exc.offset})") from None
    except (ValueError, MemoryError, RecursionError) as exc:
        raise parser.fail(f"cannot parse ({type(exc).__name__})") from None
    expr, _ = parser.expr(tree.body, 0)
    if expr.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
        raise parser.fail("the expression is not finite (division by zero or undefined)")
    return expr


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
