//! [`Status`]: Ipopt's verdict on a solve, one variant per `ApplicationReturnStatus` of 3.11.

use std::fmt;

use super::sys;

/// How a solve ended: every return code of Ipopt 3.11's `ApplicationReturnStatus`, with the code
/// as discriminant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(i32)]
pub enum Status {
    /// Optimal to the requested tolerances.
    SolveSucceeded = sys::ApplicationReturnStatus_Solve_Succeeded,
    /// Optimal to the "acceptable" tolerances only.
    SolvedToAcceptableLevel = sys::ApplicationReturnStatus_Solved_To_Acceptable_Level,
    /// Ipopt converged to a point of local infeasibility.
    InfeasibleProblemDetected = sys::ApplicationReturnStatus_Infeasible_Problem_Detected,
    /// The search direction became too small to make progress.
    SearchDirectionBecomesTooSmall = sys::ApplicationReturnStatus_Search_Direction_Becomes_Too_Small,
    /// The iterates diverged.
    DivergingIterates = sys::ApplicationReturnStatus_Diverging_Iterates,
    /// The iteration callback asked to stop.
    UserRequestedStop = sys::ApplicationReturnStatus_User_Requested_Stop,
    /// A feasible point was found (square problems).
    FeasiblePointFound = sys::ApplicationReturnStatus_Feasible_Point_Found,
    /// The iteration limit (`max_iter`) was reached.
    MaximumIterationsExceeded = sys::ApplicationReturnStatus_Maximum_Iterations_Exceeded,
    /// The restoration phase failed.
    RestorationFailed = sys::ApplicationReturnStatus_Restoration_Failed,
    /// The linear solver could not compute a step.
    ErrorInStepComputation = sys::ApplicationReturnStatus_Error_In_Step_Computation,
    /// The CPU-time limit (`max_cpu_time`) was reached.
    MaximumCpuTimeExceeded = sys::ApplicationReturnStatus_Maximum_CpuTime_Exceeded,
    /// The problem has fewer degrees of freedom than equality constraints.
    NotEnoughDegreesOfFreedom = sys::ApplicationReturnStatus_Not_Enough_Degrees_Of_Freedom,
    /// Ipopt judged the problem definition invalid.
    InvalidProblemDefinition = sys::ApplicationReturnStatus_Invalid_Problem_Definition,
    /// Ipopt rejected an option.
    InvalidOption = sys::ApplicationReturnStatus_Invalid_Option,
    /// A NaN or infinity appeared in a function or derivative value.
    InvalidNumberDetected = sys::ApplicationReturnStatus_Invalid_Number_Detected,
    /// Ipopt caught one of its own exceptions.
    UnrecoverableException = sys::ApplicationReturnStatus_Unrecoverable_Exception,
    /// Ipopt caught an exception that was not its own.
    NonIpoptExceptionThrown = sys::ApplicationReturnStatus_NonIpopt_Exception_Thrown,
    /// Ipopt ran out of memory.
    InsufficientMemory = sys::ApplicationReturnStatus_Insufficient_Memory,
    /// Ipopt reported an internal error.
    InternalError = sys::ApplicationReturnStatus_Internal_Error,
}

impl Status {
    /// Every status, in the order of Ipopt's header.
    pub const ALL: [Status; 19] = [
        Status::SolveSucceeded,
        Status::SolvedToAcceptableLevel,
        Status::InfeasibleProblemDetected,
        Status::SearchDirectionBecomesTooSmall,
        Status::DivergingIterates,
        Status::UserRequestedStop,
        Status::FeasiblePointFound,
        Status::MaximumIterationsExceeded,
        Status::RestorationFailed,
        Status::ErrorInStepComputation,
        Status::MaximumCpuTimeExceeded,
        Status::NotEnoughDegreesOfFreedom,
        Status::InvalidProblemDefinition,
        Status::InvalidOption,
        Status::InvalidNumberDetected,
        Status::UnrecoverableException,
        Status::NonIpoptExceptionThrown,
        Status::InsufficientMemory,
        Status::InternalError,
    ];

    /// The status for Ipopt's return code, or `None` for a code that 3.11 does not define.
    pub fn from_code(code: i32) -> Option<Status> {
        Status::ALL.into_iter().find(|status| status.code() == code)
    }

    /// Ipopt's numeric return code for this status.
    pub fn code(&self) -> i32 {
        *self as i32
    }

    /// True for a converged solve: [`SolveSucceeded`](Status::SolveSucceeded) or
    /// [`SolvedToAcceptableLevel`](Status::SolvedToAcceptableLevel).
    pub fn is_success(&self) -> bool {
        matches!(self, Status::SolveSucceeded | Status::SolvedToAcceptableLevel)
    }

    /// A short human-readable description.
    fn describe(&self) -> &'static str {
        use Status::*;
        match self {
            SolveSucceeded => "optimal solution found",
            SolvedToAcceptableLevel => "solved to acceptable level",
            InfeasibleProblemDetected => "converged to a point of local infeasibility",
            SearchDirectionBecomesTooSmall => "search direction became too small",
            DivergingIterates => "iterates diverging",
            UserRequestedStop => "stopped by the iteration callback",
            FeasiblePointFound => "feasible point found",
            MaximumIterationsExceeded => "maximum number of iterations exceeded",
            RestorationFailed => "restoration phase failed",
            ErrorInStepComputation => "error in step computation",
            MaximumCpuTimeExceeded => "maximum CPU time exceeded",
            NotEnoughDegreesOfFreedom => "not enough degrees of freedom",
            InvalidProblemDefinition => "invalid problem definition",
            InvalidOption => "invalid option",
            InvalidNumberDetected => "invalid number (NaN or infinity) in a function or derivative",
            UnrecoverableException => "unrecoverable exception inside Ipopt",
            NonIpoptExceptionThrown => "non-Ipopt exception thrown",
            InsufficientMemory => "insufficient memory",
            InternalError => "internal error inside Ipopt",
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (Ipopt status {})", self.describe(), self.code())
    }
}
