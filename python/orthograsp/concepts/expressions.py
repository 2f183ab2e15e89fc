"""A small, safe arithmetic evaluator for concept files.

Numeric fields of a concept file may be written as strings such as
``"L_T_mm - B_T_mm"`` or ``"lerp(12.5, 9.5, 25 / 55) + 2"``. They are parsed with
:mod:`ast` and evaluated by walking the tree: only numbers, names of parameters,
``+ - * / // % **``, unary ``+ -``, comparisons (``< <= > >= == !=``, chained),
``and``/``or``/``not``, conditional expressions ``a if cond else b`` and calls of the
functions in :data:`FUNCTIONS` are allowed. Attribute access, subscripts, lambdas,
comprehensions, keyword arguments and every other construct are rejected, so an
expression can never run arbitrary code.
"""
from __future__ import annotations

import ast
import functools
import math
import operator
import threading
from typing import Callable, Dict, Mapping

__all__ = ["ExpressionError", "FUNCTIONS", "CONSTANTS", "evaluate", "check_identifier"]


class ExpressionError(ValueError):
    """An expression is malformed, uses something not allowed, or cannot be evaluated."""


def _lerp(a: float, b: float, t: float) -> float:
    return a + (b - a) * t


def _clamp(x: float, lo: float, hi: float) -> float:
    return min(max(x, lo), hi)


FUNCTIONS: Dict[str, Callable[..., float]] = {
    "sqrt": math.sqrt, "exp": math.exp, "log": math.log, "log10": math.log10,
    "sin": math.sin, "cos": math.cos, "tan": math.tan,
    "asin": math.asin, "acos": math.acos, "atan": math.atan, "atan2": math.atan2,
    "hypot": math.hypot, "radians": math.radians, "degrees": math.degrees,
    "abs": abs, "min": min, "max": max, "floor": math.floor, "ceil": math.ceil,
    "lerp": _lerp, "clamp": _clamp,
}
CONSTANTS: Dict[str, float] = {"pi": math.pi, "e": math.e, "inf": math.inf}

_BINARY = {
    ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
    ast.Div: operator.truediv, ast.FloorDiv: operator.floordiv, ast.Mod: operator.mod,
    ast.Pow: operator.pow,
}
_UNARY = {ast.UAdd: operator.pos, ast.USub: operator.neg, ast.Not: operator.not_}
_COMPARE = {
    ast.Lt: operator.lt, ast.LtE: operator.le, ast.Gt: operator.gt, ast.GtE: operator.ge,
    ast.Eq: operator.eq, ast.NotEq: operator.ne,
}
_MAX_LENGTH = 500


def check_identifier(name: str) -> bool:
    """True when ``name`` can be used as a parameter name in expressions."""
    return name.isidentifier() and name not in FUNCTIONS and name not in CONSTANTS and not name.startswith("_")


# CPython 3.11's ast.parse is not thread-safe ("AST constructor recursion depth mismatch"
# when a study builds cases on several threads): parse under a lock, and only once per
# text (the trees are only read afterwards).
_PARSE_LOCK = threading.Lock()


def _parse(text: str) -> ast.Expression:
    if not isinstance(text, str):
        raise ExpressionError(f"expected an expression string, got {type(text).__name__}")
    if len(text) > _MAX_LENGTH:
        raise ExpressionError(f"expression longer than {_MAX_LENGTH} characters")
    return _parse_cached(text.strip())


@functools.lru_cache(maxsize=4096)
def _parse_cached(text: str) -> ast.Expression:
    try:
        with _PARSE_LOCK:
            return ast.parse(text, mode="eval")
    except SyntaxError as exc:
        raise ExpressionError(f"cannot parse expression {text!r}: {exc.msg}") from None


def evaluate(text: str, variables: Mapping[str, float]) -> float:
    """Evaluate ``text`` with ``variables``; returns a float (booleans become 0.0/1.0)."""
    tree = _parse(text)

    def ev(node: ast.AST):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
                raise ExpressionError(f"only numbers are allowed as literals, not {node.value!r}")
            return node.value
        if isinstance(node, ast.Name):
            if node.id in variables:
                return variables[node.id]
            if node.id in CONSTANTS:
                return CONSTANTS[node.id]
            if node.id in FUNCTIONS:
                raise ExpressionError(f"function '{node.id}' used without a call")
            raise ExpressionError(f"unknown name '{node.id}'")
        if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
            left, right = ev(node.left), ev(node.right)
            if isinstance(node.op, ast.Pow) and abs(right) > 64:
                raise ExpressionError("exponent too large (|exponent| > 64)")
            return _BINARY[type(node.op)](left, right)
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.BitXor):
            raise ExpressionError("'^' is not allowed: write powers as '**'")
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
            return _UNARY[type(node.op)](ev(node.operand))
        if isinstance(node, ast.BoolOp):
            values = [ev(v) for v in node.values]
            return all(values) if isinstance(node.op, ast.And) else any(values)
        if isinstance(node, ast.Compare):
            left = ev(node.left)
            for op, comparator in zip(node.ops, node.comparators):
                if type(op) not in _COMPARE:
                    raise ExpressionError("only < <= > >= == != comparisons are allowed")
                right = ev(comparator)
                if not _COMPARE[type(op)](left, right):
                    return False
                left = right
            return True
        if isinstance(node, ast.IfExp):
            return ev(node.body) if ev(node.test) else ev(node.orelse)
        if isinstance(node, ast.Call):
            if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
                what = node.func.id if isinstance(node.func, ast.Name) else "this callee"
                raise ExpressionError(f"calling '{what}' is not allowed (allowed: {', '.join(sorted(FUNCTIONS))})")
            if node.keywords:
                raise ExpressionError("keyword arguments are not allowed")
            args = [ev(a) for a in node.args]
            return FUNCTIONS[node.func.id](*args)
        raise ExpressionError(f"'{type(node).__name__}' is not allowed in expressions")

    try:
        value = ev(tree)
    except ExpressionError:
        raise
    except (ArithmeticError, ValueError, TypeError) as exc:
        raise ExpressionError(f"cannot evaluate {text!r}: {exc}") from None
    if isinstance(value, bool):
        return 1.0 if value else 0.0
    value = float(value)
    return value
