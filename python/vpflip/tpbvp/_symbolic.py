"""Symbolic derivation of the section-4 TPBVP and its code generation (sympy).

Everything the cached numeric functions depend on lives in this file: the cache key is a hash of
this file's bytes (plus the sympy and vpflip versions), so any edit here rebuilds the cache.

The model mirrors the C++ core (``cpp/src/model.cpp``) term by term:

- eq. 6 translational part with the thrust of eq. 40 substituted,
  ``xi1ddot = R3 R3^T (U + g e3) - g e3 - D xi1dot / m`` with R3 the third column of R_ZYX(xi2);
- eq. 6 rotational part ``xi2ddot = J^-1 (tau_B - C xi2dot)`` with ``J = W^T I W`` (W the
  Euler-rate matrix, body rates = W xi2dot) and Luukkonen's (2011) closed-form C.

Parameters (m, g, D, I) are kept as symbols and passed numerically at run time, so the cache does
not depend on them; Q and R enter only through linear algebra done numerically (see ``solver.py``):

- H = 1/2 u^T R u + 1/2 x^T Q x + lambda^T (f(x) + B(x) u)          (section 4, Hamiltonian)
- u* = -R^-1 B(x)^T lambda                                          (eq. 37, from eq. 34)
- lambdadot = -Q x - d/dx [lambda^T (f(x) + B(x) u)] at u = u*       (eq. 36)

so the generated functions are ``s(y) = B(x)^T lambda`` (6), the Q-free part of the 24-dim ODE
``F(y, u)`` and the Jacobians ``dF/dy`` (24x24), ``dF/du`` (24x6), ``ds/dy`` (6x24), all
vectorized over trailing axes (solve_bvp evaluates them at arrays of shape (24, n_nodes)).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import sympy as sp

from vpflip.state import EULER, RATES, VELOCITY

#: Bump when the generated module's calling convention changes (also part of the cache key).
CODEGEN_FORMAT = 1

#: Order of the numeric parameter vector ``p`` the generated functions take.
PARAM_NAMES: tuple[str, ...] = ("m", "g", "Dx", "Dy", "Dz", "Ixx", "Iyy", "Izz")

N_STATE = 12  # eq. 5
N_CONTROL = 6  # (U (3) [m/s^2], tau_B (3) [N m]), section 4 after eq. 40
N_ODE = 2 * N_STATE  # chi = [x; lambda], section 4


@dataclass(frozen=True)
class SymbolicModel:
    """The eq. 6 model with eq. 40 substituted, as sympy expressions.

    Attributes:
        x: the 12 state symbols in eq. 5 order.
        lam: the 12 co-state symbols.
        u: the 6 control symbols (U_1, U_2, U_3 [m/s^2], tau_phi, tau_theta, tau_psi [N m]).
        p: parameter symbols in ``PARAM_NAMES`` order.
        f: drift f(x) (12).
        B: input matrix B(x) (12x6); the model is affine in u: xdot = f(x) + B(x) u.
        J: J(xi2) = W^T I W (3x3) [kg m^2].
        C: Coriolis matrix C(xi2, xi2dot) (3x3) [kg m^2/s].
    """

    x: tuple[sp.Symbol, ...]
    lam: tuple[sp.Symbol, ...]
    u: tuple[sp.Symbol, ...]
    p: tuple[sp.Symbol, ...]
    f: sp.Matrix
    B: sp.Matrix
    J: sp.Matrix
    C: sp.Matrix


def thrust_direction(phi: sp.Expr, theta: sp.Expr, psi: sp.Expr) -> sp.Matrix:
    """Third column R_ZYX,3 of R_ZYX(xi2) (eq. 1), the thrust direction of eqs. 3, 6, 40."""
    sf, cf = sp.sin(phi), sp.cos(phi)
    st, ct = sp.sin(theta), sp.cos(theta)
    ss, cs = sp.sin(psi), sp.cos(psi)
    return sp.Matrix([sf * ss + cf * st * cs, -sf * cs + cf * st * ss, ct * cf])


def euler_rate_matrix(phi: sp.Expr, theta: sp.Expr) -> sp.Matrix:
    """W(xi2), body rates = W xi2dot (Luukkonen 2011; same as vpflip::euler_rate_matrix)."""
    sf, cf = sp.sin(phi), sp.cos(phi)
    st, ct = sp.sin(theta), sp.cos(theta)
    return sp.Matrix([[1, 0, -st], [0, cf, sf * ct], [0, -sf, cf * ct]])


def euler_rate_matrix_inverse(phi: sp.Expr, theta: sp.Expr) -> sp.Matrix:
    """W(xi2)^-1 in closed form (singular at cos theta = 0, the Euler singularity)."""
    sf, cf = sp.sin(phi), sp.cos(phi)
    st, ct = sp.sin(theta), sp.cos(theta)
    return sp.Matrix([[1, sf * st / ct, cf * st / ct], [0, cf, -sf], [0, sf / ct, cf / ct]])


def coriolis_matrix(inertia: tuple[sp.Expr, sp.Expr, sp.Expr], euler: tuple[sp.Expr, ...],
                    rate: tuple[sp.Expr, ...]) -> sp.Matrix:
    """C(xi2, xi2dot) of eq. 4 in Luukkonen's (2011) closed form, as vpflip::coriolis_matrix."""
    Ixx, Iyy, Izz = inertia
    sf, cf = sp.sin(euler[0]), sp.cos(euler[0])
    st, ct = sp.sin(euler[1]), sp.cos(euler[1])
    df, dt, dp = rate
    sf2, cf2, ct2 = sf**2, cf**2, ct**2
    C = sp.zeros(3, 3)
    C[0, 1] = (Iyy - Izz) * (dt * cf * sf + dp * sf2 * ct) + (Izz - Iyy) * dp * cf2 * ct - Ixx * dp * ct
    C[0, 2] = (Izz - Iyy) * dp * cf * sf * ct2
    C[1, 0] = (Izz - Iyy) * (dt * cf * sf + dp * sf2 * ct) + (Iyy - Izz) * dp * cf2 * ct + Ixx * dp * ct
    C[1, 1] = (Izz - Iyy) * df * cf * sf
    C[1, 2] = -Ixx * dp * st * ct + Iyy * dp * sf2 * st * ct + Izz * dp * cf2 * st * ct
    C[2, 0] = (Iyy - Izz) * dp * ct2 * sf * cf - Ixx * dt * ct
    C[2, 1] = ((Izz - Iyy) * (dt * cf * sf * st + df * sf2 * ct) + (Iyy - Izz) * df * cf2 * ct
               + Ixx * dp * st * ct - Iyy * dp * sf2 * st * ct - Izz * dp * cf2 * st * ct)
    C[2, 2] = ((Iyy - Izz) * df * cf * sf * ct2 - Iyy * dt * sf2 * ct * st
               - Izz * dt * cf2 * ct * st + Ixx * dt * ct * st)
    return C


def build_model() -> SymbolicModel:
    """The eq. 6 model with the thrust of eq. 40 substituted, affine in u = (U, tau_B)."""
    x = sp.symbols("x_0:12")
    lam = sp.symbols("l_0:12")
    u = sp.symbols("u_0:6")
    p = sp.symbols(" ".join(PARAM_NAMES))
    m, g, Dx, Dy, Dz, Ixx, Iyy, Izz = p
    phi, theta, psi = x[EULER]
    vel = sp.Matrix(x[VELOCITY])
    rate = sp.Matrix(x[RATES])
    e3 = sp.Matrix([0, 0, 1])

    # eqs. 38-40: T_B = m R3^T (U + g e3), so R3 T_B / m = R3 R3^T (U + g e3) in eq. 6.
    R3 = thrust_direction(phi, theta, psi)
    P = R3 * R3.T  # projector on the thrust axis: only the U component along R3 acts
    drag = sp.Matrix([Dx * vel[0], Dy * vel[1], Dz * vel[2]]) / m
    acc_drift = P * (g * e3) - g * e3 - drag  # eq. 6, third block at U = 0

    # eq. 6 fourth block: J^-1 (tau_B - C xi2dot), J = W^T I W => J^-1 = W^-1 I^-1 W^-T.
    W = euler_rate_matrix(phi, theta)
    Winv = euler_rate_matrix_inverse(phi, theta)
    Iinv = sp.diag(1 / Ixx, 1 / Iyy, 1 / Izz)
    Jinv = Winv * Iinv * Winv.T
    J = W.T * sp.diag(Ixx, Iyy, Izz) * W
    C = coriolis_matrix((Ixx, Iyy, Izz), (phi, theta, psi), tuple(rate))
    rot_drift = -Jinv * (C * rate)

    f = sp.Matrix.vstack(vel, rate, acc_drift, rot_drift)
    B = sp.zeros(N_STATE, N_CONTROL)
    B[6:9, 0:3] = P
    B[9:12, 3:6] = Jinv
    return SymbolicModel(x=x, lam=lam, u=u, p=p, f=f, B=B, J=J, C=C)


@dataclass(frozen=True)
class Derivation:
    """Section-4 optimality system as an expression graph (DAG), before code generation.

    ``assignments`` are intermediate quantities ``(symbol, expression)`` in dependency order; the
    matrices below are written in the inputs (x, lambda, u, p) and those symbols (``expand``
    substitutes them back).

    Attributes:
        s: B(x)^T lambda (6); eq. 37 is u* = -R^-1 s.
        F: [f + B u; -(df/dx + dg/dx)^T lambda] (24), eqs. 35-36 without the -Q x term.
        dF_dy, dF_du, ds_dy: Jacobians (24x24, 24x6, 6x24).
    """

    model: SymbolicModel
    assignments: tuple[tuple[sp.Symbol, sp.Expr], ...]
    s: sp.Matrix
    F: sp.Matrix
    dF_dy: sp.Matrix
    dF_du: sp.Matrix
    ds_dy: sp.Matrix

    def expand(self, M: sp.Matrix) -> sp.Matrix:
        """M with every intermediate symbol replaced by its expression in the inputs."""
        for sym, expr in reversed(self.assignments):
            M = M.xreplace({sym: expr})
        return M


def _forward_mode(assignments: list[tuple[sp.Symbol, sp.Expr]], outputs: list[sp.Expr],
                  wrt: list[sp.Symbol], prefix: str
                  ) -> tuple[list[tuple[sp.Symbol, sp.Expr]], list[dict[int, sp.Expr]]]:
    """Forward-mode differentiation through a DAG, symbolically.

    d node/d wrt_j = (partial of its expression in wrt_j) + sum over the nodes w it uses of
    (partial in w) (d w/d wrt_j). Each nonzero derivative of a node becomes a new node, so every
    sympy ``diff`` acts on a small expression (differentiating the expanded model directly is
    several times slower). Returns the new nodes and, per output, {j: d output/d wrt_j}.
    """
    index = {v: j for j, v in enumerate(wrt)}
    wrt_set = set(wrt)
    grads: dict[sp.Symbol, dict[int, sp.Expr]] = {}
    new: list[tuple[sp.Symbol, sp.Expr]] = []
    names = sp.numbered_symbols(prefix)

    def grad_of(expr: sp.Expr) -> dict[int, sp.Expr]:
        # Sets of symbols iterate in hash order, which changes with PYTHONHASHSEED: sort them, so
        # that the nodes, their names and the generated source are the same in every process.
        res: dict[int, sp.Expr] = {}
        free = sorted(expr.free_symbols, key=sp.default_sort_key)
        for v in (v for v in free if v in wrt_set):
            res[index[v]] = sp.diff(expr, v)
        for w in free:
            g = grads.get(w)
            if g:
                dw = sp.diff(expr, w)
                if dw != 0:
                    for j, gj in g.items():
                        res[j] = res.get(j, 0) + dw * gj
        return {j: res[j] for j in sorted(res) if res[j] != 0}

    for sym, expr in assignments:
        named: dict[int, sp.Expr] = {}
        for j, e in grad_of(expr).items():
            if e.is_Atom:
                named[j] = e
            else:
                d = next(names)
                new.append((d, e))
                named[j] = d
        grads[sym] = named
    return new, [grad_of(o) for o in outputs]


def derive() -> Derivation:
    """Hamiltonian of section 4 -> co-state equations (eq. 36) and control law (eq. 37).

    H_o = 1/2 (u^T R u + x^T Q x) + lambda^T (f(x) + B(x) u). The quadratic terms do not depend
    on the model and are applied numerically (solver.py); the rest is derived here:
      eq. 35: xdot = f + B u;  eq. 34: dH/du = R u + B^T lambda = 0 => u* = -R^-1 s, s = B^T lambda
      eq. 36: lamdot = -Q x - A^T lambda, A = d(f + B u)/dx at u = u* (by eq. 34 the dependence
              of u* on (x, lambda) adds nothing to dH/dx).
    Jacobians from the structure of this Hamiltonian system:
      d xdot/dx = A, d xdot/dlambda = 0, d lamdot/dlambda = -A^T,
      d lamdot/dx = -d(A^T lambda)/dx, dF/du = [B; -(ds/dx)^T], ds/dlambda = B^T.
    """
    mdl = build_model()
    x, lam, u = list(mdl.x), list(mdl.lam), list(mdl.u)
    xdot = mdl.f + mdl.B * sp.Matrix(u)  # eq. 35
    dag, xdot_red = sp.cse(list(xdot), symbols=sp.numbered_symbols("w"))
    d1, jac1 = _forward_mode(dag, xdot_red, x + u, "d")
    A = [[jac1[k].get(j, sp.S.Zero) for j in range(N_STATE)] for k in range(N_STATE)]
    B = [[jac1[k].get(N_STATE + i, sp.S.Zero) for i in range(N_CONTROL)] for k in range(N_STATE)]
    g = sp.symbols(f"g_0:{N_STATE}")  # g = A^T lambda  (eq. 36: lamdot = -Q x - g)
    s = sp.symbols(f"s_0:{N_CONTROL}")  # s = B^T lambda (eq. 37)
    d2 = [(g[j], sp.Add(*[lam[k] * A[k][j] for k in range(N_STATE)])) for j in range(N_STATE)]
    d2 += [(s[i], sp.Add(*[lam[k] * B[k][i] for k in range(N_STATE)])) for i in range(N_CONTROL)]
    graph = dag + d1 + d2
    d3, jac2 = _forward_mode(graph, list(g) + list(s), x, "e")
    dg_dx = sp.Matrix(N_STATE, N_STATE, lambda i, j: jac2[i].get(j, sp.S.Zero))
    ds_dx = sp.Matrix(N_CONTROL, N_STATE, lambda i, j: jac2[N_STATE + i].get(j, sp.S.Zero))
    Am, Bm = sp.Matrix(A), sp.Matrix(B)
    F = sp.Matrix.vstack(sp.Matrix(xdot_red), -sp.Matrix(g))
    dF_dy = sp.zeros(N_ODE, N_ODE)
    dF_dy[:N_STATE, :N_STATE] = Am
    dF_dy[N_STATE:, :N_STATE] = -dg_dx
    dF_dy[N_STATE:, N_STATE:] = -Am.T
    return Derivation(model=mdl, assignments=tuple(graph + d3), s=sp.Matrix(s), F=F, dF_dy=dF_dy,
                      dF_du=sp.Matrix.vstack(Bm, -ds_dx.T),
                      ds_dy=sp.Matrix.hstack(ds_dx, Bm.T))


# ----------------------------------------------------------------------------------------------
# Code generation: plain vectorized NumPy source, one statement per graph node.
# ----------------------------------------------------------------------------------------------

def _needed(assignments: tuple[tuple[sp.Symbol, sp.Expr], ...],
            exprs: list[sp.Expr]) -> list[tuple[sp.Symbol, sp.Expr]]:
    """The nodes the expressions depend on, in dependency order."""
    defs = dict(assignments)
    need: set[sp.Symbol] = set()
    stack = [sym for e in exprs for sym in e.free_symbols if sym in defs]
    while stack:
        sym = stack.pop()
        if sym in need:
            continue
        need.add(sym)
        stack.extend(v for v in defs[sym].free_symbols if v in defs and v not in need)
    return [(sym, e) for sym, e in assignments if sym in need]


def _arg_lines(mdl: SymbolicModel, with_u: bool) -> list[str]:
    lines = [f"    {','.join(str(v) for v in mdl.x + mdl.lam)}, = y"]
    if with_u:
        lines.append(f"    {','.join(str(v) for v in mdl.u)}, = u")
    lines.append(f"    {','.join(str(v) for v in mdl.p)}, = p")
    return lines


def _emit_function(name: str, doc: str, d: Derivation, with_u: bool,
                   outputs: list[tuple[str, sp.Matrix]], printer: Callable[[sp.Expr], str]) -> str:
    """One generated function returning a tuple of arrays (one per entry of ``outputs``).

    Each output of shape (r, c) is an array of shape (r,) + batch (c == 1) or (r, c) + batch,
    batch being the trailing shape of ``y``; only nonzero entries are assigned. A last pass of
    common-subexpression elimination shares what the graph nodes repeat (sin, cos, products).
    """
    flat: list[sp.Expr] = []
    for _, M in outputs:
        flat.extend(list(M))
    nodes = _needed(d.assignments, flat)
    repl, reduced = sp.cse([e for _, e in nodes] + flat, symbols=sp.numbered_symbols("c"))
    statements = list(repl) + [(sym, e) for (sym, _), e in zip(nodes, reduced[:len(nodes)])]
    # cse's replacements may use graph nodes and vice versa: emit in dependency order
    defined = set(mdl_sym for mdl_sym in d.model.x + d.model.lam + d.model.u + d.model.p)
    pending = statements
    ordered: list[tuple[sp.Symbol, sp.Expr]] = []
    while pending:
        rest = []
        for sym, e in pending:
            if e.free_symbols <= defined:
                ordered.append((sym, e))
                defined.add(sym)
            else:
                rest.append((sym, e))
        if len(rest) == len(pending):
            raise RuntimeError("code generation: cyclic or undefined intermediate symbols")
        pending = rest
    args = "y, u, p" if with_u else "y, p"
    lines = [f"def {name}({args}):", f'    """{doc}"""']
    lines += _arg_lines(d.model, with_u)
    lines.append("    batch = numpy.shape(x_0)")
    for sym, e in ordered:
        lines.append(f"    {sym} = {printer(e)}")
    k = len(nodes)
    names = []
    for oname, M in outputs:
        r, c = M.shape
        shape = f"({r},)" if c == 1 else f"({r}, {c})"
        lines.append(f"    {oname} = numpy.zeros({shape} + batch)")
        for i in range(r):
            for j in range(c):
                e = reduced[k]
                k += 1
                if e == 0:
                    continue
                idx = f"{i}" if c == 1 else f"{i}, {j}"
                lines.append(f"    {oname}[{idx}] = {printer(e)}")
        names.append(oname)
    lines.append(f"    return {', '.join(names)}" + ("," if len(names) == 1 else ""))
    return "\n".join(lines) + "\n"


def generate_source(key: str) -> str:
    """Derive the optimality system and return the source of a NumPy module implementing it.

    The module defines ``control_input(y, p) -> (s,)``, ``ode(y, u, p) -> (F,)`` and
    ``jacobians(y, u, p) -> (dF_dy, dF_du, ds_dy)``, plus ``KEY`` (the cache key) and
    ``PARAM_NAMES``.
    """
    from sympy.printing.numpy import NumPyPrinter

    d = derive()
    printer = NumPyPrinter({"fully_qualified_modules": True, "allow_unknown_functions": False})
    parts = [
        '"""Generated by vpflip.tpbvp._symbolic.generate_source; do not edit (cache file)."""',
        "import numpy",
        f"KEY = {key!r}",
        f"PARAM_NAMES = {PARAM_NAMES!r}",
        "",
        _emit_function("control_input", "s = B(x)^T lambda (eq. 37: u* = -R^-1 s).", d, False,
                       [("s", d.s)], printer.doprint),
        _emit_function("ode", "F(y, u): eqs. 35-36 without the -Q x term.", d, True,
                       [("F", d.F)], printer.doprint),
        _emit_function("jacobians", "dF/dy, dF/du, ds/dy.", d, True,
                       [("dF_dy", d.dF_dy), ("dF_du", d.dF_du), ("ds_dy", d.ds_dy)],
                       printer.doprint),
    ]
    return "\n\n".join(parts)
