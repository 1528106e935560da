//! The sparse NLP assembler: stacks small constraint blocks into one problem with exact sparse
//! derivatives.
//!
//! A block is a [`BlockFunction`], written once over any [`Scalar`], recorded once on a [`Tape`]
//! and then evaluated at many places (instances) of the variable vector, each with its own
//! parameters and its own rows. The assembler owns the row layout, the merged Jacobian pattern
//! and the merged lower-triangular Hessian pattern, and evaluates values and derivatives. It knows
//! nothing of gaits: the transcription decides which blocks go where.

use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::Mutex;

use rayon::prelude::*;

use crate::ad::Scalar;
use crate::ad::{AVar, Tape, TapePoint, Workspace};

/// A vector function `f(x; p)` of a few local variables `x` and parameters `p`, written once for
/// any scalar type.
pub trait BlockFunction {
    /// A key that identifies the function and every constant baked into it; blocks with equal
    /// keys share one tape.
    fn key(&self) -> String;
    /// Number of variables `x`.
    fn num_inputs(&self) -> usize;
    /// Number of parameters `p`.
    fn num_params(&self) -> usize {
        0
    }
    /// Evaluates `f(x; p)`, appending its outputs to `out`.
    fn eval<T: Scalar>(&self, x: &[T], p: &[T], out: &mut Vec<T>);
}

/// One use of a tape: which variables feed it, its parameters and its first row.
#[derive(Clone, Debug)]
struct Instance {
    tape: usize,
    inputs: Vec<usize>,
    params: Vec<f64>,
    row: usize,
    jacobian_offset: usize,
    hessian_offset: usize,
}

/// Builds the stacked problem: register blocks, then [`AssemblerBuilder::finish`].
pub struct AssemblerBuilder {
    num_variables: usize,
    tapes: Vec<Tape>,
    tape_index: HashMap<String, usize>,
    families: Vec<String>,
    instances: Vec<Instance>,
    objective: Option<Instance>,
    row_lower: Vec<f64>,
    row_upper: Vec<f64>,
    row_family: Vec<usize>,
}

impl AssemblerBuilder {
    /// A builder for a problem of `num_variables` variables.
    pub fn new(num_variables: usize) -> Self {
        AssemblerBuilder {
            num_variables,
            tapes: Vec::new(),
            tape_index: HashMap::new(),
            families: Vec::new(),
            instances: Vec::new(),
            objective: None,
            row_lower: Vec::new(),
            row_upper: Vec::new(),
            row_family: Vec::new(),
        }
    }

    fn family_index(&mut self, family: &str) -> usize {
        match self.families.iter().position(|n| n == family) {
            Some(i) => i,
            None => {
                self.families.push(family.to_string());
                self.families.len() - 1
            }
        }
    }

    fn tape_for<F: BlockFunction>(&mut self, f: &F) -> usize {
        let key = f.key();
        if let Some(&i) = self.tape_index.get(&key) {
            return i;
        }
        // Record at a generic, non-degenerate point; the functions have no value-dependent branches.
        let x0: Vec<f64> = (0..f.num_inputs()).map(|i| 0.3 + 0.01 * i as f64).collect();
        let p0: Vec<f64> = (0..f.num_params()).map(|i| 0.5 + 0.01 * i as f64).collect();
        let tape = Tape::record(&x0, &p0, |x: &[AVar], p: &[AVar]| {
            let mut out = Vec::new();
            f.eval(x, p, &mut out);
            out
        });
        self.tapes.push(tape);
        self.tape_index.insert(key, self.tapes.len() - 1);
        self.tapes.len() - 1
    }

    fn instance<F: BlockFunction>(&mut self, f: &F, inputs: Vec<usize>, params: Vec<f64>) -> Instance {
        assert_eq!(inputs.len(), f.num_inputs(), "block `{}`: wrong number of inputs", f.key());
        assert_eq!(params.len(), f.num_params(), "block `{}`: wrong number of parameters", f.key());
        debug_assert!(inputs.iter().all(|&i| i < self.num_variables));
        let tape = self.tape_for(f);
        Instance { tape, inputs, params, row: 0, jacobian_offset: 0, hessian_offset: 0 }
    }

    /// Adds the rows `lower <= f(x[inputs]; params) <= upper` of constraint family `family`
    /// (a name for reports); returns the index of the first row.
    pub fn constrain<F: BlockFunction>(
        &mut self,
        family: &str,
        f: &F,
        inputs: Vec<usize>,
        params: Vec<f64>,
        lower: &[f64],
        upper: &[f64],
    ) -> usize {
        let mut inst = self.instance(f, inputs, params);
        let family = self.family_index(family);
        let m = self.tapes[inst.tape].num_outputs();
        assert!(lower.len() == m && upper.len() == m, "block `{}`: {m} rows but {} bounds", f.key(), lower.len());
        inst.row = self.row_lower.len();
        self.row_lower.extend_from_slice(lower);
        self.row_upper.extend_from_slice(upper);
        self.row_family.extend(std::iter::repeat_n(family, m));
        let row = inst.row;
        self.instances.push(inst);
        row
    }

    /// Adds the rows `f(x[inputs]; params) = 0`.
    pub fn equal<F: BlockFunction>(&mut self, family: &str, f: &F, inputs: Vec<usize>, params: Vec<f64>) -> usize {
        let tape = self.tape_for(f);
        let m = self.tapes[tape].num_outputs();
        let zeros = vec![0.0; m];
        self.constrain(family, f, inputs, params, &zeros, &zeros)
    }

    /// Sets the objective, a block with one output.
    pub fn minimize<F: BlockFunction>(&mut self, f: &F, inputs: Vec<usize>, params: Vec<f64>) {
        let inst = self.instance(f, inputs, params);
        assert_eq!(self.tapes[inst.tape].num_outputs(), 1, "the objective has one output");
        self.objective = Some(inst);
    }

    /// Lays out the merged sparsity patterns.
    pub fn finish(self) -> Assembler {
        let mut instances = self.instances;
        let mut objective = self.objective.expect("the problem has an objective");
        let mut jacobian = Vec::new();
        let mut hessian_index: HashMap<(usize, usize), usize> = HashMap::new();
        let mut hessian = Vec::new();
        let mut hessian_slots = Vec::new();
        let mut slot_of = |(i, j): (usize, usize)| {
            let key = if i >= j { (i, j) } else { (j, i) };
            *hessian_index.entry(key).or_insert_with(|| {
                hessian.push(key);
                hessian.len() - 1
            })
        };
        let mut hessian_scratch_len = 0;
        for inst in instances.iter_mut().chain(std::iter::once(&mut objective)) {
            let tape = &self.tapes[inst.tape];
            inst.jacobian_offset = jacobian.len();
            for &(o, i) in tape.jacobian_pattern() {
                jacobian.push((inst.row + o, inst.inputs[i]));
            }
            inst.hessian_offset = hessian_scratch_len;
            hessian_scratch_len += tape.hessian_pattern().len();
            for &(i, j) in tape.hessian_pattern() {
                hessian_slots.push(slot_of((inst.inputs[i], inst.inputs[j])));
            }
        }
        // The objective's Jacobian entries are the gradient, not constraint rows.
        let gradient_len = self.tapes[objective.tape].jacobian_pattern().len();
        jacobian.truncate(jacobian.len() - gradient_len);
        Assembler {
            num_variables: self.num_variables,
            tapes: self.tapes,
            families: self.families,
            instances,
            objective,
            row_lower: self.row_lower,
            row_upper: self.row_upper,
            row_family: self.row_family,
            jacobian,
            hessian,
            hessian_slots,
            hessian_scratch: vec![0.0; hessian_scratch_len],
            points: Mutex::new(PointCache::default()),
        }
    }
}

thread_local! {
    /// The tape workspace, the gathered local inputs and an output buffer of this thread.
    static WORKSPACE: RefCell<(Workspace, Vec<f64>, Vec<f64>)> = RefCell::new((Workspace::default(), Vec::new(), Vec::new()));
}

/// The stacked problem: row bounds, merged patterns, and evaluation of values and derivatives.
pub struct Assembler {
    num_variables: usize,
    tapes: Vec<Tape>,
    families: Vec<String>,
    instances: Vec<Instance>,
    objective: Instance,
    row_lower: Vec<f64>,
    row_upper: Vec<f64>,
    row_family: Vec<usize>,
    jacobian: Vec<(usize, usize)>,
    hessian: Vec<(usize, usize)>,
    hessian_slots: Vec<usize>,
    hessian_scratch: Vec<f64>,
    /// Every constraint instance's tape point at the last `x` evaluated.
    points: Mutex<PointCache>,
}

/// The constraint instances' tape points at one `x`, shared by the calls at that `x`: Ipopt asks
/// for the constraints, their Jacobian and the Hessian at every accepted iterate, and the forward
/// pass (and the local partials) they need is the same.
#[derive(Default)]
struct PointCache {
    /// The variables of the current generation (compared bit for bit).
    x: Vec<f64>,
    /// Counts the distinct `x` seen; 0 means none.
    generation: u64,
    /// Each instance's point and the generation it was set at (set lazily, by the first call
    /// that needs it, so that a call interrupted by a panic leaves nothing stale behind).
    points: Vec<(u64, TapePoint)>,
}

impl PointCache {
    /// Makes `x` the current point, starting a new generation if it differs from the last.
    fn move_to(&mut self, x: &[f64], instances: usize) {
        let same = self.generation > 0
            && self.x.len() == x.len()
            && self.x.iter().zip(x).all(|(a, b)| a.to_bits() == b.to_bits());
        if !same {
            self.generation += 1;
            self.x.clear();
            self.x.extend_from_slice(x);
        }
        self.points.resize_with(instances, Default::default);
    }
}

/// Splits `values` into consecutive pieces of the given lengths.
fn split_lengths(mut values: &mut [f64], lengths: impl Iterator<Item = usize>) -> Vec<&mut [f64]> {
    let mut pieces = Vec::new();
    for n in lengths {
        let (a, b) = values.split_at_mut(n);
        pieces.push(a);
        values = b;
    }
    pieces
}

impl Assembler {
    /// Number of variables.
    pub fn num_variables(&self) -> usize {
        self.num_variables
    }

    /// Number of constraint rows.
    pub fn num_constraints(&self) -> usize {
        self.row_lower.len()
    }

    /// Lower and upper bounds of every row.
    pub fn row_bounds(&self) -> (&[f64], &[f64]) {
        (&self.row_lower, &self.row_upper)
    }

    /// Names of the constraint families, indexed by [`Assembler::row_family`].
    pub fn families(&self) -> &[String] {
        &self.families
    }

    /// Family index of each row.
    pub fn row_family(&self) -> &[usize] {
        &self.row_family
    }

    /// (row, variable) of each Jacobian non-zero.
    pub fn jacobian_structure(&self) -> &[(usize, usize)] {
        &self.jacobian
    }

    /// (row, column) with row >= column of each Hessian non-zero.
    pub fn hessian_structure(&self) -> &[(usize, usize)] {
        &self.hessian
    }

    fn tape(&self, inst: &Instance) -> &Tape {
        &self.tapes[inst.tape]
    }

    fn rows(&self, inst: &Instance) -> usize {
        self.tape(inst).num_outputs()
    }

    /// Evaluates one instance with the thread's workspace: `f(workspace, local inputs,
    /// parameters, output buffer)`, the buffer sized to the instance's outputs.
    fn with_local<R>(
        &self,
        inst: &Instance,
        x: &[f64],
        f: impl FnOnce(&mut Workspace, &[f64], &[f64], &mut [f64]) -> R,
    ) -> R {
        WORKSPACE.with(|cell| {
            let (ws, local, outputs) = &mut *cell.borrow_mut();
            local.clear();
            local.extend(inst.inputs.iter().map(|&i| x[i]));
            outputs.clear();
            outputs.resize(self.rows(inst), 0.0);
            f(ws, local, &inst.params, outputs)
        })
    }

    /// The objective.
    pub fn objective(&self, x: &[f64]) -> f64 {
        let inst = &self.objective;
        self.with_local(inst, x, |ws, local, p, y| {
            self.tape(inst).eval(ws, local, p, y);
            y[0]
        })
    }

    /// The objective's gradient.
    pub fn objective_gradient(&self, x: &[f64], grad: &mut [f64]) {
        let inst = &self.objective;
        let tape = self.tape(inst);
        let mut values = vec![0.0; tape.jacobian_pattern().len()];
        self.with_local(inst, x, |ws, local, p, y| tape.jacobian(ws, local, p, y, &mut values));
        grad.iter_mut().for_each(|g| *g = 0.0);
        for (&(_, i), v) in tape.jacobian_pattern().iter().zip(&values) {
            grad[inst.inputs[i]] += v;
        }
    }

    /// Runs `f(instance, tape, point, workspace, piece)` for every constraint instance, in parallel, with
    /// the instance's tape point at `x` (set here unless a call at the same `x` set it) and its
    /// piece of the output; `skip(instance, piece)` says an instance needs no point (it then
    /// fills its piece itself).
    fn for_each_point(
        &self,
        x: &[f64],
        pieces: Vec<&mut [f64]>,
        skip: impl Fn(&Instance, &mut [f64]) -> bool + Sync,
        f: impl Fn(&Instance, &Tape, &mut TapePoint, &mut Workspace, &mut [f64]) + Sync,
    ) {
        // A panic elsewhere cannot leave the cache inconsistent (each point carries its generation).
        let mut cache = self.points.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        cache.move_to(x, self.instances.len());
        let PointCache { generation, points, .. } = &mut *cache;
        let generation = *generation;
        self.instances.par_iter().zip(points.par_iter_mut()).zip(pieces).for_each(|((inst, (stamp, point)), out)| {
            if skip(inst, out) {
                return;
            }
            let tape = self.tape(inst);
            WORKSPACE.with(|cell| {
                let (ws, local, _) = &mut *cell.borrow_mut();
                if *stamp != generation {
                    local.clear();
                    local.extend(inst.inputs.iter().map(|&i| x[i]));
                    tape.set_point(point, local, &inst.params);
                    *stamp = generation;
                }
                f(inst, tape, point, ws, out);
            });
        });
    }

    /// All constraint rows.
    pub fn constraints(&self, x: &[f64], g: &mut [f64]) {
        let pieces = split_lengths(g, self.instances.iter().map(|i| self.rows(i)));
        self.for_each_point(x, pieces, |_, _| false, |_, tape, point, _, out| tape.point_outputs(point, out));
    }

    /// Jacobian values in the order of [`Assembler::jacobian_structure`].
    pub fn jacobian_values(&self, x: &[f64], values: &mut [f64]) {
        let pieces = split_lengths(values, self.instances.iter().map(|i| self.tape(i).jacobian_pattern().len()));
        self.for_each_point(x, pieces, |_, _| false, |_, tape, point, ws, out| tape.point_jacobian(ws, point, out));
    }

    /// Values of the lower triangle of `objective_factor * Hessian(f) + sum lambda_i Hessian(g_i)`,
    /// in the order of [`Assembler::hessian_structure`].
    pub fn hessian_values(&mut self, x: &[f64], objective_factor: f64, lambda: &[f64], values: &mut [f64]) {
        let mut scratch = std::mem::take(&mut self.hessian_scratch);
        {
            let lengths = self.instances.iter().chain([&self.objective]).map(|i| self.tape(i).hessian_pattern().len());
            let mut pieces = split_lengths(&mut scratch, lengths);
            let objective_piece = pieces.pop().expect("the objective's piece comes last");
            let weights = |inst: &Instance| &lambda[inst.row..inst.row + self.rows(inst)];
            // Instances without second derivatives or with zero weights need no point.
            let skip = |inst: &Instance, out: &mut [f64]| {
                if out.is_empty() {
                    return true;
                }
                let zero = weights(inst).iter().all(|&w| w == 0.0);
                if zero {
                    out.fill(0.0);
                }
                zero
            };
            self.for_each_point(x, pieces, skip, |inst, tape, point, ws, out| {
                tape.point_hessian(ws, point, weights(inst), out)
            });
            let inst = &self.objective;
            if objective_factor == 0.0 {
                objective_piece.fill(0.0);
            } else if !objective_piece.is_empty() {
                let tape = self.tape(inst);
                self.with_local(inst, x, |ws, local, p, _| {
                    tape.hessian(ws, local, p, &[objective_factor], objective_piece)
                });
            }
        }
        values.iter_mut().for_each(|v| *v = 0.0);
        for (&slot, &v) in self.hessian_slots.iter().zip(&scratch) {
            values[slot] += v;
        }
        self.hessian_scratch = scratch;
    }

    /// The largest violation of each constraint family's bounds at `g`, by family name.
    pub fn violations(&self, g: &[f64]) -> Vec<(String, f64)> {
        self.violations_relaxed(g, &[])
    }

    /// [`Self::violations`] with equality row `r` met within `+-equality_slack[r]` (a
    /// transcription's `equality_slack`; rows past its end get none): each row's excess beyond
    /// its relaxed bounds.
    pub fn violations_relaxed(&self, g: &[f64], equality_slack: &[f64]) -> Vec<(String, f64)> {
        let mut worst = vec![0.0_f64; self.families.len()];
        for (r, &v) in g.iter().enumerate() {
            let (lower, upper) = (self.row_lower[r], self.row_upper[r]);
            let slack = if lower == upper { equality_slack.get(r).copied().unwrap_or(0.0) } else { 0.0 };
            let excess = (lower - slack - v).max(v - upper - slack).max(0.0);
            let f = self.row_family[r];
            worst[f] = worst[f].max(excess);
        }
        self.families.iter().cloned().zip(worst).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two non-linear rows of three inputs and one parameter.
    struct Wave;

    impl BlockFunction for Wave {
        fn key(&self) -> String {
            "wave".into()
        }
        fn num_inputs(&self) -> usize {
            3
        }
        fn num_params(&self) -> usize {
            1
        }
        fn eval<T: Scalar>(&self, x: &[T], p: &[T], out: &mut Vec<T>) {
            out.push((x[0] * x[1]).sin() * p[0] + x[2] * x[2]);
            out.push(x[0] / (x[2] * x[2] + 1.0) - x[1].cos());
        }
    }

    /// The sum of squares of its inputs.
    struct Squares(usize);

    impl BlockFunction for Squares {
        fn key(&self) -> String {
            format!("squares({})", self.0)
        }
        fn num_inputs(&self) -> usize {
            self.0
        }
        fn eval<T: Scalar>(&self, x: &[T], _p: &[T], out: &mut Vec<T>) {
            out.push(x.iter().fold(T::zero(), |s, &v| s + v * v));
        }
    }

    /// A chain of overlapping blocks over 12 variables.
    fn problem() -> Assembler {
        let mut b = AssemblerBuilder::new(12);
        for k in 0..10 {
            b.equal("wave", &Wave, vec![k, k + 1, k + 2], vec![0.5 + 0.1 * k as f64]);
        }
        b.minimize(&Squares(12), (0..12).collect(), vec![]);
        b.finish()
    }

    /// Constraints, Jacobian and Hessian at `x`.
    fn evaluate(a: &mut Assembler, x: &[f64], lambda: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut g = vec![0.0; a.num_constraints()];
        let mut jac = vec![0.0; a.jacobian_structure().len()];
        let mut hess = vec![0.0; a.hessian_structure().len()];
        a.constraints(x, &mut g);
        a.jacobian_values(x, &mut jac);
        a.hessian_values(x, 0.7, lambda, &mut hess);
        (g, jac, hess)
    }

    #[test]
    fn calls_at_a_revisited_or_shared_point_equal_fresh_evaluations() {
        let x1: Vec<f64> = (0..12).map(|i| 0.2 + 0.15 * i as f64).collect();
        let x2: Vec<f64> = x1.iter().map(|v| v * 1.3 - 0.1).collect();
        let lambda: Vec<f64> = (0..20).map(|i| 1.0 - 0.1 * i as f64).collect();
        let fresh = |x: &[f64]| evaluate(&mut problem(), x, &lambda);
        let (at1, at2) = (fresh(&x1), fresh(&x2));
        assert_ne!(at1, at2, "the two points must differ for the test to mean anything");

        let mut a = problem();
        assert_eq!(evaluate(&mut a, &x1, &lambda), at1);
        assert_eq!(evaluate(&mut a, &x2, &lambda), at2);
        assert_eq!(evaluate(&mut a, &x1, &lambda), at1);
        // Derivatives first, values last, and a point reached through a Hessian call alone.
        let mut hess = vec![0.0; a.hessian_structure().len()];
        a.hessian_values(&x2, 0.7, &lambda, &mut hess);
        assert_eq!(hess, at2.2);
        let mut jac = vec![0.0; a.jacobian_structure().len()];
        a.jacobian_values(&x2, &mut jac);
        assert_eq!(jac, at2.1);
        let mut g = vec![0.0; a.num_constraints()];
        a.constraints(&x2, &mut g);
        assert_eq!(g, at2.0);
        a.jacobian_values(&x1, &mut jac);
        assert_eq!(jac, at1.1);
        // Zero multipliers skip instances; their points must not go stale for later calls.
        let zeros = vec![0.0; 20];
        a.hessian_values(&x2, 0.7, &zeros, &mut hess);
        a.constraints(&x2, &mut g);
        assert_eq!(g, at2.0);
        a.jacobian_values(&x2, &mut jac);
        assert_eq!(jac, at2.1);
    }
}
