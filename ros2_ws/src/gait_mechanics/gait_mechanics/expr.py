"""
Parse user-written gait expressions with a whitelist grammar.

The grammar (precedence climbing, lowest first)::

    expr   := term (('+' | '-') term)*
    term   := unary (('*' | '/') unary)*
    unary  := ('-' | '+') unary | power
    power  := atom (('^' | '**') unary)?          right associative: 2^3^2 = 2^(3^2)
    atom   := NUMBER | NAME | FUNC '(' expr (',' expr)* ')' | '(' expr ')'

NUMBER is ``1``, ``2.5``, ``.5``, ``1e-3``; NAME is ``t``, ``pi``, ``e`` or one of the
allowed parameter names; FUNC is one of :data:`FUNCTIONS`. Nothing else is accepted: the text
is never handed to ``eval``, ``exec``, ``sympify`` or ``parse_expr``. The parser builds its own
small tree (:class:`Node`, each node remembering its span in the text) and converts it to a
sympy expression from whitelisted constructors only, so that first and second time derivatives
are exact. Every error is an :class:`ExpressionError` whose message quotes the expression and
puts a caret under the offending position.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
import itertools
import math

import numpy as np
import sympy as sp

from gait_mechanics.errors import GaitError

__all__ = [
    'FUNCTIONS',
    'CompiledExpression',
    'ExpressionError',
    'Node',
    'T',
    'compile_expression',
    'parse',
    'to_sympy',
]

#: The time symbol of every gait expression (real).
T = sp.Symbol('t', real=True)

#: Whitelisted functions: name -> (arity, sympy constructor, numpy function).
FUNCTIONS: dict[str, tuple[int, Callable[..., sp.Expr], Callable[..., np.ndarray]]] = {
    'sin': (1, sp.sin, np.sin),
    'cos': (1, sp.cos, np.cos),
    'tan': (1, sp.tan, np.tan),
    'asin': (1, sp.asin, np.arcsin),
    'acos': (1, sp.acos, np.arccos),
    'atan': (1, sp.atan, np.arctan),
    'atan2': (2, sp.atan2, np.arctan2),
    'sinh': (1, sp.sinh, np.sinh),
    'cosh': (1, sp.cosh, np.cosh),
    'tanh': (1, sp.tanh, np.tanh),
    'exp': (1, sp.exp, np.exp),
    'log': (1, sp.log, np.log),
    'sqrt': (1, sp.sqrt, np.sqrt),
    'abs': (1, sp.Abs, np.abs),
    'sign': (1, sp.sign, np.sign),
}

_CONSTANTS: dict[str, tuple[sp.Expr, float]] = {'pi': (sp.pi, math.pi), 'e': (sp.E, math.e)}
_MAX_LENGTH = 2000
#: Deepest nesting: each parenthesis, function call, sign and exponent opens a level.
_MAX_DEPTH = 100
#: Characters of the expression an error message shows (a window around the position).
_SHOW = 72
_ORDER_LABEL = ('value', 'first time derivative', 'second time derivative')
#: Samples per check interval of the pole search, and how much higher than 1e-7 away a
#: maximum of |f| is at a pole (at a smooth peak: about as high).
_POLE_SAMPLES = 4097
_POLE_GROWTH = 1e3
#: Largest first and second time derivative (sympy tree nodes) an expression may have: the
#: library's largest has about 100; the second derivative grows like the cube of the
#: nesting depth, and differentiating and compiling a huge one takes minutes.
_MAX_NODES = (1_000, 10_000)


def _window(text: str, position: int) -> tuple[str, int]:
    """Return the part of ``text`` a message shows around ``position``, and its caret column."""
    if len(text) <= _SHOW:
        return text, position
    lo = max(0, min(position - _SHOW // 2, len(text) - _SHOW))
    shown, column = text[lo:lo + _SHOW], position - lo
    if lo > 0:
        shown, column = '...' + shown, column + 3
    if lo + _SHOW < len(text):
        shown += '...'
    return shown, column


def _quote(text: str) -> str:
    """Return ``text`` quoted for a message, elided when long (with its length)."""
    if len(text) <= _SHOW:
        return repr(text)
    return f'{text[:_SHOW // 2]!r}... ({len(text)} characters)'


class ExpressionError(GaitError):
    """A gait expression that is not in the whitelist grammar or does not evaluate."""

    def __init__(self, message: str, text: str, position: int) -> None:
        """
        Build the error with a caret under ``position`` of ``text``.

        :param message: what is wrong (one sentence, no trailing period).
        :param text: the expression as given.
        :param position: 0-based character offset of the offending token.
        """
        self.text = text
        self.position = max(0, min(position, len(text)))
        shown, column = _window(text.replace('\n', ' ').replace('\t', ' '), self.position)
        super().__init__(
            f'{message} at position {self.position} of expression {_quote(text)}.\n'
            f'    {shown}\n    {" " * column}^')


@dataclass(frozen=True)
class Node:
    """
    One node of the parsed expression tree.

    :param kind: 'num', 'name', 'neg', '+', '-', '*', '/', '^' or 'call'.
    :param value: the number (a Fraction), the name, or the function name.
    :param args: child nodes.
    :param start: first character of the node in the text.
    :param end: one past its last character.
    """

    kind: str
    value: object
    args: tuple[Node, ...]
    start: int
    end: int


@dataclass(frozen=True)
class _Token:
    kind: str  # 'num', 'name', 'op', 'end'
    text: str
    pos: int


def _tokenize(text: str) -> list[_Token]:
    tokens: list[_Token] = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c in ' \t\n\r':
            i += 1
            continue
        if c.isdigit() or (c == '.' and i + 1 < n and text[i + 1].isdigit()):
            j = i
            while j < n and text[j].isdigit():
                j += 1
            if j < n and text[j] == '.':
                j += 1
                while j < n and text[j].isdigit():
                    j += 1
            if j < n and text[j] in 'eE':
                k = j + 1
                if k < n and text[k] in '+-':
                    k += 1
                if k < n and text[k].isdigit():
                    while k < n and text[k].isdigit():
                        k += 1
                    j = k
            tokens.append(_Token('num', text[i:j], i))
            i = j
            continue
        if c.isascii() and (c.isalpha() or c == '_'):
            j = i
            while j < n and text[j].isascii() and (text[j].isalnum() or text[j] == '_'):
                j += 1
            tokens.append(_Token('name', text[i:j], i))
            i = j
            continue
        if text.startswith('**', i):
            tokens.append(_Token('op', '^', i))
            i += 2
            continue
        if c in '+-*/^(),':
            tokens.append(_Token('op', c, i))
            i += 1
            continue
        raise ExpressionError(f'unexpected character {c!r}', text, i)
    tokens.append(_Token('end', '', n))
    return tokens


class _Parser:
    def __init__(self, text: str, names: frozenset[str]) -> None:
        self.text = text
        self.names = names
        self.tokens = _tokenize(text)
        self.i = 0
        self.depth = 0

    def peek(self) -> _Token:
        return self.tokens[self.i]

    def take(self) -> _Token:
        tok = self.tokens[self.i]
        self.i += 1
        return tok

    def fail(self, message: str, tok: _Token | None = None) -> ExpressionError:
        tok = tok or self.peek()
        return ExpressionError(message, self.text, tok.pos)

    def expect(self, op: str) -> _Token:
        tok = self.peek()
        if tok.kind != 'op' or tok.text != op:
            found = 'end of expression' if tok.kind == 'end' else repr(tok.text)
            raise self.fail(f'expected {op!r} but found {found}')
        return self.take()

    def parse(self) -> Node:
        if self.peek().kind == 'end':
            raise self.fail('empty expression')
        node = self.expr()
        tok = self.peek()
        if tok.kind != 'end':
            if tok.kind in ('num', 'name') or (tok.kind == 'op' and tok.text == '('):
                raise self.fail(f'missing operator before {tok.text!r}', tok)
            raise self.fail(f'unexpected {tok.text!r}', tok)
        return node

    def enter(self, tok: _Token) -> None:
        """Open a nesting level at ``tok`` (a parenthesis, function call, sign or exponent)."""
        self.depth += 1
        if self.depth > _MAX_DEPTH:
            raise self.fail(f'expression nested too deep: level {self.depth} opens here, the '
                            f'limit is {_MAX_DEPTH} levels (each parenthesis, function call, '
                            'sign and exponent opens one)', tok)

    def expr(self) -> Node:
        node = self.term()
        while self.peek().kind == 'op' and self.peek().text in '+-':
            op = self.take().text
            rhs = self.term()
            node = Node(op, None, (node, rhs), node.start, rhs.end)
        return node

    def term(self) -> Node:
        node = self.unary()
        while self.peek().kind == 'op' and self.peek().text in '*/':
            op = self.take().text
            rhs = self.unary()
            node = Node(op, None, (node, rhs), node.start, rhs.end)
        return node

    def unary(self) -> Node:
        tok = self.peek()
        if tok.kind == 'op' and tok.text in '+-':
            self.take()
            self.enter(tok)
            arg = self.unary()
            self.depth -= 1
            if tok.text == '+':
                return Node(arg.kind, arg.value, arg.args, tok.pos, arg.end)
            return Node('neg', None, (arg,), tok.pos, arg.end)
        return self.power()

    def power(self) -> Node:
        base = self.atom()
        tok = self.peek()
        if tok.kind == 'op' and tok.text == '^':
            self.take()
            self.enter(tok)
            exponent = self.unary()
            self.depth -= 1
            return Node('^', None, (base, exponent), base.start, exponent.end)
        return base

    def atom(self) -> Node:
        tok = self.take()
        if tok.kind == 'num':
            try:
                approx = float(tok.text)
            except (ValueError, OverflowError):
                raise self.fail(f'malformed number {tok.text!r}', tok) from None
            mantissa = tok.text.lower().split('e')[0].strip('0.')
            if not math.isfinite(approx) or (mantissa and approx == 0.0) or len(tok.text) > 40:
                raise self.fail(f'number {tok.text!r} out of range', tok)
            value = Fraction(tok.text)
            return Node('num', value, (), tok.pos, tok.pos + len(tok.text))
        if tok.kind == 'name':
            name = tok.text
            if name in FUNCTIONS:
                return self.call(tok)
            if name == 't' or name in _CONSTANTS or name in self.names:
                nxt = self.peek()
                if nxt.kind == 'op' and nxt.text == '(':
                    raise self.fail(f'{name!r} is not a function', tok)
                return Node('name', name, (), tok.pos, tok.pos + len(name))
            allowed = ', '.join(sorted({'t', *(_CONSTANTS), *self.names, *FUNCTIONS}))
            raise self.fail(f'unknown name {name!r} (allowed: {allowed})', tok)
        if tok.kind == 'op' and tok.text == '(':
            self.enter(tok)
            inner = self.expr()
            self.depth -= 1
            close = self.expect(')')
            return Node(inner.kind, inner.value, inner.args, tok.pos, close.pos + 1)
        if tok.kind == 'end':
            raise self.fail('unexpected end of expression', tok)
        raise self.fail(f'unexpected {tok.text!r}', tok)

    def call(self, name_tok: _Token) -> Node:
        arity = FUNCTIONS[name_tok.text][0]
        nxt = self.peek()
        if nxt.kind != 'op' or nxt.text != '(':
            raise self.fail(f'function {name_tok.text!r} needs an argument list "(...)"', nxt)
        self.take()
        self.enter(name_tok)
        args = [self.expr()]
        while self.peek().kind == 'op' and self.peek().text == ',':
            self.take()
            args.append(self.expr())
        self.depth -= 1
        close = self.expect(')')
        if len(args) != arity:
            raise ExpressionError(
                f'function {name_tok.text!r} takes {arity} argument(s), got {len(args)}',
                self.text, name_tok.pos)
        return Node('call', name_tok.text, tuple(args), name_tok.pos, close.pos + 1)


def parse(text: str, names: Sequence[str] = ()) -> Node:
    """
    Parse ``text`` into a :class:`Node` tree.

    :param text: the expression, e.g. ``'pi/4*(2*sin(t) + sin(2*t))'``.
    :param names: parameter names allowed besides ``t``, ``pi`` and ``e``.
    :returns: the tree.
    :raises ExpressionError: on any character, token or construct outside the grammar.
    """
    if not isinstance(text, str):
        raise ExpressionError(f'expression must be a string, got {type(text).__name__}', '', 0)
    if len(text) > _MAX_LENGTH:
        raise ExpressionError(f'expression too long: {len(text)} characters, the limit is '
                              f'{_MAX_LENGTH}, exceeded', text, _MAX_LENGTH)
    bad = [n for n in names if n in FUNCTIONS or n in _CONSTANTS or n == 't']
    if bad:
        raise GaitError(f'parameter name {bad[0]!r} clashes with a reserved name.')
    return _Parser(text, frozenset(names)).parse()


def to_sympy(node: Node, symbols: Mapping[str, sp.Expr] | None = None) -> sp.Expr:
    """
    Convert a parsed tree into a sympy expression from whitelisted constructors only.

    :param node: the tree from :func:`parse`.
    :param symbols: what each parameter name stands for (a number or a sympy symbol);
        names missing here become real sympy symbols.
    :returns: the sympy expression in the symbol :data:`T`.
    """
    symbols = dict(symbols or {})

    def conv(n: Node) -> sp.Expr:
        if n.kind == 'num':
            frac = n.value
            assert isinstance(frac, Fraction)
            return sp.Rational(frac.numerator, frac.denominator)
        if n.kind == 'name':
            name = str(n.value)
            if name == 't':
                return T
            if name in _CONSTANTS:
                return _CONSTANTS[name][0]
            if name not in symbols:
                symbols[name] = sp.Symbol(name, real=True)
            return symbols[name]
        args = [conv(a) for a in n.args]
        if n.kind == 'neg':
            return -args[0]
        if n.kind == '+':
            return args[0] + args[1]
        if n.kind == '-':
            return args[0] - args[1]
        if n.kind == '*':
            return args[0] * args[1]
        if n.kind == '/':
            return args[0] / args[1]
        if n.kind == '^':
            return args[0] ** args[1]
        return FUNCTIONS[str(n.value)][1](*args)

    return conv(node)


def _eval_node(node: Node, t: np.ndarray, values: Mapping[str, float]) -> np.ndarray:
    """Evaluate the tree with numpy (used to locate the first non-finite sub-expression)."""
    if node.kind == 'num':
        frac = node.value
        assert isinstance(frac, Fraction)
        return np.full_like(t, float(frac))
    if node.kind == 'name':
        name = str(node.value)
        if name == 't':
            return t
        if name in _CONSTANTS:
            return np.full_like(t, _CONSTANTS[name][1])
        return np.full_like(t, float(values[name]))
    args = [_eval_node(a, t, values) for a in node.args]
    with np.errstate(all='ignore'):
        if node.kind == 'neg':
            return -args[0]
        if node.kind == '+':
            return args[0] + args[1]
        if node.kind == '-':
            return args[0] - args[1]
        if node.kind == '*':
            return args[0] * args[1]
        if node.kind == '/':
            return args[0] / args[1]
        if node.kind == '^':
            return np.power(args[0], args[1])
        return FUNCTIONS[str(node.value)][2](*args)


def _first_nonfinite(node: Node, t: np.ndarray, values: Mapping[str, float]) -> Node | None:
    """Return the innermost node that turns finite arguments into a non-finite value."""
    for child in node.args:
        found = _first_nonfinite(child, t, values)
        if found is not None:
            return found
    with np.errstate(all='ignore'):
        value = _eval_node(node, t, values)
    if not np.all(np.isfinite(value)):
        return node
    return None


def _pole(fn: Callable[[np.ndarray], np.ndarray], lo: float, hi: float) -> float | None:
    """
    Return a time in [lo, hi] where ``|fn|`` grows without bound (a pole), or None.

    Finite samples do not show a pole between them (``tan(t)`` is finite at every float), so
    ``|fn|`` is sampled densely and, around each local maximum, a grid search zooms in to the
    float resolution of t (17 points per bracket, 8 times narrower each step). A maximum more
    than ``_POLE_GROWTH`` times above ``|fn|`` 1e-7 away from it, and that much above the
    typical sample, is a pole; at a smooth peak (however narrow) the two are alike.
    """
    t = np.linspace(lo, hi, _POLE_SAMPLES)
    with np.errstate(all='ignore'):
        v = np.abs(fn(t))
    if not np.all(np.isfinite(v)):
        return float(t[np.flatnonzero(~np.isfinite(v))[0]])
    n = t.size
    up = np.concatenate([[True], v[1:] > v[:-1]])
    down = np.concatenate([v[:-1] >= v[1:], [True]])
    peaks = np.flatnonzero(up & down)
    if n < 3 or not peaks.size:
        return None
    a, b = t[np.maximum(peaks - 1, 0)], t[np.minimum(peaks + 1, n - 1)]
    best = v[peaks]
    rows = np.arange(peaks.size)
    k = 17  # points per bracket and step: each step shrinks the brackets 8 times
    for _ in range(24):
        grid = a[:, None] + (b - a)[:, None] * np.linspace(0.0, 1.0, k)[None, :]
        with np.errstate(all='ignore'):
            f = np.abs(fn(grid.ravel())).reshape(grid.shape)
        if not np.all(np.isfinite(f)):
            return float(grid.ravel()[np.flatnonzero(~np.isfinite(f.ravel()))[0]])
        j = np.argmax(f, axis=1)
        best = f[rows, j]
        top = grid[rows, j]
        a, b = grid[rows, np.maximum(j - 1, 0)], grid[rows, np.minimum(j + 1, k - 1)]
        if np.all(b - a <= 4.0 * np.spacing(1.0 + np.abs(a))):
            break
    # How much higher the maximum is than |fn| 1e-7 away from it.
    step = 1e-7 * (1.0 + np.abs(top))
    with np.errstate(all='ignore'):
        near = np.maximum(np.abs(fn(top - step)), np.abs(fn(top + step)))
        growth = best / np.maximum(near, np.finfo(float).tiny)
    # Growing, and far above the typical sample: rounding noise near a zero also "grows"
    # (the sample grid may hold the float nearest to the pole, so not above every sample).
    large = (best > _POLE_GROWTH * float(np.median(v))) & (best > 1e-6 * float(np.max(v)))
    hits = np.flatnonzero((growth > _POLE_GROWTH) & large)
    return None if not hits.size else float(top[hits[0]])


def _strip_delta(expr: sp.Expr) -> sp.Expr:
    """Drop the DiracDelta terms sympy produces when differentiating ``sign``/``abs``."""
    return expr.replace(lambda e: isinstance(e, sp.DiracDelta), lambda e: sp.Integer(0))


def _derivative(expr: sp.Expr, order: int, text: str) -> sp.Expr:
    """
    Return d expr/dt (the ``order``-th time derivative of the gait expression ``text``).

    :raises ExpressionError: when sympy cannot differentiate it, or the result has more than
        ``_MAX_NODES[order - 1]`` nodes (counted only up to the limit).
    """
    try:
        out = _strip_delta(sp.diff(expr, T))
    except (ArithmeticError, ValueError, TypeError, RecursionError) as exc:
        raise ExpressionError(f'cannot differentiate ({str(exc)[:_SHOW]})', text, 0) from None
    limit = _MAX_NODES[order - 1]
    nodes = sum(1 for _ in itertools.islice(sp.preorder_traversal(out), limit + 1))
    if nodes > limit:
        raise ExpressionError(f'expression too complex: its {_ORDER_LABEL[order]} has more '
                              f'than {limit} terms (nodes), the limit', text, 0)
    return out


@dataclass(frozen=True)
class CompiledExpression:
    """
    A parsed expression in t with its exact first and second time derivatives.

    :param text: the expression as written.
    :param tree: the parse tree.
    :param expr: the sympy expression (parameters substituted by their values).
    :param derivatives: ``(expr, d expr/dt, d^2 expr/dt^2)`` as sympy expressions.
    """

    text: str
    tree: Node
    expr: sp.Expr
    derivatives: tuple[sp.Expr, sp.Expr, sp.Expr]
    _funcs: tuple[Callable[[np.ndarray], np.ndarray], ...]

    def __call__(self, t: np.ndarray | float, order: int = 0) -> np.ndarray:
        """
        Evaluate the expression (``order`` 0) or its first/second time derivative.

        :param t: times, any shape.
        :param order: 0, 1 or 2.
        :returns: an array of the shape of ``t``.
        """
        tt = np.asarray(t, dtype=float)
        with np.errstate(all='ignore'):
            out = self._funcs[order](tt)
        return np.broadcast_to(np.asarray(out, dtype=float), tt.shape).copy()


def _lambdify(expr: sp.Expr) -> Callable[[np.ndarray], np.ndarray]:
    # lambdify prints a sympy tree (built above from whitelisted constructors) to numpy code;
    # no user text reaches it.
    return sp.lambdify(T, expr, modules='numpy')


def compile_expression(text: str, values: Mapping[str, float] | None = None,
                       check_times: np.ndarray | None = None) -> CompiledExpression:
    """
    Parse, check and compile one gait expression in t.

    :param text: the expression.
    :param values: parameter name -> value; these names are allowed in the text.
    :param check_times: times at which the expression and its derivatives must be finite
        (default: 257 points of one cycle, [0, 2*pi]).
    :returns: the compiled expression.
    :raises ExpressionError: on a syntax error, unknown name, a non-finite value or a pole (an
        unbounded value or derivative between the check times), with a caret at the offending
        position.
    """
    values = dict(values or {})
    for name, value in values.items():
        if not math.isfinite(float(value)):
            raise GaitError(f'parameter {name!r} must be finite, got {value!r}.')
    tree = parse(text, tuple(values))
    times = np.linspace(0.0, 2.0 * math.pi, 257) if check_times is None \
        else np.asarray(check_times, dtype=float)
    # Numeric check first: it locates the offending node and guards sympy against exact
    # arithmetic on absurd numbers (such as 9^9^9).
    bad = _first_nonfinite(tree, times, values)
    if bad is not None:
        with np.errstate(all='ignore'):
            vals = _eval_node(bad, times, values)
        k = int(np.flatnonzero(~np.isfinite(vals))[0])
        raise ExpressionError(f'non-finite value at t = {times[k]:.6g}', text, bad.start)
    try:
        expr = to_sympy(tree, {k: sp.Float(float(v)) for k, v in values.items()})
    except (ArithmeticError, ValueError, TypeError, RecursionError) as exc:
        raise ExpressionError(f'cannot differentiate ({str(exc)[:_SHOW]})', text, 0) from None
    d1 = _derivative(expr, 1, text)
    d2 = _derivative(d1, 2, text)
    for order, e in enumerate((expr, d1, d2)):
        if e.has(sp.zoo, sp.nan, sp.oo, -sp.oo):
            form = str(e)
            form = form if len(form) <= _SHOW else form[:_SHOW] + '...'
            raise ExpressionError(
                f'{_ORDER_LABEL[order]} is not finite (simplifies to {form})', text, 0)
    funcs = tuple(_lambdify(e) for e in (expr, d1, d2))
    compiled = CompiledExpression(text, tree, expr, (expr, d1, d2), funcs)
    for order in (0, 1, 2):
        vals = compiled(times, order)
        if not np.all(np.isfinite(vals)):
            k = int(np.flatnonzero(~np.isfinite(vals))[0])
            raise ExpressionError(
                f'{_ORDER_LABEL[order]} is not finite at t = {times[k]:.6g}', text, 0)
    if times.size > 1:
        lo, hi = float(np.min(times)), float(np.max(times))
        for order in (0, 1, 2):
            where = _pole(lambda tt, k=order: compiled(tt, k), lo, hi)
            if where is not None:
                raise ExpressionError(f'{_ORDER_LABEL[order]} is unbounded near t = {where:.6g} '
                                      '(a pole)', text, 0)
    return compiled
