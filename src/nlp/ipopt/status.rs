//! Outcomes of a solve: Ipopt's return status ([`IpoptStatus`]), the result of a solve
//! that ran ([`IpoptSolution`]) and the set-up errors that stop one ([`IpoptError`]).

use std::time::Duration;

use thiserror::Error;

/// `ApplicationReturnStatus` of Ipopt 3.11 (`IpReturnCodes_inc.h`), all codes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum IpoptStatus {
    /// `Solve_Succeeded` (0).
    SolveSucceeded,
    /// `Solved_To_Acceptable_Level` (1).
    SolvedToAcceptableLevel,
    /// `Infeasible_Problem_Detected` (2): converged to a point of local infeasibility.
    InfeasibleProblemDetected,
    /// `Search_Direction_Becomes_Too_Small` (3).
    SearchDirectionBecomesTooSmall,
    /// `Diverging_Iterates` (4).
    DivergingIterates,
    /// `User_Requested_Stop` (5): the intermediate callback stopped the solve. This
    /// wrapper reports it whenever a problem callback panicked.
    UserRequestedStop,
    /// `Feasible_Point_Found` (6).
    FeasiblePointFound,
    /// `Maximum_Iterations_Exceeded` (-1).
    MaximumIterationsExceeded,
    /// `Restoration_Failed` (-2).
    RestorationFailed,
    /// `Error_In_Step_Computation` (-3).
    ErrorInStepComputation,
    /// `Maximum_CpuTime_Exceeded` (-4).
    MaximumCpuTimeExceeded,
    /// `Not_Enough_Degrees_Of_Freedom` (-10).
    NotEnoughDegreesOfFreedom,
    /// `Invalid_Problem_Definition` (-11).
    InvalidProblemDefinition,
    /// `Invalid_Option` (-12).
    InvalidOption,
    /// `Invalid_Number_Detected` (-13): NaN or Inf from an evaluation.
    InvalidNumberDetected,
    /// `Unrecoverable_Exception` (-100).
    UnrecoverableException,
    /// `NonIpopt_Exception_Thrown` (-101).
    NonIpoptExceptionThrown,
    /// `Insufficient_Memory` (-102).
    InsufficientMemory,
    /// `Internal_Error` (-199).
    InternalError,
}

impl IpoptStatus {
    /// Every status, in the order of `IpReturnCodes_inc.h`.
    pub const ALL: [IpoptStatus; 19] = [
        IpoptStatus::SolveSucceeded,
        IpoptStatus::SolvedToAcceptableLevel,
        IpoptStatus::InfeasibleProblemDetected,
        IpoptStatus::SearchDirectionBecomesTooSmall,
        IpoptStatus::DivergingIterates,
        IpoptStatus::UserRequestedStop,
        IpoptStatus::FeasiblePointFound,
        IpoptStatus::MaximumIterationsExceeded,
        IpoptStatus::RestorationFailed,
        IpoptStatus::ErrorInStepComputation,
        IpoptStatus::MaximumCpuTimeExceeded,
        IpoptStatus::NotEnoughDegreesOfFreedom,
        IpoptStatus::InvalidProblemDefinition,
        IpoptStatus::InvalidOption,
        IpoptStatus::InvalidNumberDetected,
        IpoptStatus::UnrecoverableException,
        IpoptStatus::NonIpoptExceptionThrown,
        IpoptStatus::InsufficientMemory,
        IpoptStatus::InternalError,
    ];

    /// The numeric code of `IpReturnCodes_inc.h`.
    pub fn code(self) -> i32 {
        match self {
            IpoptStatus::SolveSucceeded => 0,
            IpoptStatus::SolvedToAcceptableLevel => 1,
            IpoptStatus::InfeasibleProblemDetected => 2,
            IpoptStatus::SearchDirectionBecomesTooSmall => 3,
            IpoptStatus::DivergingIterates => 4,
            IpoptStatus::UserRequestedStop => 5,
            IpoptStatus::FeasiblePointFound => 6,
            IpoptStatus::MaximumIterationsExceeded => -1,
            IpoptStatus::RestorationFailed => -2,
            IpoptStatus::ErrorInStepComputation => -3,
            IpoptStatus::MaximumCpuTimeExceeded => -4,
            IpoptStatus::NotEnoughDegreesOfFreedom => -10,
            IpoptStatus::InvalidProblemDefinition => -11,
            IpoptStatus::InvalidOption => -12,
            IpoptStatus::InvalidNumberDetected => -13,
            IpoptStatus::UnrecoverableException => -100,
            IpoptStatus::NonIpoptExceptionThrown => -101,
            IpoptStatus::InsufficientMemory => -102,
            IpoptStatus::InternalError => -199,
        }
    }

    /// The status with numeric code `code`, if there is one.
    pub fn from_code(code: i32) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.code() == code)
    }

    /// The identifier used by Ipopt, e.g. `"Solve_Succeeded"`.
    pub fn name(self) -> &'static str {
        match self {
            IpoptStatus::SolveSucceeded => "Solve_Succeeded",
            IpoptStatus::SolvedToAcceptableLevel => "Solved_To_Acceptable_Level",
            IpoptStatus::InfeasibleProblemDetected => "Infeasible_Problem_Detected",
            IpoptStatus::SearchDirectionBecomesTooSmall => "Search_Direction_Becomes_Too_Small",
            IpoptStatus::DivergingIterates => "Diverging_Iterates",
            IpoptStatus::UserRequestedStop => "User_Requested_Stop",
            IpoptStatus::FeasiblePointFound => "Feasible_Point_Found",
            IpoptStatus::MaximumIterationsExceeded => "Maximum_Iterations_Exceeded",
            IpoptStatus::RestorationFailed => "Restoration_Failed",
            IpoptStatus::ErrorInStepComputation => "Error_In_Step_Computation",
            IpoptStatus::MaximumCpuTimeExceeded => "Maximum_CpuTime_Exceeded",
            IpoptStatus::NotEnoughDegreesOfFreedom => "Not_Enough_Degrees_Of_Freedom",
            IpoptStatus::InvalidProblemDefinition => "Invalid_Problem_Definition",
            IpoptStatus::InvalidOption => "Invalid_Option",
            IpoptStatus::InvalidNumberDetected => "Invalid_Number_Detected",
            IpoptStatus::UnrecoverableException => "Unrecoverable_Exception",
            IpoptStatus::NonIpoptExceptionThrown => "NonIpopt_Exception_Thrown",
            IpoptStatus::InsufficientMemory => "Insufficient_Memory",
            IpoptStatus::InternalError => "Internal_Error",
        }
    }

    /// The status whose identifier is `name` (the inverse of [`Self::name`]), if there is one.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    /// `true` for `Solve_Succeeded` and `Solved_To_Acceptable_Level`.
    pub fn is_success(self) -> bool {
        matches!(
            self,
            IpoptStatus::SolveSucceeded | IpoptStatus::SolvedToAcceptableLevel
        )
    }
}

impl std::fmt::Display for IpoptStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({})", self.name(), self.code())
    }
}

/// Written and read as its identifier, e.g. `"Solve_Succeeded"`.
impl serde::Serialize for IpoptStatus {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> serde::Deserialize<'de> for IpoptStatus {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        Self::from_name(&name)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown Ipopt status `{name}`")))
    }
}

/// Set-up errors of [`solve`](super::solve). A solve that ran is never an error, whatever
/// its status.
#[derive(Debug, Error)]
pub enum IpoptError {
    /// Ipopt rejected an option (unknown name, wrong type, value out of range or not
    /// among the allowed strings), or the name or value contains a NUL byte.
    #[error("Ipopt rejected option `{name}` = {value}")]
    InvalidOption {
        /// The option name.
        name: String,
        /// The value, as given.
        value: String,
    },
    /// The problem dimensions are unusable (no variables, too large for Ipopt's `int`,
    /// constraints without Jacobian entries).
    #[error("invalid NLP dimensions: {0}")]
    Dimension(String),
    /// A sparsity structure has an entry out of range (or above the diagonal, for the
    /// Hessian).
    #[error("invalid {matrix} sparsity structure: {detail}")]
    Structure {
        /// `"Jacobian"` or `"Hessian"`.
        matrix: &'static str,
        /// What is wrong, with the offending entry.
        detail: String,
    },
    /// `CreateIpoptProblem` returned a null pointer.
    #[error("CreateIpoptProblem returned null")]
    CreateFailed,
    /// `IpoptSolve` returned a code that is not in `IpReturnCodes_inc.h`.
    #[error("IpoptSolve returned unknown status code {0}")]
    UnknownStatus(i32),
}

/// Result of one Ipopt solve.
#[derive(Clone, Debug, PartialEq)]
pub struct IpoptSolution {
    /// Ipopt's return status.
    pub status: IpoptStatus,
    /// Final point (length `n`).
    pub x: Vec<f64>,
    /// Objective at the final point.
    pub objective: f64,
    /// Constraint values `g(x)` at the final point (length `m`).
    pub constraints: Vec<f64>,
    /// Constraint multipliers `λ` (length `m`).
    pub mult_g: Vec<f64>,
    /// Multipliers `z_L ≥ 0` of the lower variable bounds (length `n`).
    pub mult_x_lower: Vec<f64>,
    /// Multipliers `z_U ≥ 0` of the upper variable bounds (length `n`).
    pub mult_x_upper: Vec<f64>,
    /// Number of Ipopt iterations (last iteration counter seen by the intermediate
    /// callback; 0 if Ipopt stopped before the first one).
    pub iterations: usize,
    /// Wall-clock time of the whole [`solve`](super::solve) call, including waits for the
    /// Ipopt lock (see the module docs of [`ipopt`](super), section *Threads*).
    pub wall_time: Duration,
    /// Message of the first panic caught in a problem callback, if any.
    pub callback_panic: Option<String>,
}

impl IpoptSolution {
    /// `true` if the status is a success and no callback panicked.
    pub fn is_success(&self) -> bool {
        self.status.is_success() && self.callback_panic.is_none()
    }
}
