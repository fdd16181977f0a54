"""Arithmetic on named parameters, for robot files: ``com = "r / 2"``.

Only numbers, parameter names, ``+ - * / **`` and parentheses are allowed; the expression is
parsed with Python's ``ast`` and evaluated by walking the tree (no ``eval``).
"""

import ast
import math
import operator

OPERATORS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
             ast.Pow: operator.pow}


class ExpressionError(ValueError):
    """An expression that is not plain arithmetic on known parameters."""


def evaluate(value, parameters, where):
    """``value`` (a number, or a string of arithmetic on ``parameters``) as a finite float."""
    if isinstance(value, bool):
        raise ExpressionError(f"{where}: expected a number or an expression, got {value!r}")
    if isinstance(value, (int, float)):
        result = float(value)
    elif isinstance(value, str):
        shown = value if len(value) <= 60 else value[:57] + "..."
        try:
            tree = ast.parse(value.strip(), mode="eval")
            result = _walk(tree.body, parameters, where, shown)
        except SyntaxError:
            raise ExpressionError(f"{where}: {shown!r} is not an arithmetic expression") from None
        except (RecursionError, MemoryError):
            raise ExpressionError(f"{where}: the expression ({len(value):,} characters) is nested too deeply to "
                                  "evaluate; give the value, or name its parts as parameters") from None
    else:
        raise ExpressionError(f"{where}: expected a number or an expression, got {value!r}")
    if not math.isfinite(result):
        raise ExpressionError(f"{where}: {value!r} is not finite")
    return result


def _walk(node, parameters, where, text):
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
        return float(node.value)
    if isinstance(node, ast.Name):
        if node.id not in parameters:
            raise ExpressionError(f"{where}: unknown parameter {node.id!r} in {text!r}; "
                                  f"known: {', '.join(parameters) or 'none'}")
        return float(parameters[node.id])
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        v = _walk(node.operand, parameters, where, text)
        return -v if isinstance(node.op, ast.USub) else v
    if isinstance(node, ast.BinOp) and type(node.op) in OPERATORS:
        a, b = _walk(node.left, parameters, where, text), _walk(node.right, parameters, where, text)
        try:
            result = OPERATORS[type(node.op)](a, b)
        except (ZeroDivisionError, OverflowError):
            raise ExpressionError(f"{where}: {text!r} cannot be evaluated with these parameters") from None
        if isinstance(result, complex):
            raise ExpressionError(f"{where}: {text!r} is not a real number with these parameters (a negative "
                                  "number to a fractional power)")
        return result
    raise ExpressionError(f"{where}: {text!r} may use only numbers, parameter names, + - * / ** and parentheses")
