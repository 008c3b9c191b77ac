"""The dense QP solver of src/control/qp (docs/qp.md §6) against cvxopt's interior-point
solver on 10,000 random seeded force-allocation problems, feasible and infeasible: the
same status, the same optimum, the same active set.

    PYTHONPATH=python:build/python /usr/bin/python3 -m pytest -s tests/python/test_dense_qp.py

The problems have the allocation's shape (docs/model.md §19): 3n link forces for n = 2..12 links,
3 to 6 equalities (the first rows of the wrench map P: Σ μ_i, then Σ r_i × μ_i), per link a
lower and an upper bound on the force along a tilted cone axis and the four or eight faces
of a friction pyramid around it (6 or 10 inequalities per link, up to 120);
G = 2(1 + s)I, half of them plus a dense positive semidefinite term, and a = −2 s μ_prev.
Half of the wrenches are scaled by 1.5 to 5, most of those past what the bounds carry.

How the two are compared (docs/qp.md §6):

* Status. cvxopt's QP solver has no infeasibility certificate (coneqp ends "optimal" or
  "unknown"), and its interior-point LP solver stalls on a feasibility problem, whose
  solutions are not unique. Feasibility is decided by the phase-one LP
  t* = min t s.t. Ce x = be, Ci x + t ≥ bi, t ≥ −1, solved by GLPK's simplex method through
  cvxopt (solvers.lp(solver="glpk")): feasible iff t* ≤ 0. Every |t*| is asserted above
  1e-6, far above GLPK's and our tolerances, so that no verdict is a matter of rounding
  (the smallest is printed: 2.8e-4 over the 10,000). Ours must say "infeasible" exactly
  when t* > 0.
* Active set. At cvxopt's end point every inequality has slack s_i ≥ 0 and multiplier
  z_i ≥ 0 with s_i z_i at the gap's level; inequality i is taken as active when z_i > s_i.
  That needs no threshold of its own and is unambiguous when the larger of the two is far
  above the smaller: the test asserts the ratio exceeds 1e3 on every constraint (strict
  complementarity; the smallest ratio is printed, 3.85e4) and that our active set is
  exactly cvxopt's.
* Optimum. cvxopt, asked for 1e-12 (abstol, reltol, feastol), stops where its x is within
  about 4e-9 of |x| (the largest relative error is printed): not enough to check ours to
  1e-8 with a margin. On 34 problems, with multipliers in the thousands, it ends
  "unknown" a step short of 1e-12, its relative dual residual stuck near 1e-7; such a
  point is taken when its gap and primal residual are within 1e-9 and its dual residual
  within 1e-6 (converged()), and checked like the others by the polishing. Its answer is therefore polished: the equality-constrained KKT
  system of its active set solved directly (numpy), which is the exact optimum when that
  set is right, as the test checks (the polished point primal feasible and its
  multipliers ≥ 0 to 1e-9). Ours must agree with the polished point to
  1e-8·max(1, |x|∞) in x and 1e-8·max(1, |f|) in the objective, and with cvxopt's raw x
  to 1e-7·max(1, |x|∞) (its measured accuracy with a margin). Ours must also meet the
  KKT conditions to 1e-9 relative to the size of their terms, and give the same answer
  warm started from a wrong guess, and in no step from its own active set.
"""

import time

import numpy as np
import pytest

from conftest import require_core

require_core()

from cvxopt import matrix, solvers  # noqa: E402  (python3-cvxopt)

from multilift import _multilift  # noqa: E402

PROBLEMS = 10_000
SEED = 29
# cvxopt's tolerances as tight as it converges at: absolute and relative gap, feasibility.
TIGHT = {"show_progress": False, "abstol": 1e-12, "reltol": 1e-12, "feastol": 1e-12,
         "maxiters": 200}

def skew(r):
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def allocation_problem(rng):
    """One problem: G, a, Ce, be, Ci, bi (constraints Ce x = be, Ci x >= bi)."""
    links = int(rng.integers(2, 13))
    nv = 3 * links
    r = rng.uniform(-0.5, 0.5, (links, 3))
    wrench = np.zeros((6, nv))
    for i in range(links):
        wrench[:3, 3 * i:3 * i + 3] = np.eye(3)
        wrench[3:, 3 * i:3 * i + 3] = skew(r[i])
    # Two links cannot make a moment about the line through their attachment points: P
    # has rank 5 for n = 2, and cvxopt needs independent equalities.
    me = int(rng.integers(3, 7 if links > 2 else 6))
    Ce = wrench[:me]
    t_min, t_max, k = 0.5, 10.0, 0.6
    rows, rhs = [], []
    mu0 = np.zeros(nv)
    for i in range(links):
        axis = np.array([*rng.normal(0.0, 0.15, 2), 1.0])
        axis /= np.linalg.norm(axis)
        e1 = np.cross(axis, [0.0, 1.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(axis, e1)
        t = rng.uniform(t_min + 0.5, t_max - 0.5)
        h = rng.uniform(-1.0, 1.0, 2) * 0.5 * k * t
        mu0[3 * i:3 * i + 3] = t * axis + h[0] * e1 + h[1] * e2

        def add(c, b):
            row = np.zeros(nv)
            row[3 * i:3 * i + 3] = c
            rows.append(row)
            rhs.append(b)

        add(axis, t_min)
        add(-axis, -t_max)
        # The friction pyramid: four faces at a random heading, or eight.
        heading = rng.uniform(0.0, 2.0 * np.pi)
        faces = 8 if rng.uniform() < 0.5 else 4
        for j in range(faces):
            th = heading + 2.0 * np.pi * j / faces
            add(k * axis - (np.cos(th) * e1 + np.sin(th) * e2), 0.0)
    Ci = np.array(rows)
    bi = np.array(rhs)
    be = Ce @ mu0  # met by mu0, which satisfies every bound
    if rng.uniform() < 0.5:
        be = be * rng.uniform(1.5, 5.0)
    s = rng.uniform(0.0, 2.0)
    G = 2.0 * (1.0 + s) * np.eye(nv)
    if rng.uniform() < 0.5:
        W = rng.normal(0.0, 1.0, (nv, nv))
        G += 0.4 * W @ W.T / nv
    a = -2.0 * s * (mu0 + rng.normal(0.0, 1.0, nv))
    return G, a, Ce, be, Ci, bi


def cvxopt_qp(G, a, Ce, be, Ci, bi, options):
    return solvers.qp(matrix(G), matrix(a), matrix(-Ci), matrix(-bi), matrix(Ce), matrix(be),
                      options=options)


def converged(sol):
    """Whether a point where cvxopt stopped short of the tight tolerances ("unknown": a
    singular KKT matrix) is accurate anyway. On the problems whose wrench is near what the
    bounds carry, with multipliers in the thousands, its relative dual residual stops
    falling at 1e-7 to 1e-6 while gap and primal residual reach 1e-14 and x is within
    1e-9 of the polished point; such a point is taken (relative gap and primal residual
    within 1e-9, dual residual within 1e-6), its active set then checked by polishing."""
    return (sol["relative gap"] is not None and sol["relative gap"] < 1e-9 and
            sol["primal infeasibility"] < 1e-9 and sol["dual infeasibility"] < 1e-6)


def cvxopt_margin(Ce, be, Ci, bi):
    """The feasibility margin t* = min t over Ce x = be, Ci x + t >= bi, t >= -1, by GLPK's
    simplex method through cvxopt: t* <= 0 when some x meets every constraint, and t* > 0
    is the least violation every x leaves. cvxopt's own interior-point LP solver stalls
    on this problem (its solutions in x are not unique: "singular KKT matrix")."""
    m, n = Ci.shape
    Gl = np.zeros((m + 1, n + 1))
    Gl[:m, :n] = -Ci
    Gl[:m, n] = -1.0
    Gl[m, n] = -1.0
    hl = np.concatenate([-bi, [1.0]])
    Al = np.hstack([Ce, np.zeros((Ce.shape[0], 1))])
    c = np.zeros(n + 1)
    c[n] = 1.0
    lp = solvers.lp(matrix(c), matrix(Gl), matrix(hl), matrix(Al), matrix(be), solver="glpk",
                    options={"glpk": {"msg_lev": "GLP_MSG_OFF"}})
    assert lp["status"] == "optimal", lp["status"]
    return float(lp["x"][n])


def polish(G, a, Ce, be, Ci, bi, active):
    """The minimiser with Ce and Ci[active] held as equalities: x, λ, μ (full length)."""
    A = np.vstack([Ce, Ci[active]])
    b = np.concatenate([be, bi[active]])
    n, m = G.shape[0], A.shape[0]
    K = np.block([[G, -A.T], [A, np.zeros((m, m))]])
    sol = np.linalg.solve(K, np.concatenate([-a, b]))
    mu = np.zeros(Ci.shape[0])
    mu[active] = sol[n + Ce.shape[0]:]
    return sol[:n], sol[n:n + Ce.shape[0]], mu


def objective(G, a, x):
    return 0.5 * x @ G @ x + a @ x


def compare(G, a, Ce, be, Ci, bi):
    ours = _multilift._qp_solve(G, a, Ce, be, Ci, bi)
    rec = {"ours": ours["status"], "n": G.shape[0], "mi": Ci.shape[0]}
    # Warm started from a wrong guess (the active set with up to three inactive
    # inequalities, or every inequality when there is no solution) the answer is the
    # cold one; from its own active set it takes no step (docs/qp.md §4).
    if ours["status"] == "optimal":
        inactive = [i for i in range(Ci.shape[0]) if i not in ours["active"]]
        guess = inactive[:3] + list(ours["active"])
    else:
        guess = list(range(Ci.shape[0]))
    warm = _multilift._qp_solve(G, a, Ce, be, Ci, bi, warm=guess)
    rec["warm_same"] = warm["status"] == ours["status"] and (
        ours["status"] != "optimal" or
        np.max(np.abs(warm["x"] - ours["x"])) <= 1e-10 * max(1.0, np.max(np.abs(ours["x"]))))
    if ours["status"] == "optimal":
        own = _multilift._qp_solve(G, a, Ce, be, Ci, bi, warm=list(ours["active"]))
        rec["warm_same"] = rec["warm_same"] and own["iterations"] == 0 and np.max(
            np.abs(own["x"] - ours["x"])) <= 1e-10 * max(1.0, np.max(np.abs(ours["x"])))
    rec["margin"] = cvxopt_margin(Ce, be, Ci, bi)
    rec["feasible"] = rec["margin"] <= 0.0
    if not rec["feasible"]:
        return rec
    sol = cvxopt_qp(G, a, Ce, be, Ci, bi, TIGHT)
    rec["stalled"] = sol["status"] != "optimal" and converged(sol)
    assert sol["status"] == "optimal" or rec["stalled"], "cvxopt fails on a feasible problem"
    if ours["status"] != "optimal":
        return rec
    x_cvx = np.array(sol["x"]).ravel()
    z = np.array(sol["z"]).ravel()
    s = np.array(sol["s"]).ravel()
    cvx_active = np.flatnonzero(z > s)
    big, small = np.maximum(z, s), np.minimum(z, s)
    rec["separation"] = float(np.min(big / np.maximum(small, 1e-300))) if len(z) else np.inf
    rec["same_active"] = sorted(ours["active"]) == cvx_active.tolist()
    xp, lam_p, mu_p = polish(G, a, Ce, be, Ci, bi, cvx_active)
    rec["polish_primal"] = float(max(0.0, np.max(bi - Ci @ xp)))
    rec["polish_dual"] = float(max(0.0, -np.min(mu_p))) if len(mu_p) else 0.0
    x = ours["x"]
    scale = max(1.0, np.max(np.abs(xp)))
    grad = G @ x + a - Ce.T @ ours["lam"] - Ci.T @ ours["mu"]
    terms = max(1.0, np.max(np.abs(G @ x)), np.max(np.abs(a)),
                np.max(np.abs(Ci.T @ ours["mu"])))
    slack = Ci @ x - bi
    rec["kkt"] = max(np.max(np.abs(grad)) / terms,
                     np.max(np.abs(Ce @ x - be)) / scale,
                     max(0.0, -np.min(slack)) / scale,
                     max(0.0, -np.min(ours["mu"])) / terms,
                     np.max(np.abs(ours["mu"] * slack)) / (terms * scale))
    fp = objective(G, a, xp)
    rec["dx_polished"] = float(np.max(np.abs(x - xp))) / scale
    rec["df_polished"] = abs(ours["objective"] - fp) / max(1.0, abs(fp))
    rec["dx_raw"] = float(np.max(np.abs(x - x_cvx))) / scale
    rec["df_raw"] = abs(ours["objective"] - sol["primal objective"]) / max(1.0, abs(fp))
    rec["dmu_polished"] = float(np.max(np.abs(ours["mu"] - mu_p), initial=0.0)) / scale
    return rec


def compare_all(count=PROBLEMS, seed=SEED):
    rng = np.random.default_rng(seed)
    return [compare(*allocation_problem(rng)) for _ in range(count)]


def summary(recs, out):
    opt = [r for r in recs if "dx_polished" in r]
    infeasible = sum(1 for r in recs if not r["feasible"])
    out(f"{len(recs)} problems: {len(opt)} optimal, {infeasible} infeasible (GLPK's "
        f"phase-one LP through cvxopt); "
        f"cvxopt stalled short of 1e-12 but converged on "
        f"{sum(1 for r in recs if r.get('stalled'))}")
    m = np.array([r["margin"] for r in recs])
    out(f"  LP margin t*: infeasible from {m[m > 0].min():.2e}, feasible from "
        f"{m[m <= 0].max():.2e}")
    if opt:
        for key in ("kkt", "dx_polished", "df_polished", "dmu_polished", "dx_raw", "df_raw",
                    "polish_primal", "polish_dual"):
            v = np.array([r[key] for r in opt])
            out(f"  {key}: max {v.max():.2e}, median {np.median(v):.2e}")
        sep = np.array([r["separation"] for r in opt])
        out(f"  z/s separation: min {sep.min():.2e}, median {np.median(sep):.2e}; "
            f"active sets equal in {sum(r['same_active'] for r in opt)}/{len(opt)}")


@pytest.fixture(scope="module")
def records():
    t0 = time.perf_counter()
    recs = compare_all()
    summary(recs, print)
    print(f"  ({time.perf_counter() - t0:.1f} s)")
    return recs


def test_a_mix_of_feasible_and_infeasible_problems(records):
    infeasible = sum(1 for r in records if not r["feasible"])
    assert len(records) == PROBLEMS
    assert 0.15 * PROBLEMS < infeasible < 0.5 * PROBLEMS
    assert min(abs(r["margin"]) for r in records) > 1e-6


def test_same_status(records):
    wrong = [(i, r["ours"], r["feasible"]) for i, r in enumerate(records)
             if (r["ours"] == "optimal") != r["feasible"] or
             r["ours"] not in ("optimal", "infeasible")]
    assert not wrong


def test_cvxopt_active_sets_are_unambiguous_and_exact(records):
    opt = [r for r in records if "dx_polished" in r]
    assert min(r["separation"] for r in opt) > 1e3
    # The polished point of cvxopt's active set is the optimum: feasible, μ ≥ 0.
    assert max(r["polish_primal"] for r in opt) < 1e-9
    assert max(r["polish_dual"] for r in opt) < 1e-9


def test_same_active_set(records):
    wrong = [i for i, r in enumerate(records) if "same_active" in r and not r["same_active"]]
    assert not wrong


def test_warm_starts_give_the_cold_answer(records):
    assert all(r["warm_same"] for r in records)


def test_ours_meets_the_kkt_conditions(records):
    assert max(r["kkt"] for r in records if "kkt" in r) < 1e-9


def test_same_optimum(records):
    opt = [r for r in records if "dx_polished" in r]
    assert max(r["dx_polished"] for r in opt) < 1e-8
    assert max(r["df_polished"] for r in opt) < 1e-8
    assert max(r["dx_raw"] for r in opt) < 1e-7
