#!/usr/bin/env python3
"""Reference values for the DARE with a cross term (tests/control/test_dare_trust.cpp).

Regenerate: python3 tests/data/control/dlqr_cross_term.py > tests/data/control/dlqr_cross_term.json
scipy.linalg.solve_discrete_are(a, b, q, r, s=s) solves
  P = A'PA - (A'PB + S)(R + B'PB)^-1 (B'PA + S') + Q,   K = (R + B'PB)^-1 (B'PA + S'),
MATLAB/Octave dlqr(A, B, Q, R, N) with N = S.
"""
import json
import numpy as np
import scipy
import scipy.linalg as la

cases = []
# 1. Two states, one input: an unstable discretised double integrator with a cross term.
A = np.array([[1.1, 0.1], [0.0, 0.95]])
B = np.array([[0.0], [0.1]])
Q = np.array([[2.0, 0.3], [0.3, 1.0]])
R = np.array([[0.5]])
S = np.array([[0.2], [-0.1]])
cases.append(("two_state", A, B, Q, R, S))
# 2. Three states, two inputs, fixed seed.
rng = np.random.default_rng(14)
A = rng.standard_normal((3, 3))
A *= 1.2 / max(abs(np.linalg.eigvals(A)))
B = rng.standard_normal((3, 2))
M = rng.standard_normal((5, 5))
W = M @ M.T + 0.1 * np.eye(5)  # [Q S; S' R] positive definite by construction
cases.append(("three_state_two_input", A, B, W[:3, :3], W[3:, 3:], W[:3, 3:]))

out = {"meta": {"generated_by": "scipy %s / numpy %s: solve_discrete_are(A, B, Q, R, s=S)"
                % (scipy.__version__, np.__version__),
                "convention": "K = (R + B'PB)^-1 (B'PA + S'), u = -K x"},
       "vectors": []}
for name, A, B, Q, R, S in cases:
    P = la.solve_discrete_are(A, B, Q, R, s=S)
    K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A + S.T)
    out["vectors"].append({n: v.tolist() for n, v in
                           dict(A=A, B=B, Q=Q, R=R, S=S, P=P, K=K).items()} | {"name": name})
print(json.dumps(out, indent=1))
