#!/usr/bin/env python3
"""SymPy reference for the vehicle-occupant model (VOM): op counts, timings, C code.

What it reproduces
------------------
The "SymPy on this very model" table of shared/ANCHORS.md: the equations of motion
G(q) qdd = f(q, qdot) of docs/model.md sections 1-3 (torso elements 1..n, head, massless
neck; gravity only -- no joint laws, no damping, no external loads) derived with
sympy.physics.mechanics by three routes, each followed by one joint `sympy.cse` over
the entries of G and f, and the operation count (`sympy.count_ops`) of the cse
replacements plus the reduced expressions. It also emits the cse'd expressions as a
flat C function, so that the Rust generator's op counts and evaluation speed can be
reported side by side with SymPy's. This is reference tooling: CI does not run it.

Routes (--route):
  kane      KanesMethod, generalized speeds u_i = qdot_i (kinematic differential
            equations qdot - u = 0); G = kane.mass_matrix, f = kane.forcing, so that
            G udot = f (KanesMethod's convention M udot = forcing).
  plain     T as a plain expression in q, qdot (explicit A matrices of docs/model.md s.3,
            velocities by Jacobians); G = Hessian of T in qdot,
            f_k = -(sum_j d2T/(dqdot_k dq_j) qdot_j - dT/dq_k) - dV/dq_k.
  lagrange  LagrangesMethod on L = T - V (slow: minutes at n = 3).

Counting: by default the cse and the count cover the upper triangle of G (i <= j,
row-major, as emitted once per pair) plus f; `--full` also runs cse on the full N x N G
plus f and reports that count as well. The count "before cse" is count_ops of the same
expressions taken as trees (no sharing); `--no-raw-count` skips it.

Measured (sympy 1.14.0, 2-core machine; ops = count_ops after cse):
  route      n  derivation  ops upper-G+f  ops full-G+f  (ANCHORS)  C gcc -O2 per call
  kane       1    0.8 s          854           915          922
  kane       2    1.3 s         1501          1615         1607
  kane       3    2.4 s         2572          2831         2823     0.42 us upper / 0.45 us full
  kane       4    4.1 s         4129          4645         4637
  plain      3    4.2 s         4440          4440         4440     0.64 us
  lagrange   3  ~265 s         10607         10668        10757
  ANCHORS' figures match cse over the full G: KanesMethod's mass matrix is not
  structurally symmetric (39 of 153 pairs at n = 3 differ as expressions), so the lower
  triangle adds work; the plain route's G is symmetric by construction.

Run (from the repo root):
  pip install -r xtask/sympy/requirements.txt
  python3 xtask/sympy/vom_sympy.py                        # Kane, n = 3
  python3 xtask/sympy/vom_sympy.py --route plain --full
  python3 xtask/sympy/vom_sympy.py --sweep 1 4            # Kane for n = 1..4
  python3 xtask/sympy/vom_sympy.py --check --emit-c xtask/sympy/out/sympy_vom3.c
  python3 xtask/sympy/vom_sympy.py --emit-c /tmp/full3.c --emit-full-g   # all N*N of G
  gcc -O2 -o /tmp/bench_c xtask/sympy/bench_c.c xtask/sympy/out/sympy_vom3.c -lm && /tmp/bench_c

--check derives both the Kane and the plain route, compares G and f numerically at
random states (relative error must be < 1e-10), checks SymPy's body-fixed 3-2-1
orientation and angular velocity against docs/model.md s.3's A and (alpha, beta, gamma), and,
with --emit-c and gcc on PATH, compiles the emitted C and compares it too.

Coordinates (q and qd, length N = 12 + 3(n-1), docs/model.md s.2 order)
  x1, y1, z1, psi_1, theta_1, phi_1, (psi_i, theta_i, phi_i for i = 2..n),
  psi_h, theta_h, phi_h, x, y, z        (x, y, z: neck vector N-T -> N-H in torso-1 axes)

Parameter vector p (length 6n + 7)
  for each torso element i = 1..n:  m_i, I_i, J_i, K_i, l_i
  then the joint offsets:           t_0, t_1, ..., t_{n-1}
  then the head:                    m_h, I_h, J_h, K_h, r, d
  then:                             g
  (I, J, K are the principal inertias about i, j, k; l_i the spinal length; t_j the
  fore-aft joint offset; head CG at (d, 0, -r) in head axes from N-H; gravity +g along Z.)
  For n = 3: p[0..14] torso, p[15..17] = t0, t1, t2, p[18..23] head, p[24] = g.

Emitted C:
  void sympy_vom(const double *q, const double *qd, const double *p, double *G, double *f)
  G: full N x N row-major (the upper triangle is computed, the lower copied); f: length N;
  G qdd = f.
"""

import argparse
import ctypes
import math
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time

import sympy as sp
from sympy import count_ops, cse, numbered_symbols
from sympy.physics.mechanics import (
    KanesMethod,
    LagrangesMethod,
    Lagrangian,
    Point,
    ReferenceFrame,
    RigidBody,
    dynamicsymbols,
    inertia,
)
from sympy.printing.c import C99CodePrinter
from sympy.printing.precedence import PRECEDENCE
from sympy.printing.pycode import pycode

# ---------------------------------------------------------------------------------------
# Names and symbols


def coord_names(n):
    names = ["x1", "y1", "z1", "psi1", "theta1", "phi1"]
    for i in range(2, n + 1):
        names += [f"psi{i}", f"theta{i}", f"phi{i}"]
    names += ["psih", "thetah", "phih", "xn", "yn", "zn"]
    return names


def param_names(n):
    names = []
    for i in range(1, n + 1):
        names += [f"m{i}", f"I{i}", f"J{i}", f"K{i}", f"l{i}"]
    names += [f"t{j}" for j in range(n)]
    names += ["mh", "Ih", "Jh", "Kh", "r", "d", "g"]
    return names


class Params:
    """Symbolic parameters, in the documented order (self.vector)."""

    def __init__(self, n):
        self.n = n
        self.vector = list(sp.symbols(" ".join(param_names(n))))
        it = iter(self.vector)
        self.m, self.I, self.J, self.K, self.l = [], [], [], [], []
        for _ in range(n):
            for lst in (self.m, self.I, self.J, self.K, self.l):
                lst.append(next(it))
        self.t = [next(it) for _ in range(n)]
        self.mh, self.Ih, self.Jh, self.Kh, self.r, self.d, self.g = [next(it) for _ in range(7)]


def plain_symbols(n):
    names = coord_names(n)
    q = list(sp.symbols(" ".join(names)))
    qd = list(sp.symbols(" ".join(nm + "d" for nm in names)))
    return q, qd


def euler_slices(n):
    """Index of psi for each body: torso 1..n, then the head."""
    return [3 + 3 * i for i in range(n)] + [3 + 3 * n]


# ---------------------------------------------------------------------------------------
# sympy.physics.mechanics model (Kane, Lagrange)


def mechanics_model(n, P):
    names = coord_names(n)
    q = dynamicsymbols(" ".join(names))
    u = dynamicsymbols(" ".join("u_" + nm for nm in names))
    Nf = ReferenceFrame("N")  # X forward, Y right, Z down
    O = Point("O")
    O.set_vel(Nf, 0)
    frames = []
    for b, k in enumerate(euler_slices(n)):
        F = ReferenceFrame(f"B{b + 1}" if b < n else "H")
        # body-fixed 3-2-1: yaw psi about z, pitch theta about new y, roll phi about new x
        F.orient_body_fixed(Nf, (q[k], q[k + 1], q[k + 2]), "321")
        frames.append(F)
    B, H = frames[:n], frames[n]
    pts = []
    P1 = O.locatenew("P1", q[0] * Nf.x + q[1] * Nf.y + q[2] * Nf.z)
    P1.set_vel(Nf, q[0].diff() * Nf.x + q[1].diff() * Nf.y + q[2].diff() * Nf.z)
    pts.append(P1)
    for i in range(1, n):  # r_{i+1} = r_i + A_i^T(-t_i,0,l_i/2) - A_{i+1}^T(-t_i,0,-l_{i+1}/2)
        v = (-P.t[i] * B[i - 1].x + P.l[i - 1] / 2 * B[i - 1].z
             + P.t[i] * B[i].x + P.l[i] / 2 * B[i].z)
        Pn = pts[-1].locatenew(f"P{i + 1}", v)
        Pn.set_vel(Nf, pts[-1].vel(Nf) + v.dt(Nf))
        pts.append(Pn)
    vNT = -P.t[0] * B[0].x - P.l[0] / 2 * B[0].z
    vNH = q[-3] * B[0].x + q[-2] * B[0].y + q[-1] * B[0].z
    vH = P.d * H.x - P.r * H.z
    Ph = P1.locatenew("Ph", vNT + vNH + vH)
    Ph.set_vel(Nf, P1.vel(Nf) + (vNT + vNH + vH).dt(Nf))
    bodies, loads = [], []
    for i in range(n):
        bodies.append(RigidBody(f"T{i + 1}", pts[i], B[i], P.m[i],
                                (inertia(B[i], P.I[i], P.J[i], P.K[i]), pts[i])))
        loads.append((pts[i], P.m[i] * P.g * Nf.z))
    bodies.append(RigidBody("Head", Ph, H, P.mh, (inertia(H, P.Ih, P.Jh, P.Kh), Ph)))
    loads.append((Ph, P.mh * P.g * Nf.z))
    return dict(q=q, u=u, N=Nf, frames=frames, points=pts + [Ph], bodies=bodies, loads=loads)


def to_plain(exprs, q, u, qs, qds):
    t = dynamicsymbols._t
    rule = {qi.diff(t): qdi for qi, qdi in zip(q, qds)}
    rule.update({ui: qdi for ui, qdi in zip(u, qds)} if u is not None else {})
    rule.update({qi: qsi for qi, qsi in zip(q, qs)})
    return [e.xreplace(rule) for e in exprs]


def derive_kane(n, P):
    m = mechanics_model(n, P)
    q, u = m["q"], m["u"]
    kd = [qi.diff() - ui for qi, ui in zip(q, u)]
    km = KanesMethod(m["N"], q_ind=q, u_ind=u, kd_eqs=kd)
    km.kanes_equations(m["bodies"], m["loads"])
    MM, F = km.mass_matrix, km.forcing  # MM udot = F
    return MM, F, q, u


def derive_lagrange(n, P):
    m = mechanics_model(n, P)
    q = m["q"]
    # V = -g sum m Z_cg, with Z_cg = z1 + (r_cg - r_1) . Z
    P1 = m["points"][0]
    V = 0
    for b in m["bodies"]:
        V += -b.mass * P.g * (q[2] + b.masscenter.pos_from(P1).dot(m["N"].z))
    L = Lagrangian(m["N"], *m["bodies"]) - V
    lm = LagrangesMethod(L, q, frame=m["N"])
    lm.form_lagranges_equations()
    return lm.mass_matrix, lm.forcing, q, None  # mass_matrix qdd = forcing


# ---------------------------------------------------------------------------------------
# Plain model (explicit docs/model.md s.3 matrices; independent of sympy.physics.mechanics)


def A_matrix(psi, theta, phi):
    cps, sps, cth, sth, cph, sph = (sp.cos(psi), sp.sin(psi), sp.cos(theta), sp.sin(theta),
                                    sp.cos(phi), sp.sin(phi))
    return sp.Matrix([
        [cth * cps, cth * sps, -sth],
        [sph * sth * cps - cph * sps, sph * sth * sps + cph * cps, sph * cth],
        [cph * sth * cps + sph * sps, cph * sth * sps - sph * cps, cph * cth],
    ])


def body_rates(psi, theta, phi, psid, thetad, phid):
    return (phid - psid * sp.sin(theta),
            thetad * sp.cos(phi) + psid * sp.cos(theta) * sp.sin(phi),
            -thetad * sp.sin(phi) + psid * sp.cos(theta) * sp.cos(phi))


def plain_kinematics(n, P, qs, qds):
    """CG positions (3-vectors), body rates (alpha, beta, gamma) per body, in docs/model.md s.3 form."""
    ks = euler_slices(n)
    A = [A_matrix(qs[k], qs[k + 1], qs[k + 2]) for k in ks]
    rates = [body_rates(qs[k], qs[k + 1], qs[k + 2], qds[k], qds[k + 1], qds[k + 2]) for k in ks]
    V3 = lambda a, b, c: sp.Matrix([a, b, c])  # noqa: E731
    r = [V3(qs[0], qs[1], qs[2])]
    for i in range(1, n):
        r.append(r[-1] + A[i - 1].T * V3(-P.t[i], 0, P.l[i - 1] / 2)
                 - A[i].T * V3(-P.t[i], 0, -P.l[i] / 2))
    rNT = r[0] + A[0].T * V3(-P.t[0], 0, -P.l[0] / 2)
    rNH = rNT + A[0].T * V3(qs[-3], qs[-2], qs[-1])
    r.append(rNH + A[n].T * V3(P.d, 0, -P.r))
    return A, rates, r


def derive_plain(n, P, qs, qds):
    A, rates, r = plain_kinematics(n, P, qs, qds)
    qdv = sp.Matrix(qds)
    masses = P.m + [P.mh]
    inert = list(zip(P.I, P.J, P.K)) + [(P.Ih, P.Jh, P.Kh)]
    T, V = 0, 0
    for b in range(n + 1):
        rdot = r[b].jacobian(qs) * qdv
        a, be, ga = rates[b]
        Ib, Jb, Kb = inert[b]
        T += masses[b] / 2 * rdot.dot(rdot) + (Ib * a**2 + Jb * be**2 + Kb * ga**2) / 2
        V += -P.g * masses[b] * r[b][2]
    N = len(qs)
    pk = [sp.diff(T, qd) for qd in qds]
    G = sp.zeros(N, N)
    for k in range(N):
        for j in range(k, N):
            G[k, j] = sp.diff(pk[k], qds[j])
            G[j, k] = G[k, j]
    f = []
    for k in range(N):
        mixed = sum((sp.diff(pk[k], qs[j]) * qds[j] for j in range(N)), sp.Integer(0))
        f.append(-(mixed - sp.diff(T, qs[k])) - sp.diff(V, qs[k]))
    return G, sp.Matrix(f)


# ---------------------------------------------------------------------------------------
# cse and counting


def upper(G):
    N = G.shape[0]
    return [G[i, j] for i in range(N) for j in range(i, N)]


def full(G):
    N = G.shape[0]
    return [G[i, j] for i in range(N) for j in range(N)]


def ops_of(reps, red):
    return sum(count_ops(e) for _, e in reps) + sum(count_ops(e) for e in red)


def run_cse(exprs):
    t0 = time.perf_counter()
    reps, red = cse(exprs, symbols=numbered_symbols("w"))
    dt = time.perf_counter() - t0
    return reps, red, dt


# ---------------------------------------------------------------------------------------
# Printing (C and a Python evaluator built from the same cse output)


class FlatCPrinter(C99CodePrinter):
    """C99 printer that writes small integer powers as products (x*x, 1.0/(x*x))."""

    def _print_Pow(self, expr):
        b, e = expr.base, expr.exp
        if e.is_Integer and e != 0 and abs(int(e)) <= 4:
            bs = self.parenthesize(b, PRECEDENCE["Mul"], strict=False)
            prod = "*".join([bs] * abs(int(e)))
            if int(e) > 0:
                return f"({prod})" if abs(int(e)) > 1 else bs
            return f"(1.0/({prod}))"
        return super()._print_Pow(expr)


def c_names(n, P, qs, qds):
    """Map model symbols to C-safe local names (y1, j0, ... clash with math.h)."""
    rule, decl = {}, []
    for i, s in enumerate(qs):
        rule[s] = sp.Symbol("q_" + s.name)
        decl.append((rule[s], f"q[{i}]"))
    for i, s in enumerate(qds):
        rule[s] = sp.Symbol("qd_" + s.name[:-1])
        decl.append((rule[s], f"qd[{i}]"))
    for i, s in enumerate(P.vector):
        rule[s] = sp.Symbol("p_" + s.name)
        decl.append((rule[s], f"p[{i}]"))
    return rule, decl


def emit_c(path, n, P, qs, qds, reps, red, header_info, full_g=False):
    N = len(qs)
    rule, decl = c_names(n, P, qs, qds)
    reps = [(s, e.xreplace(rule)) for s, e in reps]
    red = [e.xreplace(rule) for e in red]
    used = set()
    for _, e in reps:
        used |= e.free_symbols
    for e in red:
        used |= e.free_symbols
    pr = FlatCPrinter()
    L = []
    L.append("/* GENERATED by xtask/sympy/vom_sympy.py -- do not edit.")
    for line in header_info:
        L.append(" * " + line)
    L.append(" *")
    L.append(f" * n = {n} torso elements, N = {N} coordinates, {len(P.vector)} parameters.")
    L.append(" * q, qd order: " + ", ".join(s.name for s in qs))
    L.append(" * p order:     " + ", ".join(s.name for s in P.vector))
    if full_g:
        L.append(" * Output: G (N x N, row-major; every entry computed from the route's own matrix),")
    else:
        L.append(" * Output: G (N x N, row-major, symmetric; upper triangle computed, lower copied),")
    L.append(" * f (length N), with G qdd = f. Gravity-only VOM of docs/model.md sections 1-3.")
    L.append(" */")
    L.append("#include <math.h>")
    L.append("")
    L.append(f"#define SYMPY_VOM_N {N}")
    L.append(f"#define SYMPY_VOM_NP {len(P.vector)}")
    L.append("")
    L.append("void sympy_vom(const double *q, const double *qd, const double *p, double *G, double *f)")
    L.append("{")
    for s, src in decl:
        if s in used:
            L.append(f"    const double {s.name} = {src};")
    for s, e in reps:
        L.append(f"    const double {s.name} = {pr.doprint(e)};")
    k = 0
    if full_g:
        for i in range(N * N):
            L.append(f"    G[{i}] = {pr.doprint(red[k])};")
            k += 1
    else:
        for i in range(N):
            for j in range(i, N):
                L.append(f"    G[{i * N + j}] = {pr.doprint(red[k])};")
                k += 1
        for i in range(N):
            for j in range(i):
                L.append(f"    G[{i * N + j}] = G[{j * N + i}];")
    for i in range(N):
        L.append(f"    f[{i}] = {pr.doprint(red[k])};")
        k += 1
    assert k == len(red)
    L.append("}")
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as fh:
        fh.write("\n".join(L) + "\n")


def py_evaluator(n, P, qs, qds, reps, red):
    """Compile the cse output into a Python function (q, qd, p) -> list of values."""
    rule, decl = c_names(n, P, qs, qds)
    src = ["def _ev(q, qd, p):"]
    for s, e in decl:
        src.append(f"    {s.name} = {e}")
    for s, e in reps:
        src.append(f"    {s.name} = {pycode(e.xreplace(rule), fully_qualified_modules=False)}")
    src.append("    return [" + ", ".join(pycode(e.xreplace(rule), fully_qualified_modules=False)
                                      for e in red) + "]")
    env = {k: getattr(math, k) for k in ("sin", "cos", "tan", "sqrt", "pi")}
    exec("\n".join(src), env)
    return env["_ev"]


# ---------------------------------------------------------------------------------------
# Numeric data


def si_params(n):
    """docs/model.md s.9 values (n = 3) in SI; other n get plausible generic values."""
    inch, slug, ixx = 0.0254, 14.593903, 0.11298483
    if n == 3:
        m = [1.383, 0.630, 0.795]
        I = [2.45, 0.673, 0.932]
        J = [1.81, 0.383, 0.568]
        K = [1.80, 0.822, 1.035]
        l = [11.33, 5.17, 6.5]
    else:
        m = [0.9 + 0.1 * i for i in range(n)]
        I = [1.2 + 0.1 * i for i in range(n)]
        J = [0.9 + 0.1 * i for i in range(n)]
        K = [1.1 + 0.1 * i for i in range(n)]
        l = [8.0 - 0.5 * i for i in range(n)]
    p = []
    for i in range(n):
        p += [m[i] * slug, I[i] * ixx, J[i] * ixx, K[i] * ixx, l[i] * inch]
    p += [4.6 * inch] * n
    p += [0.490 * slug, 0.3672 * ixx, 0.4420 * ixx, 0.2210 * ixx, 6 * inch, 2.125 * inch, 9.80665]
    return p


def random_state(n, rng):
    N = 12 + 3 * (n - 1)
    q = [rng.uniform(-1, 1) for _ in range(N)]
    for k in euler_slices(n):
        q[k] = rng.uniform(-math.pi, math.pi)
        q[k + 1] = rng.uniform(-1.2, 1.2)
        q[k + 2] = rng.uniform(-math.pi, math.pi)
    q[-3:] = [rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.12, -0.08)]
    qd = [rng.uniform(-3, 3) for _ in range(N)]
    return q, qd


def rel_err(a, b):
    scale = max(abs(x) for x in b) or 1.0
    return max(abs(x - y) for x, y in zip(a, b)) / scale


# ---------------------------------------------------------------------------------------
# Driver


def derive(route, n, P, qs, qds):
    t0 = time.perf_counter()
    if route == "kane":
        MM, F, q, u = derive_kane(n, P)
        Gl = to_plain(list(MM), q, u, qs, qds)
        N = len(qs)
        G = sp.Matrix(N, N, Gl)
        f = sp.Matrix(to_plain(list(F), q, u, qs, qds))
    elif route == "lagrange":
        MM, F, q, _ = derive_lagrange(n, P)
        N = len(qs)
        t = dynamicsymbols._t
        rule = {qi.diff(t, 2): sp.Symbol("__qdd%d" % i) for i, qi in enumerate(q)}
        G = sp.Matrix(N, N, to_plain([e.xreplace(rule) for e in MM], q, None, qs, qds))
        f = sp.Matrix(to_plain([e.xreplace(rule) for e in F], q, None, qs, qds))
    elif route == "plain":
        G, f = derive_plain(n, P, qs, qds)
    else:
        raise ValueError(route)
    return G, f, time.perf_counter() - t0


def report_route(route, n, args):
    P = Params(n)
    qs, qds = plain_symbols(n)
    N = len(qs)
    G, f, t_der = derive(route, n, P, qs, qds)
    print(f"[{route} n={n} N={N}] derivation {t_der:.2f} s", flush=True)
    res = dict(route=route, n=n, t_der=t_der, G=G, f=f, P=P, qs=qs, qds=qds)
    asym = sum(1 for i in range(N) for j in range(i + 1, N) if G[i, j] != G[j, i])
    print(f"[{route} n={n}] structurally different (i,j)/(j,i) pairs of G: {asym} "
          f"of {N * (N - 1) // 2}", flush=True)
    exprs = upper(G) + list(f)
    if not args.no_raw_count:
        t0 = time.perf_counter()
        raw_G, raw_f = count_ops(upper(G)), count_ops(list(f))
        print(f"[{route} n={n}] ops before cse (trees): G upper {raw_G}, f {raw_f}, "
              f"total {raw_G + raw_f}  ({time.perf_counter() - t0:.1f} s to count)", flush=True)
    reps, red, t_cse = run_cse(exprs)
    ops = ops_of(reps, red)
    print(f"[{route} n={n}] cse(upper G + f): {t_cse:.2f} s, {len(reps)} replacements, "
          f"ops after cse {ops}", flush=True)
    res.update(reps=reps, red=red, t_cse=t_cse, ops=ops)
    if args.full:
        reps2, red2, t2 = run_cse(full(G) + list(f))
        print(f"[{route} n={n}] cse(full G + f): {t2:.2f} s, ops after cse {ops_of(reps2, red2)}",
              flush=True)
    return res


def check(n, kane, plain, c_path):
    """Numerical cross-check of routes, of SymPy's orientation, and of the emitted C."""
    P, qs, qds = kane["P"], kane["qs"], kane["qds"]
    N = len(qs)
    rng = random.Random(12345)
    ev_k = py_evaluator(n, P, qs, qds, kane["reps"], kane["red"])
    ev_p = py_evaluator(n, P, qs, qds, plain["reps"], plain["red"])
    p = si_params(n)
    worst = 0.0
    states = [random_state(n, rng) for _ in range(5)]
    for q, qd in states:
        a, b = ev_k(q, qd, p), ev_p(q, qd, p)
        nG = N * (N + 1) // 2
        eG, ef = rel_err(a[:nG], b[:nG]), rel_err(a[nG:], b[nG:])
        worst = max(worst, eG, ef)
        print(f"  check kane vs plain: rel err G {eG:.2e}, f {ef:.2e}")
    ok = worst < 1e-10
    # orientation and angular velocity of the mechanics model vs docs/model.md s.3
    m = mechanics_model(n, Params(n))
    q, qsm = m["q"], plain_symbols(n)
    t = dynamicsymbols._t
    A_err, w_err = 0.0, 0.0
    qv, qdv = states[0]
    for F, k in zip(m["frames"], euler_slices(n)):
        num = {q[k + i]: qv[k + i] for i in range(3)}
        numd = {q[k + i].diff(t): qdv[k + i] for i in range(3)}
        Ad = F.dcm(m["N"]).xreplace(num)
        Am = A_matrix(*[sp.Float(qv[k + i]) for i in range(3)])
        A_err = max(A_err, max(abs(float(x)) for x in (Ad - Am)))
        w = F.ang_vel_in(m["N"])
        wc = [w.dot(F.x), w.dot(F.y), w.dot(F.z)]
        wc = [float(c.xreplace(numd).xreplace(num)) for c in wc]
        wm = [float(c) for c in body_rates(*[sp.Float(v) for v in qv[k:k + 3]],
                                           *[sp.Float(v) for v in qdv[k:k + 3]])]
        w_err = max(w_err, max(abs(x - y) for x, y in zip(wc, wm)))
    print(f"  check SymPy 3-2-1 frames vs docs/model.md A: max |dA| {A_err:.1e}; "
          f"body rates (alpha,beta,gamma): max diff {w_err:.1e}")
    ok = ok and A_err < 1e-12 and w_err < 1e-12
    # emitted C
    if c_path and shutil.which("gcc"):
        with tempfile.TemporaryDirectory() as td:
            so = os.path.join(td, "vom.so")
            subprocess.run(["gcc", "-O2", "-shared", "-fPIC", "-o", so, c_path, "-lm"], check=True)
            lib = ctypes.CDLL(so)
            D = ctypes.c_double
            for q, qd in states:
                G, f = (D * (N * N))(), (D * N)()
                lib.sympy_vom((D * N)(*q), (D * N)(*qd), (D * len(p))(*p), G, f)
                b = ev_p(q, qd, p)
                nG = N * (N + 1) // 2
                up = {}
                it = iter(b[:nG])
                for i in range(N):
                    for j in range(i, N):
                        up[i, j] = up[j, i] = next(it)
                Gp = [up[i, j] for i in range(N) for j in range(N)]
                eG, ef = rel_err(list(G), Gp), rel_err(list(f), b[nG:])
                ok = ok and max(eG, ef) < 1e-10
                print(f"  check emitted C (all N*N entries of G) vs plain: rel err G {eG:.2e}, "
                      f"f {ef:.2e}")
    print("CHECK", "PASSED" if ok else "FAILED")
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--torso", type=int, default=3, help="number of torso elements n (default 3)")
    ap.add_argument("--route", choices=["kane", "plain", "lagrange"], default="kane")
    ap.add_argument("--full", action="store_true", help="also cse/count the full N x N G")
    ap.add_argument("--no-raw-count", action="store_true", help="skip count_ops before cse")
    ap.add_argument("--sweep", type=int, nargs=2, metavar=("N1", "N2"),
                    help="run the chosen route for n = N1..N2")
    ap.add_argument("--emit-c", metavar="PATH", help="write the cse'd G, f as C (route's output)")
    ap.add_argument("--emit-full-g", action="store_true",
                    help="with --emit-c: cse and write all N*N entries of G (as SymPy's mass "
                         "matrix is used as-is) instead of the upper triangle")
    ap.add_argument("--check", action="store_true",
                    help="derive kane and plain, compare numerically (and the emitted C)")
    args = ap.parse_args()
    print(f"sympy {sp.__version__}, python {sys.version.split()[0]}", flush=True)
    if args.sweep:
        for n in range(args.sweep[0], args.sweep[1] + 1):
            report_route(args.route, n, args)
        return 0
    n = args.torso
    res = report_route(args.route, n, args)
    if args.emit_c:
        reps, red, ops, what = res["reps"], res["red"], res["ops"], "upper G + f"
        if args.emit_full_g:
            reps, red, _ = run_cse(full(res["G"]) + list(res["f"]))
            ops, what = ops_of(reps, red), "full G + f"
        flags = " --emit-full-g" if args.emit_full_g else ""
        info = [f"route: {res['route']}; sympy {sp.__version__}",
                f"ops after cse ({what}, sympy.count_ops over replacements + reduced): {ops}",
                f"regenerate: python3 xtask/sympy/vom_sympy.py --torso {n} --route {res['route']} "
                f"--emit-c {args.emit_c}{flags}"]
        emit_c(args.emit_c, n, res["P"], res["qs"], res["qds"], reps, red, info,
               full_g=args.emit_full_g)
        print(f"wrote {args.emit_c}")
    if args.check:
        other = "plain" if args.route == "kane" else "kane"
        res2 = report_route(other, n, args)
        kane, plain = (res, res2) if args.route == "kane" else (res2, res)
        if args.route == "lagrange":
            kane, plain = res2, res
        ok = check(n, kane, plain, args.emit_c)
        return 0 if ok else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
