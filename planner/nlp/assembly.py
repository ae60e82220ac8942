"""The NLP's functions assembled from small bodies, each differentiated once (issue 12: the build).

A *body* is one call of a constraint family (or of a cost term, or of a reported
quantity): an SX function of its local inputs ``z``, which are entries of the value
vector ``v = [x; p; 0]`` (decision variables, parameters, and a zero for inputs a
call does not have, e.g. the arc parameter of a pad in the air). A `Template`
collects the named fields of ``z`` and, for every call, the index of each entry in
``v``; a `Body` is the template's SX expression mapped over its calls.

The NLP's Jacobian and Lagrangian Hessian are then sums over the calls of the body's
own derivatives, moved to the decision variables by the gather: entry ``(r, j)`` of a
call's Jacobian is entry ``(row of r, v-index of z_j)`` of the NLP's, and entry
``(i, j)`` of a call's Hessian adds to ``(v-index of z_i, v-index of z_j)``. Entries on
parameters are dropped, entries on the same decision variable are summed (`_scatter`),
so the symbolic work is one differentiation per body, and the work that grows with the
plan is numpy bookkeeping at build time and sparse sums at run time. The full local
Hessian is scattered and its upper triangle kept, so two local inputs that gather the
same variable add both their cross terms.
"""

import casadi as ca
import numpy as np

from planner.nlp import derivative_cache


class Template:
    """The local inputs of a body: named SX fields, each with its ``v``-index in every call."""

    def __init__(self, count, nx):
        self.count, self.nx = count, nx
        self._fields = []           # (symbol, index (size, count))
        self._params = {}

    def field(self, name, index):
        """An SX column of the entries ``index`` of ``v``: (size, count), or (size,) for the same in every call."""
        index = np.asarray(index, dtype=np.int64)
        if index.ndim == 1:
            index = np.repeat(index[:, None], self.count, axis=1)
        if index.shape[1] != self.count:
            raise RuntimeError(f"field {name!r}: {index.shape[1]} calls, expected {self.count}")
        symbol = ca.SX.sym(name, index.shape[0])
        self._fields.append((symbol, index))
        return symbol

    def param(self, indices, name):
        """The parameter block ``name`` (one field per template, shared by its knot views)."""
        if name not in self._params:
            block = indices.p(name)
            self._params[name] = ca.reshape(self.field(name, block.ravel(order="F")), *block.shape)
        return self._params[name]

    def inputs(self):
        """``(z, gather (size, count), rows of z that gather a decision variable in some call)``.

        Only those rows are differentiated: a pad's segment direction, a contact's normal or
        friction coefficient are parameters in every call.
        """
        if not self._fields:
            return ca.SX(0, 1), np.zeros((0, self.count), dtype=np.int64), np.zeros(0, dtype=np.int64)
        z = ca.vertcat(*[s for s, _ in self._fields])
        gather = np.vstack([i for _, i in self._fields])
        return z, gather, np.flatnonzero((gather < self.nx).any(axis=1))


class Derivatives:
    """The SX functions of one body expression: values, values with Jacobian nonzeros, Hessian nonzeros,
    and the local (row, column) of each nonzero.

    Built once per distinct expression (`derivatives_of`); the bodies of every structure share them.
    """

    PATTERNS = ("jacobian_rows", "jacobian_cols", "hessian_rows", "hessian_cols")

    def __init__(self, entries, variable):
        self.variable = variable
        self.function, self.jacobian, self.hessian = entries["function"], entries["jacobian"], entries["hessian"]
        for name in self.PATTERNS:
            setattr(self, name, np.asarray(entries[name], dtype=np.int64))
        self._maps = {}

    @staticmethod
    def build(name, z, out, variable):
        """The entries of `Derivatives` for ``out``: one differentiation, in the rows ``variable`` of z."""
        zv = z[variable.tolist()] if len(variable) else ca.SX(0, 1)
        options = {"cse": True}     # fewer instructions where a twin repeats a subexpression
        jacobian = ca.jacobian(out, zv)
        seed = ca.SX.sym("seed", out.numel())
        hessian = ca.hessian(ca.dot(seed, out), zv)[0] if len(variable) else ca.SX(0, 0)
        entries = {"function": ca.Function(name, [z], [out], options),
                   "jacobian": ca.Function(name + "_jac", [z], [ca.vertcat(out, *jacobian.nonzeros())], options),
                   "hessian": ca.Function(name + "_hess", [z, seed], [ca.vertcat(ca.SX(0, 1), *hessian.nonzeros())],
                                          options)}
        for prefix, matrix in (("jacobian", jacobian), ("hessian", hessian)):
            rows, cols = matrix.sparsity().get_triplet()
            entries[f"{prefix}_rows"], entries[f"{prefix}_cols"] = list(rows), list(cols)
        return entries

    def mapped(self, function, count):
        """``function.map(count)``, built once per count."""
        key = (function.name(), count)
        if key not in self._maps:
            self._maps[key] = function.map(count)
        return self._maps[key]


_DERIVATIVES = {}


def derivatives_of(name, z, out, variable):
    """The `Derivatives` of ``out`` (SX of the symbols ``z``), differentiated in the rows ``variable`` of z.

    Cached by the expression itself, in memory and on disk (`planner.nlp.derivative_cache`): a body repeated
    in another structure, or in another process, is not differentiated again.
    """
    key = ca.Function(name, [z], [out]).serialize() + "\nvariable " + " ".join(map(str, variable.tolist()))
    if key not in _DERIVATIVES:
        entries = derivative_cache.load(key)
        if entries is None:
            entries = Derivatives.build(name, z, out, variable)
            derivative_cache.store(key, entries)
        _DERIVATIVES[key] = Derivatives(entries, variable)
    return _DERIVATIVES[key]


class Body:
    """An SX expression of a `Template`, one column of ``out`` per call, with its `Derivatives`."""

    def __init__(self, name, template, out):
        z, self.gather, variable = template.inputs()
        out = ca.vec(ca.SX(out))
        self.name, self.count, self.size = name, template.count, out.numel()
        self.derivatives = derivatives_of(name, z, out, variable)
        self._inputs = None          # (v, its MX gather), shared by every function built from one v

    def evaluate(self, function, v, *seeds):
        """``function`` of `derivatives` mapped over the calls, from the value vector ``v`` (MX)."""
        return self.derivatives.mapped(function, self.count)(self.inputs(v), *seeds)

    def inputs(self, v):
        """The (size of z, count) MX matrix of every call's inputs from the value vector ``v``."""
        if self._inputs is None or self._inputs[0] is not v:
            self._inputs = v, ca.reshape(v.nz[self.gather.ravel(order="F").tolist()], *self.gather.shape)
        return self._inputs[1]

    def values(self, v):
        """All calls' outputs, (size, count)."""
        return self.evaluate(self.derivatives.function, v)

    def values_and_jacobian(self, v):
        """``(outputs (size, count), Jacobian nonzeros (nnz, count))`` of all calls."""
        both = self.evaluate(self.derivatives.jacobian, v)
        return both[:self.size, :], both[self.size:, :]

    def jacobian_triplets(self, row_offset):
        """(global rows, v-index columns) of every call's Jacobian nonzeros, call-major."""
        d = self.derivatives
        calls = np.arange(self.count)
        rows = (row_offset + self.size * calls[:, None] + d.jacobian_rows[None, :]).ravel()
        cols = self.gather[d.variable[d.jacobian_cols], :].T.ravel()
        return rows, cols

    def hessian_triplets(self):
        """(v-index rows, v-index columns) of every call's Hessian nonzeros, call-major."""
        d = self.derivatives
        local = self.gather[d.variable]
        return local[d.hessian_rows, :].T.ravel(), local[d.hessian_cols, :].T.ravel()


def _concatenate(arrays):
    return np.concatenate(arrays) if arrays else np.zeros(0, dtype=np.int64)


def _scatter(rows, cols, keep, shape):
    """The sparsity of the sum of triplets ``(rows, cols)[keep]`` and the 0/1 matrix adding them into its nonzeros."""
    kept = np.flatnonzero(keep)
    keys = cols[kept] * shape[0] + rows[kept]                 # column-major: CasADi's nonzero order
    unique, position = np.unique(keys, return_inverse=True)
    colind = np.searchsorted(unique // shape[0], np.arange(shape[1] + 1))
    sparsity = ca.Sparsity(shape[0], shape[1], colind.tolist(), (unique % shape[0]).tolist())
    adding_colind = np.zeros(len(rows) + 1, dtype=np.int64)
    adding_colind[kept + 1] = 1
    adding = ca.Sparsity(len(unique), len(rows), np.cumsum(adding_colind).tolist(), position.tolist())
    return sparsity, ca.DM(adding, 1.0)


class Assembly:
    """The NLP functions of constraint bodies ``rows`` (stacked in order) and cost bodies ``costs``.

    ``costs``: (Body, v-index of its weight): the objective is the weighted sum of every call's output.
    """

    def __init__(self, nx, np_, rows, costs):
        self.nx, self.np = nx, np_
        self.x, self.p = ca.MX.sym("x", nx), ca.MX.sym("p", np_)
        self.v = ca.vertcat(self.x, self.p, ca.MX.zeros(1, 1))     # dense: every entry a nonzero
        self.rows, self.costs = rows, costs
        self.ng = sum(b.size * b.count for b in rows)

    def _stack(self, parts):
        parts = [ca.vec(p) for p in parts if p.numel()]
        return ca.vertcat(*parts) if parts else ca.MX(0, 1)

    def _weight(self, index):
        return self.v.nz[int(index)]

    def objective(self):
        return sum((self._weight(w) * ca.sum2(ca.sum1(b.values(self.v))) for b, w in self.costs), ca.MX(0))

    def constraints(self):
        return self._stack([b.values(self.v) for b in self.rows])

    def jacobian(self, bodies, size):
        """``(values, Jacobian)`` of ``bodies`` stacked: their outputs (size x 1) and the sparse Jacobian with
        respect to x (size x nx), from one evaluation of each body."""
        rows, cols, values, nonzeros, offset = [], [], [], [], 0
        for b in bodies:
            r, c = b.jacobian_triplets(offset)
            rows.append(r), cols.append(c)
            offset += b.size * b.count
            out, jacobian = b.values_and_jacobian(self.v)
            values.append(out), nonzeros.append(jacobian)
        rows, cols = _concatenate(rows), _concatenate(cols)
        sparsity, adding = _scatter(rows, cols, cols < self.nx, (size, self.nx))
        jacobian = ca.MX(sparsity, ca.mtimes(adding, self._stack(nonzeros))) if sparsity.nnz() else ca.MX(size, self.nx)
        return self._stack(values), jacobian

    def gradient(self):
        """``(objective, its gradient with respect to x, dense)``."""
        f, parts, cols = ca.MX(0), [], []
        for b, w in self.costs:
            out, jacobian = b.values_and_jacobian(self.v)
            f += self._weight(w) * ca.sum2(ca.sum1(out))
            parts.append(self._weight(w) * jacobian)
            cols.append(b.jacobian_triplets(0)[1])
        cols = _concatenate(cols)
        sparsity, adding = _scatter(np.zeros_like(cols), cols, cols < self.nx, (1, self.nx))
        return f, ca.densify(ca.MX(sparsity, ca.mtimes(adding, self._stack(parts))).T)

    def hessian(self, lam_f, lam_g):
        """The upper triangle of the Hessian of ``lam_f f + lam_g' g`` with respect to x."""
        parts, rows, cols, offset = [], [], [], 0
        seeded = []
        for b in self.rows:
            seeded.append((b, ca.reshape(lam_g[offset:offset + b.size * b.count], b.size, b.count)))
            offset += b.size * b.count
        seeded += [(b, ca.repmat(lam_f * self._weight(w), b.size, b.count)) for b, w in self.costs]
        for b, seeds in seeded:
            parts.append(b.evaluate(b.derivatives.hessian, self.v, seeds))
            r, c = b.hessian_triplets()
            rows.append(r), cols.append(c)
        rows, cols = _concatenate(rows), _concatenate(cols)
        keep = (rows < self.nx) & (cols < self.nx) & (rows <= cols)
        sparsity, adding = _scatter(rows, cols, keep, (self.nx, self.nx))
        return ca.MX(sparsity, ca.mtimes(adding, self._stack(parts))) if sparsity.nnz() else ca.MX(self.nx, self.nx)

    def nlp_functions(self):
        """``(nlp, grad_f, jac_g, hess_lag)``: the CasADi Functions Ipopt's interface asks for."""
        x, p = self.x, self.p
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", self.ng)
        nlp = ca.Function("climb_nlp", [x, p], [self.objective(), self.constraints()], ["x", "p"], ["f", "g"])
        grad = ca.Function("climb_grad_f", [x, p], list(self.gradient()), ["x", "p"], ["f", "grad_f_x"])
        jac = ca.Function("climb_jac_g", [x, p], list(self.jacobian(self.rows, self.ng)), ["x", "p"],
                          ["g", "jac_g_x"])
        hess = ca.Function("climb_hess_lag", [x, p, lam_f, lam_g], [self.hessian(lam_f, lam_g)],
                           ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"])
        return nlp, grad, jac, hess
