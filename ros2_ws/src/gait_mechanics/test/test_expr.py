"""Tests of the whitelist expression parser (gait_mechanics.expr)."""

from __future__ import annotations

import math

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from gait_mechanics.errors import GaitError
from gait_mechanics.expr import compile_expression, ExpressionError, FUNCTIONS, parse

T = np.linspace(0.0, 2.0 * math.pi, 41)


@pytest.mark.parametrize(('text', 'expected'), [
    ('1', lambda t: np.ones_like(t)),
    ('2.5*t', lambda t: 2.5 * t),
    ('1e-3 + t', lambda t: 1e-3 + t),
    ('.5*t', lambda t: 0.5 * t),
    ('-t^2', lambda t: -(t ** 2)),
    ('2^3^2 + 0*t', lambda t: 512.0 + 0 * t),
    ('t**2/2', lambda t: t ** 2 / 2),
    ('pi/4*(2*sin(t) + sin(2*t))', lambda t: np.pi / 4 * (2 * np.sin(t) + np.sin(2 * t))),
    ('atan2(sin(t), cos(t) + 2)', lambda t: np.arctan2(np.sin(t), np.cos(t) + 2)),
    ('e^(-t) + exp(cos(t)) - log(2 + t) + sqrt(1 + t)',
     lambda t: np.exp(-t) + np.exp(np.cos(t)) - np.log(2 + t) + np.sqrt(1 + t)),
    ('abs(sin(t)) * sign(cos(t)) + tanh(t) - sinh(t/9) + cosh(t/9)',
     lambda t: np.abs(np.sin(t)) * np.sign(np.cos(t)) + np.tanh(t) - np.sinh(t / 9)
     + np.cosh(t / 9)),
    ('asin(sin(t)/2) + acos(cos(t)/2) + atan(t) + tan(t/7)',
     lambda t: np.arcsin(np.sin(t) / 2) + np.arccos(np.cos(t) / 2) + np.arctan(t)
     + np.tan(t / 7)),
])
def test_values_match_numpy(text: str, expected: object) -> None:
    c = compile_expression(text)
    np.testing.assert_allclose(c(T), expected(T), rtol=1e-13, atol=1e-13)  # type: ignore


def test_exact_derivatives_against_closed_forms() -> None:
    c = compile_expression('pi/2*(sin(t) + sin(2*t))')
    np.testing.assert_allclose(c(T, 1), np.pi / 2 * (np.cos(T) + 2 * np.cos(2 * T)),
                               atol=1e-13)
    np.testing.assert_allclose(c(T, 2), np.pi / 2 * (-np.sin(T) - 4 * np.sin(2 * T)),
                               atol=1e-13)


def test_parameters_by_name() -> None:
    c = compile_expression('L*cos(t) + R', {'L': 2.0, 'R': 0.5})
    np.testing.assert_allclose(c(T), 2.0 * np.cos(T) + 0.5, atol=1e-14)
    with pytest.raises(ExpressionError, match="unknown name 'L'"):
        compile_expression('L*cos(t)')


@pytest.mark.parametrize(('text', 'position', 'match'), [
    ('sin(t', 5, "expected '\\)'"),
    ('foo(t) + 1', 0, "unknown name 'foo'"),
    ('2 t', 2, 'missing operator'),
    ('t + $', 4, "unexpected character '\\$'"),
    ('sin(t, t)', 0, 'takes 1 argument'),
    ('1 + log(t - 7)', 4, 'non-finite value'),
    ('sqrt(t)', 0, 'first time derivative is not finite'),
    ('', 0, 'empty expression'),
    ('t +', 3, 'unexpected end'),
    ('__import__', 0, 'unknown name'),
    ('t.real', 1, 'unexpected character'),
    ('sin', 3, 'needs an argument list'),
])
def test_errors_point_at_the_offending_position(text: str, position: int, match: str) -> None:
    with pytest.raises(ExpressionError, match=match) as info:
        compile_expression(text)
    assert info.value.position == position
    lines = str(info.value).splitlines()
    assert lines[1].strip() == text.strip()
    assert lines[2].index('^') - 4 == position
    assert isinstance(info.value, GaitError)


# --- property tests --------------------------------------------------------------------

_UNARY = ['sin', 'cos', 'atan', 'tanh', 'exp_small', 'abs', 'neg']
_BINARY = ['+', '-', '*']


def _trees(depth: int) -> st.SearchStrategy:
    leaf = st.one_of(st.just(('t',)), st.floats(-3, 3, allow_nan=False).map(
        lambda v: ('num', round(v, 3))))
    if depth == 0:
        return leaf
    sub = _trees(depth - 1)
    return st.one_of(leaf, st.tuples(st.sampled_from(_UNARY), sub),
                     st.tuples(st.sampled_from(_BINARY), sub, sub))


def _render(tree: tuple) -> str:
    kind = tree[0]
    if kind == 't':
        return 't'
    if kind == 'num':
        return f'({tree[1]!r})'
    if kind == 'neg':
        return f'(-{_render(tree[1])})'
    if kind == 'exp_small':
        return f'exp(sin({_render(tree[1])}))'
    if kind in FUNCTIONS:
        return f'{kind}({_render(tree[1])})'
    return f'({_render(tree[1])} {kind} {_render(tree[2])})'


def _numpy(tree: tuple, t: np.ndarray) -> np.ndarray:
    kind = tree[0]
    if kind == 't':
        return t
    if kind == 'num':
        return np.full_like(t, tree[1])
    if kind == 'neg':
        return -_numpy(tree[1], t)
    if kind == 'exp_small':
        return np.exp(np.sin(_numpy(tree[1], t)))
    funcs = {'sin': np.sin, 'cos': np.cos, 'atan': np.arctan, 'tanh': np.tanh, 'abs': np.abs}
    if kind in funcs:
        return funcs[kind](_numpy(tree[1], t))
    a, b = _numpy(tree[1], t), _numpy(tree[2], t)
    return {'+': a + b, '-': a - b, '*': a * b}[kind]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_trees(3))
def test_random_whitelisted_expressions_match_numpy(tree: tuple) -> None:
    text = _render(tree)
    c = compile_expression(text)
    t = np.linspace(0.1, 6.0, 13)
    np.testing.assert_allclose(c(t), _numpy(tree, t), rtol=1e-10, atol=1e-10)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_trees(2))
def test_random_expressions_derivative_matches_finite_difference(tree: tuple) -> None:
    text = _render(tree)
    if 'abs' in text:
        return  # kinks: the derivative is one-sided there
    c = compile_expression(text)
    t = np.linspace(0.3, 5.7, 7)
    h = 1e-5
    fd = (c(t + h) - c(t - h)) / (2 * h)
    scale = 1.0 + np.max(np.abs(c(t, 1)))
    assert np.max(np.abs(fd - c(t, 1))) < 1e-5 * scale


_ALPHABET = 'tsincoexplgqrab0123456789.+-*/^()e, _$[]\'"'


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet=_ALPHABET, max_size=30))
def test_random_strings_raise_only_the_parser_error(text: str) -> None:
    # Any other exception type fails the test; the parser's own error must say something.
    try:
        compiled = compile_expression(text)
    except ExpressionError as exc:
        assert str(exc).strip()
    else:
        assert compiled is not None


def test_parse_keeps_spans() -> None:
    tree = parse('1 + sin(t)')
    assert (tree.kind, tree.start, tree.end) == ('+', 0, 10)
    assert (tree.args[1].kind, tree.args[1].start) == ('call', 4)


# --- limits and poles ------------------------------------------------------------------

def test_nesting_limit_counts_levels_and_says_which_and_where() -> None:
    parse('(' * 100 + 't' + ')' * 100)  # 100 levels: the limit, accepted
    parse('sin(' * 50 + '-t' + ')' * 50)
    text = '(' * 101 + 't' + ')' * 101
    with pytest.raises(ExpressionError) as info:
        parse(text)
    first = str(info.value).splitlines()[0]
    assert 'level 101 opens here, the limit is 100 levels' in first
    assert info.value.position == 100
    _check_window(info.value, text)


def test_length_limit_states_the_length_and_the_limit() -> None:
    text = '+'.join(['sin(t)'] * 400)  # 2799 characters
    with pytest.raises(ExpressionError) as info:
        parse(text)
    first = str(info.value).splitlines()[0]
    assert f'{len(text)} characters, the limit is 2000' in first
    assert info.value.position == 2000
    assert len(first) < 250  # the expression is elided, not echoed
    _check_window(info.value, text)


def _check_window(err: ExpressionError, text: str) -> None:
    """Check that the shown window is short and its caret under the offending character."""
    _, shown, caret = str(err).splitlines()
    assert len(shown) < 90
    column = caret.index('^')
    assert shown[column] == text[err.position]
    assert shown[column - 8:column + 8].strip('.') in text


def test_error_deep_in_a_long_expression_shows_a_window_around_it() -> None:
    text = '+'.join(['sin(t)'] * 150) + ' $ 1'
    with pytest.raises(ExpressionError, match="unexpected character") as info:
        parse(text)
    assert info.value.position == text.index('$')
    _check_window(info.value, text)


@pytest.mark.parametrize(('text', 'label', 'where'), [
    ('0.001*tan(t)', 'value', math.pi / 2),
    ('1/(t - 1.25)', 'value', 1.25),
    ('log(abs(t - 2))', 'value', 2.0),
    ('0.5*sin(t)/(cos(t) - 0.3)', 'value', math.acos(0.3)),
    ('sqrt(abs(t - 1))', 'first time derivative', 1.0),
    ('abs(t - 1)^1.5', 'second time derivative', 1.0),
])
def test_poles_between_samples_are_refused_with_their_time(text: str, label: str,
                                                           where: float) -> None:
    with pytest.raises(ExpressionError, match=f'{label} is unbounded near t = ') as info:
        compile_expression(text)
    t = float(str(info.value).split('near t = ')[1].split(' ')[0])
    assert t == pytest.approx(where, abs=1e-4)


@pytest.mark.parametrize('text', [
    'tan(t/7)', '1/(2 + sin(t))', '1/(1.0001 + sin(t))', 'exp(-1000*(t - 1)^2)',
    '0.3*sin(40*t)', 'abs(sin(t))*sign(cos(t))', 'tan(t)*0 + 1',
])
def test_steep_but_bounded_expressions_are_not_poles(text: str) -> None:
    assert compile_expression(text) is not None


def test_expressions_whose_derivatives_explode_are_refused():
    """60 nested sines parse, but the second derivative would have 1e5 terms (minutes)."""
    text = 'sin(' * 60 + 't' + ')' * 60
    parse(text)
    with pytest.raises(ExpressionError, match='expression too complex: its first time '
                                              'derivative has more than 1000 terms'):
        compile_expression(text)
    compile_expression('sin(' * 10 + 't' + ')' * 10)  # deep enough for any real gait
