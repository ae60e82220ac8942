"""The NLP's derivatives assembled from its bodies (`planner.nlp.assembly`) against CasADi's own AD of the whole NLP.

The reference writes every constraint and cost body of a transcription, call by call, as one SX graph in
the decision vector (what the transcription did before issue 12) and lets CasADi differentiate it; the
assembled Jacobian, gradient and Lagrangian Hessian must have the same values, and no structural
nonzero of the reference may be missing from the assembled pattern.
"""

import casadi as ca
import numpy as np
import pytest

from planner.nlp.assembly import Template, _scatter
from planner.nlp.cost import TERMS
from planner.nlp.solve import bounds, parameters

from tests.planning import guess_transcription


def _whole_graph(transcription):
    """(x, p, f, g) as one SX graph: every body called on its gathered entries of v = [x; p; 0]."""
    nx, npar = transcription.x_layout.size, transcription.p_layout.size
    x, p = ca.SX.sym("x", nx), ca.SX.sym("p", npar)
    v = ca.vertcat(x, p, 0)

    def calls(body):
        return [body.derivatives.function(v[body.gather[:, c].tolist()]) for c in range(body.count)]

    g = ca.vertcat(*[out for rows in transcription.rows for out in calls(rows.body)])
    weights = p[transcription.p_layout.indices("weights").ravel().tolist()]
    f = sum(weights[TERMS.index(name)] * ca.sum1(ca.vertcat(*calls(body))) for name, body in transcription.costs)
    return x, p, f, g


@pytest.mark.parametrize("name", ["zigzag_30", "stairs"])
def test_assembled_derivatives_equal_whole_graph_ad(name):
    scenario, transcription, x0 = guess_transcription(name)
    x, p, f, g = _whole_graph(transcription)
    lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", g.numel())
    reference = ca.Function("reference", [x, p, lam_f, lam_g],
                            [f, g, ca.gradient(f, x), ca.jacobian(g, x),
                             ca.triu(ca.hessian(lam_f * f + ca.dot(lam_g, g), x)[0])])
    nlp, grad_f, jac_g, hess_lag = transcription.nlp_functions
    rng = np.random.default_rng(7)
    pvalue = parameters(scenario, transcription)
    lower, upper = bounds(scenario, transcription)
    for trial in range(3):
        xv = np.clip(x0 + 0.05 * rng.standard_normal(x0.shape), lower, upper)
        lf, lg = rng.uniform(0.5, 2.0), rng.standard_normal(len(transcription.lbg))
        f_ref, g_ref, grad_ref, jac_ref, hess_ref = reference(xv, pvalue, lf, lg)
        f_new, g_new = nlp(xv, pvalue)
        _, grad_new = grad_f(xv, pvalue)
        _, jac_new = jac_g(xv, pvalue)
        hess_new = hess_lag(xv, pvalue, lf, lg)
        assert float(f_new) == pytest.approx(float(f_ref), rel=1e-12, abs=1e-12)
        for new, ref in ((g_new, g_ref), (grad_new, grad_ref), (jac_new, jac_ref), (hess_new, hess_ref)):
            new, ref = ca.DM(new), ca.DM(ref)
            assert new.shape == ref.shape
            scale = max(1.0, float(ca.norm_inf(ref)))
            assert float(ca.norm_inf(ca.densify(new) - ca.densify(ref))) <= 1e-10 * scale
        # every structural nonzero of the reference is in the assembled pattern (values may be 0 elsewhere)
        for new, ref in ((jac_new, jac_ref), (hess_new, hess_ref)):
            missing = set(zip(*ca.DM(ref).sparsity().get_triplet())) - set(zip(*ca.DM(new).sparsity().get_triplet()))
            assert not missing, sorted(missing)[:5]


def test_scatter_sums_duplicates_and_drops_what_is_not_kept():
    rows, cols = np.array([0, 2, 0, 1, 2]), np.array([1, 0, 1, 1, 2])
    keep = np.array([True, True, True, False, True])
    sparsity, adding = _scatter(rows, cols, keep, (3, 3))
    assert sorted(zip(*sparsity.get_triplet())) == [(0, 1), (2, 0), (2, 2)]
    values = np.array([1.0, 10.0, 100.0, 1000.0, 10000.0])
    matrix = ca.DM(sparsity, ca.mtimes(adding, ca.DM(values)))
    assert np.array_equal(np.array(matrix), [[0, 101, 0], [0, 0, 0], [10, 0, 10000]])


def test_template_fields_gather_their_entries_per_call():
    template = Template(3, nx=5)
    template.field("a", np.array([[0, 1, 2], [3, 4, 5]]))
    template.field("b", np.array([7]))                     # the same entry in every call: a parameter
    z, gather, variable = template.inputs()
    assert z.shape == (3, 1)
    assert gather.tolist() == [[0, 1, 2], [3, 4, 5], [7, 7, 7]]
    assert variable.tolist() == [0, 1]                      # row 1 gathers x in calls 0 and 1 (indices < 5)
