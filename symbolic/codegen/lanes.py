"""C for many histories at once: scalar CasADi SX functions written as loops over lanes.

CasADi's code generator writes one evaluation per call.  Here every
instruction of an SX function's algorithm becomes one statement of a loop
body over ``LANES`` histories, with each lane input stored structure-of-
arrays (``x[i * LANES + lane]``): the body is straight-line arithmetic on
scalars, so the compiler vectorises the loop across histories (``omp simd``)
and calls the vector variants of exp, pow, tan... from glibc's libmvec.
Inputs shared by every lane (the parameter vector) are plain arrays.
"""

from __future__ import annotations

import math

import casadi as ca

#: histories per vector block (one AVX-512 register of doubles, two AVX2 registers)
LANES = 8

_BINARY = {ca.OP_ADD: "{a}+{b}", ca.OP_SUB: "{a}-{b}", ca.OP_MUL: "{a}*{b}", ca.OP_DIV: "{a}/{b}",
           ca.OP_POW: "pow({a},{b})", ca.OP_CONSTPOW: "pow({a},{b})", ca.OP_ATAN2: "atan2({a},{b})",
           ca.OP_FMAX: "({a}>{b}?{a}:{b})", ca.OP_FMIN: "({a}<{b}?{a}:{b})",
           ca.OP_LT: "({a}<{b}?1.:0.)", ca.OP_LE: "({a}<={b}?1.:0.)", ca.OP_EQ: "({a}=={b}?1.:0.)",
           ca.OP_NE: "({a}!={b}?1.:0.)", ca.OP_AND: "(({a}!=0.)&({b}!=0.)?1.:0.)",
           ca.OP_OR: "(({a}!=0.)|({b}!=0.)?1.:0.)", ca.OP_IF_ELSE_ZERO: "({a}!=0.?{b}:0.)"}
_UNARY = {ca.OP_NEG: "-{a}", ca.OP_SQ: "{a}*{a}", ca.OP_TWICE: "2.*{a}", ca.OP_SQRT: "sqrt({a})",
          ca.OP_FABS: "fabs({a})", ca.OP_EXP: "exp({a})", ca.OP_LOG: "log({a})", ca.OP_LOG1P: "log1p({a})",
          ca.OP_EXPM1: "expm1({a})", ca.OP_SIN: "sin({a})", ca.OP_COS: "cos({a})", ca.OP_TAN: "tan({a})",
          ca.OP_TANH: "tanh({a})", ca.OP_ATAN: "atan({a})", ca.OP_ASSIGN: "{a}", ca.OP_INV: "1./{a}",
          ca.OP_NOT: "({a}==0.?1.:0.)", ca.OP_FLOOR: "floor({a})", ca.OP_CEIL: "ceil({a})",
          ca.OP_SIGN: "({a}>0.?1.:({a}<0.?-1.:0.))"}
#: libm functions the bodies may call, declared with their vector variants (libmvec)
VECTOR_MATH = ("exp", "log", "log1p", "expm1", "sin", "cos", "tan", "tanh", "atan", "pow", "atan2")


class UnsupportedOperation(ValueError):
    """An SX operation the lane writer has no C form for."""


def math_declarations() -> str:
    """``omp declare simd`` declarations of the libm functions (without CW_NO_MVEC)."""
    lines = ["#ifndef CW_NO_MVEC"]
    for name in VECTOR_MATH:
        args = "double, double" if name in ("pow", "atan2") else "double"
        lines += ["#pragma omp declare simd notinbranch", f"extern double {name}({args});"]
    return "\n".join(lines + ["#endif", ""])


def lane_function(name: str, fn: ca.Function, shared: tuple[int, ...] = ()) -> str:
    """C of ``static void name(in0, ..., out0, ...)`` evaluating ``fn`` on ``LANES`` lanes.

    Lane inputs and outputs are ``[nonzero][LANES]`` arrays; the inputs listed in ``shared``
    are plain ``[nonzero]`` arrays common to every lane.
    """
    if not fn.is_a("SXFunction"):
        raise TypeError(f"{fn.name()}: lane functions are written from SX functions")
    args = [f"const double *restrict in{i}" for i in range(fn.n_in())]
    args += [f"double *restrict out{i}" for i in range(fn.n_out())]
    work = ", ".join(f"w{i}" for i in range(fn.sz_w()))
    body = []
    for k in range(fn.n_instructions()):
        body.append("    " + _statement(fn, k, shared))
    return "\n".join([f"static void {name}({', '.join(args)})", "{", "  int l;", "  #pragma omp simd",
                      f"  for (l = 0; l < {LANES}; l++) {{", f"    double {work};", *body, "  }", "}", ""])


def _statement(fn: ca.Function, k: int, shared: tuple[int, ...]) -> str:
    op = fn.instruction_id(k)
    out, inp = fn.instruction_output(k), fn.instruction_input(k)
    if op == ca.OP_INPUT:
        src = f"in{inp[0]}[{inp[1]}]" if inp[0] in shared else f"in{inp[0]}[{inp[1]}*{LANES}+l]"
        return f"w{out[0]}={src};"
    if op == ca.OP_OUTPUT:
        return f"out{out[0]}[{out[1]}*{LANES}+l]=w{inp[0]};"
    if op == ca.OP_CONST:
        value = float(fn.instruction_constant(k))
        text = repr(value) if math.isfinite(value) else ("NAN" if math.isnan(value) else
                                                         ("INFINITY" if value > 0 else "-INFINITY"))
        return f"w{out[0]}={text};"
    if op in _BINARY:
        return f"w{out[0]}={_BINARY[op].format(a=f'w{inp[0]}', b=f'w{inp[1]}')};"
    if op in _UNARY:
        return f"w{out[0]}={_UNARY[op].format(a=f'w{inp[0]}')};"
    names = {v: n for n, v in vars(ca).items() if n.startswith("OP_")}
    raise UnsupportedOperation(f"{fn.name()}: no lane form for {names.get(op, op)}")


__all__ = ["LANES", "UnsupportedOperation", "VECTOR_MATH", "lane_function", "math_declarations"]
