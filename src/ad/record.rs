//! Recording: the [`AVar`] scalar and the thread-local list of operations it writes to while
//! [`crate::ad::Tape::record`] runs.
//!
//! This module owns constant folding (an operation on constants is a constant, `x * 0` is `0`,
//! `x * 1` is `x`, ...), so structural zeros never reach a tape, and the merging of repeated
//! identical operations. It knows nothing about evaluation or derivatives; `tape` compiles what is
//! recorded here.

use std::cell::RefCell;
use std::collections::HashMap;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};
use std::sync::atomic::{AtomicU32, Ordering};

use super::Scalar;

/// Operands of recorded operations with this bit set name an entry of the constant pool.
pub(crate) const CONST_BIT: u32 = 1 << 31;
/// The `node` of an [`AVar`] that is a plain constant.
const CONSTANT_NODE: u32 = u32::MAX;

/// The elementary operations a tape is made of.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) enum OpKind {
    Add,
    Sub,
    Mul,
    Div,
    Neg,
    Sin,
    Cos,
    Sqrt,
}

impl OpKind {
    /// Whether the second operand is unused.
    pub(crate) fn is_unary(self) -> bool {
        matches!(self, OpKind::Neg | OpKind::Sin | OpKind::Cos | OpKind::Sqrt)
    }

    /// Whether the operation is linear in its operands (no second derivatives).
    pub(crate) fn is_linear(self) -> bool {
        matches!(self, OpKind::Add | OpKind::Sub | OpKind::Neg)
    }
}

/// One recorded operation. Operands are node numbers (inputs, then parameters, then operation
/// results in recording order) or `CONST_BIT | pool index`; unary operations repeat `a` in `b`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct RawOp {
    pub kind: OpKind,
    pub a: u32,
    pub b: u32,
}

/// Everything one call of `Tape::record` wrote.
pub(crate) struct Recording {
    id: u32,
    pub num_inputs: usize,
    pub num_params: usize,
    pub ops: Vec<RawOp>,
    pub consts: Vec<f64>,
    const_index: HashMap<u64, u32>,
    op_index: HashMap<RawOp, u32>,
}

impl Recording {
    /// The operand code of `v`, interning constants; panics on a variable of another recording.
    fn operand(&mut self, v: AVar) -> u32 {
        if v.node == CONSTANT_NODE {
            let next = self.consts.len() as u32;
            let index = *self.const_index.entry(v.value.to_bits()).or_insert(next);
            if index == next {
                self.consts.push(v.value);
            }
            CONST_BIT | index
        } else {
            assert!(
                v.recording == self.id,
                "gaitopt::ad: an AVar from another recording was used (AVars are only valid inside \
                 the Tape::record call that created them)"
            );
            v.node
        }
    }

    fn push(&mut self, kind: OpKind, a: AVar, b: AVar, value: f64) -> AVar {
        let (mut oa, mut ob) = (self.operand(a), self.operand(b));
        if matches!(kind, OpKind::Add | OpKind::Mul) && oa > ob {
            std::mem::swap(&mut oa, &mut ob);
        }
        let op = RawOp { kind, a: oa, b: ob };
        let next = (self.num_inputs + self.num_params + self.ops.len()) as u32;
        assert!(next < CONST_BIT, "gaitopt::ad: recording exceeds 2^31 operations");
        let node = *self.op_index.entry(op).or_insert(next);
        if node == next {
            self.ops.push(op);
        }
        AVar { value, node, recording: self.id }
    }
}

thread_local! {
    /// Active recordings of this thread, innermost last.
    static ACTIVE: RefCell<Vec<Recording>> = const { RefCell::new(Vec::new()) };
}

/// Source of recording ids, unique across threads so AVars cannot be confused between threads.
static NEXT_RECORDING_ID: AtomicU32 = AtomicU32::new(1);

/// An active recording; dropping it (also during a panic) removes it from the thread's stack.
pub(crate) struct RecordingGuard {
    id: u32,
    finished: bool,
}

impl RecordingGuard {
    /// Starts a recording with the given numbers of inputs and parameters.
    pub(crate) fn begin(num_inputs: usize, num_params: usize) -> RecordingGuard {
        let id = NEXT_RECORDING_ID.fetch_add(1, Ordering::Relaxed);
        ACTIVE.with(|stack| {
            stack.borrow_mut().push(Recording {
                id,
                num_inputs,
                num_params,
                ops: Vec::new(),
                consts: Vec::new(),
                const_index: HashMap::new(),
                op_index: HashMap::new(),
            })
        });
        RecordingGuard { id, finished: false }
    }

    /// The AVar of input `i` with value `value`.
    pub(crate) fn input(&self, i: usize, value: f64) -> AVar {
        AVar { value, node: i as u32, recording: self.id }
    }

    /// The AVar of parameter `j` with value `value`.
    pub(crate) fn param(&self, num_inputs: usize, j: usize, value: f64) -> AVar {
        AVar { value, node: (num_inputs + j) as u32, recording: self.id }
    }

    /// Ends the recording; `outputs` are turned into operand codes.
    pub(crate) fn finish(mut self, outputs: &[AVar]) -> (Recording, Vec<u32>) {
        self.finished = true;
        let mut rec = pop(self.id);
        let codes = outputs.iter().map(|&v| rec.operand(v)).collect();
        (rec, codes)
    }
}

impl Drop for RecordingGuard {
    fn drop(&mut self) {
        if !self.finished {
            pop(self.id);
        }
    }
}

fn pop(id: u32) -> Recording {
    ACTIVE.with(|stack| {
        let rec = stack.borrow_mut().pop().expect("gaitopt::ad: recording stack is empty");
        debug_assert_eq!(rec.id, id, "gaitopt::ad: recordings ended out of order");
        rec
    })
}

/// Records `kind(a, b)` with primal value `value` on the innermost active recording.
fn record(kind: OpKind, a: AVar, b: AVar, value: f64) -> AVar {
    ACTIVE.with(|stack| {
        let mut stack = stack.borrow_mut();
        let rec = stack
            .last_mut()
            .unwrap_or_else(|| panic!("gaitopt::ad: arithmetic on a recorded AVar outside of Tape::record"));
        rec.push(kind, a, b, value)
    })
}

/// The scalar of a recording: carries its primal value and, unless it is a constant, the node
/// it was recorded as. Arithmetic on non-constant AVars is only valid inside the
/// [`crate::ad::Tape::record`] call that produced them.
#[derive(Clone, Copy, Debug)]
pub struct AVar {
    value: f64,
    node: u32,
    recording: u32,
}

impl AVar {
    /// A constant; usable anywhere, also outside of a recording.
    pub fn constant(c: f64) -> AVar {
        AVar { value: c, node: CONSTANT_NODE, recording: 0 }
    }

    /// Whether this is a constant (recorded nothing and carries no derivative).
    pub fn is_constant(&self) -> bool {
        self.node == CONSTANT_NODE
    }

    /// The primal value at the recording point.
    pub fn value(&self) -> f64 {
        self.value
    }

    fn as_constant(self) -> Option<f64> {
        self.is_constant().then_some(self.value)
    }

    fn unary(self, kind: OpKind, f: fn(f64) -> f64) -> AVar {
        let value = f(self.value);
        if self.is_constant() {
            AVar::constant(value)
        } else {
            record(kind, self, self, value)
        }
    }
}

impl Add for AVar {
    type Output = AVar;
    fn add(self, rhs: AVar) -> AVar {
        match (self.as_constant(), rhs.as_constant()) {
            (Some(a), Some(b)) => AVar::constant(a + b),
            (Some(0.0), None) => rhs,
            (None, Some(0.0)) => self,
            _ => record(OpKind::Add, self, rhs, self.value + rhs.value),
        }
    }
}

impl Sub for AVar {
    type Output = AVar;
    fn sub(self, rhs: AVar) -> AVar {
        match (self.as_constant(), rhs.as_constant()) {
            (Some(a), Some(b)) => AVar::constant(a - b),
            (Some(0.0), None) => -rhs,
            (None, Some(0.0)) => self,
            _ => record(OpKind::Sub, self, rhs, self.value - rhs.value),
        }
    }
}

impl Mul for AVar {
    type Output = AVar;
    fn mul(self, rhs: AVar) -> AVar {
        match (self.as_constant(), rhs.as_constant()) {
            (Some(a), Some(b)) => AVar::constant(a * b),
            (Some(0.0), None) | (None, Some(0.0)) => AVar::constant(0.0),
            (Some(1.0), None) => rhs,
            (None, Some(1.0)) => self,
            (Some(-1.0), None) => -rhs,
            (None, Some(-1.0)) => -self,
            _ => record(OpKind::Mul, self, rhs, self.value * rhs.value),
        }
    }
}

impl Div for AVar {
    type Output = AVar;
    fn div(self, rhs: AVar) -> AVar {
        match (self.as_constant(), rhs.as_constant()) {
            (Some(a), Some(b)) => AVar::constant(a / b),
            (Some(0.0), None) => AVar::constant(0.0),
            (None, Some(1.0)) => self,
            (None, Some(-1.0)) => -self,
            _ => record(OpKind::Div, self, rhs, self.value / rhs.value),
        }
    }
}

impl Neg for AVar {
    type Output = AVar;
    fn neg(self) -> AVar {
        self.unary(OpKind::Neg, |x| -x)
    }
}

/// `AVar op f64` and `f64 op AVar` through the constant AVar.
macro_rules! mixed_ops {
    ($($trait:ident $method:ident),*) => {$(
        impl $trait<f64> for AVar {
            type Output = AVar;
            fn $method(self, rhs: f64) -> AVar {
                $trait::$method(self, AVar::constant(rhs))
            }
        }
        impl $trait<AVar> for f64 {
            type Output = AVar;
            fn $method(self, rhs: AVar) -> AVar {
                $trait::$method(AVar::constant(self), rhs)
            }
        }
    )*};
}
mixed_ops!(Add add, Sub sub, Mul mul, Div div);

/// Compound assignment through the binary operation.
macro_rules! assign_ops {
    ($($trait:ident $method:ident $op:tt),*) => {$(
        impl $trait for AVar {
            fn $method(&mut self, rhs: AVar) {
                *self = *self $op rhs;
            }
        }
        impl $trait<f64> for AVar {
            fn $method(&mut self, rhs: f64) {
                *self = *self $op rhs;
            }
        }
    )*};
}
assign_ops!(AddAssign add_assign +, SubAssign sub_assign -, MulAssign mul_assign *, DivAssign div_assign /);

impl Scalar for AVar {
    fn constant(c: f64) -> Self {
        AVar::constant(c)
    }
    fn value(self) -> f64 {
        self.value
    }
    fn sin(self) -> Self {
        self.unary(OpKind::Sin, f64::sin)
    }
    fn cos(self) -> Self {
        self.unary(OpKind::Cos, f64::cos)
    }
    fn sqrt(self) -> Self {
        self.unary(OpKind::Sqrt, f64::sqrt)
    }
}
