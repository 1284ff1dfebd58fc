//! Thin safe wrapper over Ipopt's C interface (`IpStdCInterface.h`).
//!
//! # Design
//!
//! * **Linking.** The crate links the system's shared `libipopt` (Debian's Ipopt 3.11.9
//!   with MUMPS, see `build.rs`). Only the C interface is used: `CreateIpoptProblem`,
//!   `AddIpopt{Str,Num,Int}Option`, `SetIntermediateCallback`, `IpoptSolve` and
//!   `FreeIpoptProblem`, declared by hand below (no bindgen).
//! * **Problem.** A problem implements [`NlpProblem`]: dimensions, bounds, starting
//!   point, objective, gradient, constraints, the sparse constraint Jacobian (structure
//!   asked once, values on demand) and, optionally, the exact Hessian of the Lagrangian.
//!   Without an exact Hessian the option `hessian_approximation = limited-memory` is set
//!   automatically. All indices are 0-based (C style).
//! * **One call.** [`solve`] validates the problem (dimensions, sparsity indices), creates
//!   the Ipopt problem, applies [`IpoptOptions`], runs `IpoptSolve` and frees the problem
//!   again. Each call is self-contained; nothing is kept between calls.
//! * **Errors versus statuses.** `Err(IpoptError)` is returned only for set-up errors
//!   (an option Ipopt rejects, a dimension or sparsity error, `CreateIpoptProblem`
//!   returning null). Every solve that ran returns `Ok(IpoptSolution)` carrying its
//!   [`IpoptStatus`], also when it did not converge; callers decide what to accept
//!   ([`IpoptStatus::is_success`]).
//! * **Callbacks.** The C callbacks are `extern "C"` trampolines; Ipopt's `user_data`
//!   pointer carries a per-solve session (the problem, the sparsity structures, the
//!   iteration counter). The `new_x` hint of Ipopt is **ignored**: problems that want to
//!   share work between the objective, constraint and derivative evaluations at one
//!   point should cache on the value of `x` themselves (an exact comparison of `x` with
//!   the cached point is cheap and robust). A callback that returns `false` (or `None`)
//!   reports an evaluation error to Ipopt, which then usually cuts the step back.
//! * **Panic safety.** Each evaluation runs inside [`std::panic::catch_unwind`]; a panic
//!   never unwinds into C++. After a panic the problem is no longer called: every
//!   further evaluation reports an error to Ipopt and the intermediate callback asks
//!   Ipopt to stop. The solution then has status [`IpoptStatus::UserRequestedStop`]
//!   (whatever Ipopt returned: after failed evaluations Ipopt may fall back to an
//!   earlier "acceptable" point and report success) and the panic message in
//!   [`IpoptSolution::callback_panic`]. (Rust's panic hook still prints the usual panic
//!   message to stderr.)
//! * **Iteration count.** An intermediate callback records Ipopt's iteration counter;
//!   [`IpoptSolution::iterations`] is its last value (restoration iterations included).
//! * **Silence.** `print_level` defaults to 0 and the banner option `sb = yes` is set, so
//!   a normal solve prints nothing. The options file `ipopt.opt` in the working directory
//!   is **not** read (`option_file_name` is set to the empty string), so a stray file
//!   cannot change a solve silently; set `option_file_name` through
//!   [`IpoptOptions::extra`] to re-enable it.
//!
//! # Threads
//!
//! Separate problems may be solved from several threads at once. Ipopt 3.11 itself is
//! thread-safe for separate problems (its caching tags are thread-local), but MUMPS, the
//! only linear solver of the Debian build, is not: concurrent MUMPS calls from different
//! threads corrupt its global instance table (crashes are reported upstream, and Ipopt
//! 3.14 added a mutex around every MUMPS call for this reason). The MUMPS calls happen
//! inside `libipopt`, out of reach of this wrapper, so the wrapper serialises all
//! *Ipopt-internal* work instead: one process-wide lock (the only static of this module;
//! it guards no data) is held whenever control is inside Ipopt (problem creation,
//! options, the solve, freeing), and released while a callback evaluates the problem.
//! Function evaluations of different solves therefore run in parallel, while Ipopt's
//! own linear algebra runs one solve at a time. For the cycler NLP the evaluations
//! (trajectory propagation with sensitivities) dominate, so parallel solves still scale.
//!
//! # Conventions
//!
//! * Infinite bounds: use `f64::INFINITY` / `f64::NEG_INFINITY` (Ipopt treats any bound
//!   beyond ±1e19 as infinite).
//! * Multipliers follow Ipopt's sign convention: the Lagrangian is
//!   `σ f(x) + Σ λ_j g_j(x)` (σ = `obj_factor`), and the bound multipliers `z_L, z_U`
//!   are non-negative.
//!
//! # Ipopt 3.11 quirks
//!
//! * When an option is rejected, Ipopt itself prints one diagnostic line to stdout (its
//!   console output is only configured when the solve starts); [`solve`] then returns
//!   [`IpoptError::InvalidOption`].
//! * The final point, constraint values and multipliers are copied out by Ipopt's
//!   `finalize_solution`, which is skipped for some early failures (e.g.
//!   `Invalid_Problem_Definition`); then `x` is the starting point, the objective and
//!   the constraint values are NaN and the multipliers are zero.

use std::ffi::{c_void, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

use thiserror::Error;

/// Raw declarations of `IpStdCInterface.h` (Ipopt 3.11).
mod ffi {
    use std::ffi::{c_char, c_int, c_void};

    /// `Index` of the C interface.
    pub type Index = c_int;
    /// `Number` of the C interface.
    pub type Number = f64;
    /// `Bool` of the C interface.
    pub type Bool = c_int;
    /// `Int` of the C interface.
    pub type Int = c_int;
    /// `UserDataPtr` of the C interface.
    pub type UserDataPtr = *mut c_void;

    /// Opaque `struct IpoptProblemInfo`.
    #[repr(C)]
    pub struct IpoptProblemInfo {
        _opaque: [u8; 0],
    }

    /// `IpoptProblem`.
    pub type IpoptProblem = *mut IpoptProblemInfo;

    /// `Eval_F_CB`.
    pub type EvalF =
        unsafe extern "C" fn(Index, *mut Number, Bool, *mut Number, UserDataPtr) -> Bool;
    /// `Eval_Grad_F_CB`.
    pub type EvalGradF =
        unsafe extern "C" fn(Index, *mut Number, Bool, *mut Number, UserDataPtr) -> Bool;
    /// `Eval_G_CB`.
    pub type EvalG =
        unsafe extern "C" fn(Index, *mut Number, Bool, Index, *mut Number, UserDataPtr) -> Bool;
    /// `Eval_Jac_G_CB`.
    pub type EvalJacG = unsafe extern "C" fn(
        Index,
        *mut Number,
        Bool,
        Index,
        Index,
        *mut Index,
        *mut Index,
        *mut Number,
        UserDataPtr,
    ) -> Bool;
    /// `Eval_H_CB`.
    pub type EvalH = unsafe extern "C" fn(
        Index,
        *mut Number,
        Bool,
        Number,
        Index,
        *mut Number,
        Bool,
        Index,
        *mut Index,
        *mut Index,
        *mut Number,
        UserDataPtr,
    ) -> Bool;
    /// `Intermediate_CB`.
    pub type Intermediate = unsafe extern "C" fn(
        Index,
        Index,
        Number,
        Number,
        Number,
        Number,
        Number,
        Number,
        Number,
        Number,
        Index,
        UserDataPtr,
    ) -> Bool;

    unsafe extern "C" {
        pub fn CreateIpoptProblem(
            n: Index,
            x_l: *mut Number,
            x_u: *mut Number,
            m: Index,
            g_l: *mut Number,
            g_u: *mut Number,
            nele_jac: Index,
            nele_hess: Index,
            index_style: Index,
            eval_f: Option<EvalF>,
            eval_g: Option<EvalG>,
            eval_grad_f: Option<EvalGradF>,
            eval_jac_g: Option<EvalJacG>,
            eval_h: Option<EvalH>,
        ) -> IpoptProblem;
        pub fn FreeIpoptProblem(problem: IpoptProblem);
        pub fn AddIpoptStrOption(
            problem: IpoptProblem,
            keyword: *mut c_char,
            val: *mut c_char,
        ) -> Bool;
        pub fn AddIpoptNumOption(problem: IpoptProblem, keyword: *mut c_char, val: Number) -> Bool;
        pub fn AddIpoptIntOption(problem: IpoptProblem, keyword: *mut c_char, val: Int) -> Bool;
        pub fn SetIntermediateCallback(problem: IpoptProblem, cb: Option<Intermediate>) -> Bool;
        /// Returns `enum ApplicationReturnStatus` (an `int` on every supported ABI).
        pub fn IpoptSolve(
            problem: IpoptProblem,
            x: *mut Number,
            g: *mut Number,
            obj_val: *mut Number,
            mult_g: *mut Number,
            mult_x_l: *mut Number,
            mult_x_u: *mut Number,
            user_data: UserDataPtr,
        ) -> c_int;
    }
}

use ffi::{Bool, Index, Number, UserDataPtr};

const TRUE: Bool = 1;
const FALSE: Bool = 0;

/// The process-wide lock held while control is inside Ipopt (see the module docs,
/// section *Threads*). It guards no data.
static IPOPT_LOCK: Mutex<()> = Mutex::new(());

/// Acquire [`IPOPT_LOCK`]; poisoning is irrelevant because the lock guards no data.
fn lock_ipopt() -> MutexGuard<'static, ()> {
    IPOPT_LOCK.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A nonlinear program `min f(x)  s.t.  g_L ≤ g(x) ≤ g_U,  x_L ≤ x ≤ x_U` for Ipopt.
///
/// Indices are 0-based. Slices passed to the methods have the lengths implied by
/// [`num_variables`](Self::num_variables), [`num_constraints`](Self::num_constraints)
/// and the sparsity structures.
pub trait NlpProblem {
    /// Number of variables `n` (at least 1).
    fn num_variables(&self) -> usize;

    /// Number of constraints `m` (may be 0).
    fn num_constraints(&self) -> usize;

    /// Fill the variable bounds (length `n`). The slices arrive filled with
    /// `-∞` / `+∞`, so unbounded variables need not be written.
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64]);

    /// Fill the constraint bounds (length `m`; equal entries make an equality). The
    /// slices arrive filled with `-∞` / `+∞`.
    fn constraint_bounds(&self, g_l: &mut [f64], g_u: &mut [f64]);

    /// Fill the starting point (length `n`; arrives filled with zeros).
    fn initial_point(&self, x: &mut [f64]);

    /// The objective `f(x)`; `None` reports an evaluation error to Ipopt.
    fn objective(&mut self, x: &[f64]) -> Option<f64>;

    /// Write `∇f(x)` into `grad` (length `n`); `false` reports an evaluation error.
    fn objective_grad(&mut self, x: &[f64], grad: &mut [f64]) -> bool;

    /// Write `g(x)` into `g` (length `m`); `false` reports an evaluation error.
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> bool;

    /// The sparsity structure of the constraint Jacobian as `(row, col)` pairs,
    /// `row < m`, `col < n`. Asked once per solve; it fixes the order of the values of
    /// [`jacobian_values`](Self::jacobian_values). Repeated pairs are summed by Ipopt.
    /// If `m > 0` it must not be empty (an Ipopt requirement).
    fn jacobian_structure(&self) -> Vec<(usize, usize)>;

    /// Write the Jacobian entries at `x`, in the order of
    /// [`jacobian_structure`](Self::jacobian_structure); `false` reports an evaluation
    /// error.
    fn jacobian_values(&mut self, x: &[f64], vals: &mut [f64]) -> bool;

    /// The sparsity structure of the exact Hessian of the Lagrangian, lower triangle
    /// only (`row ≥ col`), or `None` (the default) if no exact Hessian is provided; then
    /// Ipopt uses a limited-memory quasi-Newton approximation. Asked once per solve.
    fn hessian_structure(&self) -> Option<Vec<(usize, usize)>> {
        None
    }

    /// Write the entries of `obj_factor ∇²f(x) + Σ_j lambda_j ∇²g_j(x)` in the order of
    /// [`hessian_structure`](Self::hessian_structure); `false` reports an evaluation
    /// error. Only called if `hessian_structure` returns `Some`.
    fn hessian_values(
        &mut self,
        _x: &[f64],
        _obj_factor: f64,
        _lambda: &[f64],
        _vals: &mut [f64],
    ) -> bool {
        false
    }
}

/// Value of a free-form Ipopt option (see [`IpoptOptions::extra`]).
#[derive(Clone, Debug, PartialEq)]
pub enum OptionValue {
    /// A string option (`AddIpoptStrOption`).
    Str(String),
    /// A numeric option (`AddIpoptNumOption`).
    Num(f64),
    /// An integer option (`AddIpoptIntOption`).
    Int(i32),
}

impl std::fmt::Display for OptionValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OptionValue::Str(s) => write!(f, "\"{s}\""),
            OptionValue::Num(v) => write!(f, "{v:e}"),
            OptionValue::Int(v) => write!(f, "{v}"),
        }
    }
}

impl From<&str> for OptionValue {
    fn from(v: &str) -> Self {
        OptionValue::Str(v.to_owned())
    }
}

impl From<String> for OptionValue {
    fn from(v: String) -> Self {
        OptionValue::Str(v)
    }
}

impl From<f64> for OptionValue {
    fn from(v: f64) -> Self {
        OptionValue::Num(v)
    }
}

impl From<i32> for OptionValue {
    fn from(v: i32) -> Self {
        OptionValue::Int(v)
    }
}

/// Ipopt options of one solve. The defaults are Ipopt's own defaults, except that
/// output is silent (`print_level = 0`, banner suppressed).
///
/// Options are applied in this order: `sb`, `option_file_name` (empty: no options
/// file), the named fields below, `hessian_approximation = limited-memory` when the
/// problem has no exact Hessian, then [`extra`](Self::extra) in order, so `extra` can
/// override anything set before.
#[derive(Clone, Debug, PartialEq)]
pub struct IpoptOptions {
    /// Desired relative convergence tolerance (`tol`, default 1e-8).
    pub tol: f64,
    /// "Acceptable" tolerance (`acceptable_tol`, default 1e-6).
    pub acceptable_tol: f64,
    /// Maximum number of iterations (`max_iter`, default 3000).
    pub max_iter: u32,
    /// Console verbosity 0–12 (`print_level`, default 0 = silent).
    pub print_level: i32,
    /// Barrier update strategy, `monotone` or `adaptive` (`mu_strategy`, default
    /// `monotone`).
    pub mu_strategy: String,
    /// Scaling of the NLP, e.g. `gradient-based`, `none`, `equilibration-based`
    /// (`nlp_scaling_method`, default `gradient-based`).
    pub nlp_scaling_method: String,
    /// Linear solver (`linear_solver`, default `mumps`, the only one of the Debian
    /// build).
    pub linear_solver: String,
    /// Maximum CPU time in seconds (`max_cpu_time`, default 1e6).
    pub max_cpu_time: f64,
    /// Suppress the Ipopt banner (`sb = yes`, default `true`).
    pub suppress_banner: bool,
    /// Further options as `(name, value)`, applied last.
    pub extra: Vec<(String, OptionValue)>,
}

impl Default for IpoptOptions {
    fn default() -> Self {
        IpoptOptions {
            tol: 1e-8,
            acceptable_tol: 1e-6,
            max_iter: 3000,
            print_level: 0,
            mu_strategy: "monotone".to_owned(),
            nlp_scaling_method: "gradient-based".to_owned(),
            linear_solver: "mumps".to_owned(),
            max_cpu_time: 1e6,
            suppress_banner: true,
            extra: Vec::new(),
        }
    }
}

impl IpoptOptions {
    /// Append a free-form option to [`extra`](Self::extra) (builder style).
    pub fn with(mut self, name: impl Into<String>, value: impl Into<OptionValue>) -> Self {
        self.extra.push((name.into(), value.into()));
        self
    }
}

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

/// Set-up errors of [`solve`]. A solve that ran is never an error, whatever its status.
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
    /// Wall-clock time of the whole [`solve`] call, including waits for the Ipopt lock
    /// (see the module docs, section *Threads*).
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

/// Per-solve state reached through Ipopt's `user_data` pointer.
struct Session<'a, P: NlpProblem + ?Sized> {
    problem: &'a mut P,
    n: usize,
    m: usize,
    jac: Vec<(Index, Index)>,
    hess: Option<Vec<(Index, Index)>>,
    iterations: usize,
    panic: Option<String>,
    /// Held while control is inside Ipopt, released during problem evaluations.
    guard: Option<MutexGuard<'static, ()>>,
}

impl<P: NlpProblem + ?Sized> Session<'_, P> {
    /// Run `f` on the problem with the Ipopt lock released, catching panics. `None` if
    /// `f` panicked now or a callback panicked before (then `f` is not run).
    fn call<R>(&mut self, f: impl FnOnce(&mut P) -> R) -> Option<R> {
        if self.panic.is_some() {
            return None;
        }
        drop(self.guard.take());
        let problem = &mut *self.problem;
        let result = catch_unwind(AssertUnwindSafe(|| f(problem)));
        self.guard = Some(lock_ipopt());
        match result {
            Ok(r) => Some(r),
            Err(payload) => {
                let msg = payload
                    .downcast_ref::<&str>()
                    .map(|s| (*s).to_owned())
                    .or_else(|| payload.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "panic with a non-string payload".to_owned());
                self.panic = Some(msg);
                None
            }
        }
    }
}

/// Recover the session from Ipopt's `user_data`.
///
/// # Safety
/// `user_data` must be the pointer to the live `Session<P>` passed to `IpoptSolve`.
unsafe fn session<'s, 'a, P: NlpProblem + ?Sized>(
    user_data: UserDataPtr,
) -> &'s mut Session<'a, P> {
    unsafe { &mut *user_data.cast::<Session<'a, P>>() }
}

/// Build a slice from an Ipopt array, or an empty slice for a null pointer or length 0.
///
/// # Safety
/// A non-null `ptr` must point to `len` initialised numbers valid for the callback.
unsafe fn in_slice<'s>(ptr: *const Number, len: usize) -> &'s [f64] {
    if ptr.is_null() || len == 0 {
        &[]
    } else {
        unsafe { std::slice::from_raw_parts(ptr, len) }
    }
}

/// Mutable variant of [`in_slice`].
///
/// # Safety
/// A non-null `ptr` must point to `len` writable numbers valid for the callback.
unsafe fn out_slice<'s>(ptr: *mut Number, len: usize) -> &'s mut [f64] {
    if ptr.is_null() || len == 0 {
        &mut []
    } else {
        unsafe { std::slice::from_raw_parts_mut(ptr, len) }
    }
}

/// Convert to the C interface `Bool`.
fn to_bool(ok: bool) -> Bool {
    if ok {
        TRUE
    } else {
        FALSE
    }
}

/// Write a sparsity structure into Ipopt's index arrays.
///
/// # Safety
/// `rows` and `cols` must point to `structure.len()` writable indices.
unsafe fn write_structure(structure: &[(Index, Index)], rows: *mut Index, cols: *mut Index) {
    for (k, &(r, c)) in structure.iter().enumerate() {
        unsafe {
            *rows.add(k) = r;
            *cols.add(k) = c;
        }
    }
}

/// `Eval_F_CB` trampoline: [`NlpProblem::objective`].
unsafe extern "C" fn eval_f<P: NlpProblem + ?Sized>(
    _n: Index,
    x: *mut Number,
    _new_x: Bool,
    obj_value: *mut Number,
    user_data: UserDataPtr,
) -> Bool {
    let s = unsafe { session::<P>(user_data) };
    let x = unsafe { in_slice(x, s.n) };
    match s.call(|p| p.objective(x)) {
        Some(Some(v)) => {
            unsafe { *obj_value = v };
            TRUE
        }
        _ => FALSE,
    }
}

/// `Eval_Grad_F_CB` trampoline: [`NlpProblem::objective_grad`].
unsafe extern "C" fn eval_grad_f<P: NlpProblem + ?Sized>(
    _n: Index,
    x: *mut Number,
    _new_x: Bool,
    grad_f: *mut Number,
    user_data: UserDataPtr,
) -> Bool {
    let s = unsafe { session::<P>(user_data) };
    let x = unsafe { in_slice(x, s.n) };
    let grad = unsafe { out_slice(grad_f, s.n) };
    to_bool(s.call(|p| p.objective_grad(x, grad)) == Some(true))
}

/// `Eval_G_CB` trampoline: [`NlpProblem::constraints`].
unsafe extern "C" fn eval_g<P: NlpProblem + ?Sized>(
    _n: Index,
    x: *mut Number,
    _new_x: Bool,
    _m: Index,
    g: *mut Number,
    user_data: UserDataPtr,
) -> Bool {
    let s = unsafe { session::<P>(user_data) };
    let x = unsafe { in_slice(x, s.n) };
    let g = unsafe { out_slice(g, s.m) };
    to_bool(s.call(|p| p.constraints(x, g)) == Some(true))
}

/// `Eval_Jac_G_CB` trampoline: the stored Jacobian structure (when `values` is null)
/// or [`NlpProblem::jacobian_values`].
unsafe extern "C" fn eval_jac_g<P: NlpProblem + ?Sized>(
    _n: Index,
    x: *mut Number,
    _new_x: Bool,
    _m: Index,
    _nele_jac: Index,
    i_row: *mut Index,
    j_col: *mut Index,
    values: *mut Number,
    user_data: UserDataPtr,
) -> Bool {
    let s = unsafe { session::<P>(user_data) };
    if values.is_null() {
        if i_row.is_null() || j_col.is_null() {
            return FALSE;
        }
        unsafe { write_structure(&s.jac, i_row, j_col) };
        return TRUE;
    }
    let x = unsafe { in_slice(x, s.n) };
    let vals = unsafe { out_slice(values, s.jac.len()) };
    to_bool(s.call(|p| p.jacobian_values(x, vals)) == Some(true))
}

/// `Eval_H_CB` trampoline: the stored Hessian structure (when `values` is null) or
/// [`NlpProblem::hessian_values`]; fails if the problem has no exact Hessian.
unsafe extern "C" fn eval_h<P: NlpProblem + ?Sized>(
    _n: Index,
    x: *mut Number,
    _new_x: Bool,
    obj_factor: Number,
    _m: Index,
    lambda: *mut Number,
    _new_lambda: Bool,
    _nele_hess: Index,
    i_row: *mut Index,
    j_col: *mut Index,
    values: *mut Number,
    user_data: UserDataPtr,
) -> Bool {
    let s = unsafe { session::<P>(user_data) };
    let Some(hess) = s.hess.as_ref() else {
        return FALSE;
    };
    if values.is_null() {
        if i_row.is_null() || j_col.is_null() {
            return FALSE;
        }
        unsafe { write_structure(hess, i_row, j_col) };
        return TRUE;
    }
    let nele = hess.len();
    let x = unsafe { in_slice(x, s.n) };
    let lambda = unsafe { in_slice(lambda, s.m) };
    let vals = unsafe { out_slice(values, nele) };
    to_bool(s.call(|p| p.hessian_values(x, obj_factor, lambda, vals)) == Some(true))
}

/// `Intermediate_CB` trampoline: records the iteration counter and stops Ipopt after a
/// callback panic. Runs no problem code, so it keeps the Ipopt lock.
unsafe extern "C" fn intermediate<P: NlpProblem + ?Sized>(
    _alg_mod: Index,
    iter_count: Index,
    _obj_value: Number,
    _inf_pr: Number,
    _inf_du: Number,
    _mu: Number,
    _d_norm: Number,
    _regularization_size: Number,
    _alpha_du: Number,
    _alpha_pr: Number,
    _ls_trials: Index,
    user_data: UserDataPtr,
) -> Bool {
    let s = unsafe { session::<P>(user_data) };
    s.iterations = usize::try_from(iter_count).unwrap_or(0);
    to_bool(s.panic.is_none())
}

/// Convert a sparsity structure to Ipopt indices, checking ranges.
fn convert_structure(
    matrix: &'static str,
    entries: &[(usize, usize)],
    rows: usize,
    cols: usize,
    lower_triangle: bool,
) -> Result<Vec<(Index, Index)>, IpoptError> {
    if Index::try_from(entries.len()).is_err() {
        return Err(IpoptError::Dimension(format!(
            "{} {matrix} entries exceed Ipopt's index range",
            entries.len()
        )));
    }
    entries
        .iter()
        .enumerate()
        .map(|(k, &(r, c))| {
            if r >= rows || c >= cols {
                return Err(IpoptError::Structure {
                    matrix,
                    detail: format!("entry {k} = ({r}, {c}) outside {rows} × {cols}"),
                });
            }
            if lower_triangle && r < c {
                return Err(IpoptError::Structure {
                    matrix,
                    detail: format!("entry {k} = ({r}, {c}) above the diagonal (give row ≥ col)"),
                });
            }
            // Both fit: r < rows and c < cols, which fit in `Index` (checked by the caller).
            Ok((r as Index, c as Index))
        })
        .collect()
}

/// Owner of an `IpoptProblem`; frees it on drop. Must only be created and dropped
/// while the Ipopt lock is held.
struct Handle(ffi::IpoptProblem);

impl Drop for Handle {
    fn drop(&mut self) {
        // SAFETY: the pointer came from a successful CreateIpoptProblem and is freed once.
        unsafe { ffi::FreeIpoptProblem(self.0) };
    }
}

impl Handle {
    /// Set one option, mapping a rejection to [`IpoptError::InvalidOption`].
    fn set(&self, name: &str, value: &OptionValue) -> Result<(), IpoptError> {
        let rejected = || IpoptError::InvalidOption {
            name: name.to_owned(),
            value: value.to_string(),
        };
        let key = CString::new(name).map_err(|_| rejected())?;
        let key_ptr = key.as_ptr().cast_mut();
        // SAFETY: valid problem; Ipopt only reads the NUL-terminated strings (the C API
        // lacks `const`).
        let ok = unsafe {
            match value {
                OptionValue::Str(v) => {
                    let val = CString::new(v.as_str()).map_err(|_| rejected())?;
                    ffi::AddIpoptStrOption(self.0, key_ptr, val.as_ptr().cast_mut())
                }
                OptionValue::Num(v) => ffi::AddIpoptNumOption(self.0, key_ptr, *v),
                OptionValue::Int(v) => ffi::AddIpoptIntOption(self.0, key_ptr, *v),
            }
        };
        if ok == FALSE {
            Err(rejected())
        } else {
            Ok(())
        }
    }

    /// Apply all options in the documented order.
    fn apply(&self, options: &IpoptOptions, exact_hessian: bool) -> Result<(), IpoptError> {
        let max_iter = i32::try_from(options.max_iter).map_err(|_| IpoptError::InvalidOption {
            name: "max_iter".to_owned(),
            value: options.max_iter.to_string(),
        })?;
        let str_opt = |v: &str| OptionValue::Str(v.to_owned());
        if options.suppress_banner {
            self.set("sb", &str_opt("yes"))?;
        }
        self.set("option_file_name", &str_opt(""))?;
        self.set("print_level", &OptionValue::Int(options.print_level))?;
        self.set("tol", &OptionValue::Num(options.tol))?;
        self.set("acceptable_tol", &OptionValue::Num(options.acceptable_tol))?;
        self.set("max_iter", &OptionValue::Int(max_iter))?;
        self.set("mu_strategy", &str_opt(&options.mu_strategy))?;
        self.set("nlp_scaling_method", &str_opt(&options.nlp_scaling_method))?;
        self.set("linear_solver", &str_opt(&options.linear_solver))?;
        self.set("max_cpu_time", &OptionValue::Num(options.max_cpu_time))?;
        if !exact_hessian {
            self.set("hessian_approximation", &str_opt("limited-memory"))?;
        }
        for (name, value) in &options.extra {
            self.set(name, value)?;
        }
        Ok(())
    }
}

/// Solve `problem` with Ipopt.
///
/// Returns `Err` only for set-up errors (see [`IpoptError`]); a solve that ran returns
/// its [`IpoptSolution`] whatever the status. May be called from several threads at
/// once for different problems (see the module docs, section *Threads*).
pub fn solve<P: NlpProblem + ?Sized>(
    problem: &mut P,
    options: &IpoptOptions,
) -> Result<IpoptSolution, IpoptError> {
    let start = Instant::now();
    let n = problem.num_variables();
    let m = problem.num_constraints();
    if n == 0 {
        return Err(IpoptError::Dimension(
            "the problem has no variables".to_owned(),
        ));
    }
    let (Ok(n_idx), Ok(m_idx)) = (Index::try_from(n), Index::try_from(m)) else {
        return Err(IpoptError::Dimension(format!(
            "n = {n}, m = {m} exceed Ipopt's index range"
        )));
    };
    let jac = convert_structure("Jacobian", &problem.jacobian_structure(), m, n, false)?;
    if m > 0 && jac.is_empty() {
        return Err(IpoptError::Dimension(format!(
            "{m} constraints but an empty Jacobian structure (Ipopt needs at least one entry)"
        )));
    }
    let hess = problem
        .hessian_structure()
        .map(|h| convert_structure("Hessian", &h, n, n, true))
        .transpose()?;

    let mut x_l = vec![f64::NEG_INFINITY; n];
    let mut x_u = vec![f64::INFINITY; n];
    problem.bounds(&mut x_l, &mut x_u);
    let mut g_l = vec![f64::NEG_INFINITY; m];
    let mut g_u = vec![f64::INFINITY; m];
    problem.constraint_bounds(&mut g_l, &mut g_u);
    let mut x = vec![0.0; n];
    problem.initial_point(&mut x);

    let mut g = vec![f64::NAN; m];
    let mut objective = f64::NAN;
    let mut mult_g = vec![0.0; m];
    let mut mult_x_lower = vec![0.0; n];
    let mut mult_x_upper = vec![0.0; n];

    // Lengths fit in `Index`: checked by `convert_structure`.
    let nele_jac = jac.len() as Index;
    let nele_hess = hess.as_ref().map_or(0, |h| h.len() as Index);
    let exact_hessian = hess.is_some();
    let mut session = Session {
        problem,
        n,
        m,
        jac,
        hess,
        iterations: 0,
        panic: None,
        guard: Some(lock_ipopt()),
    };
    let code = {
        // Created and dropped while `session.guard` holds the lock: callbacks release it
        // only temporarily and re-acquire it before returning to Ipopt.
        // SAFETY: the arrays have the stated lengths and are copied by Ipopt; the
        // callbacks match the C prototypes.
        let ptr = unsafe {
            ffi::CreateIpoptProblem(
                n_idx,
                x_l.as_mut_ptr(),
                x_u.as_mut_ptr(),
                m_idx,
                g_l.as_mut_ptr(),
                g_u.as_mut_ptr(),
                nele_jac,
                nele_hess,
                0,
                Some(eval_f::<P>),
                Some(eval_g::<P>),
                Some(eval_grad_f::<P>),
                Some(eval_jac_g::<P>),
                Some(eval_h::<P>),
            )
        };
        if ptr.is_null() {
            return Err(IpoptError::CreateFailed);
        }
        let handle = Handle(ptr);
        handle.apply(options, exact_hessian)?;
        // SAFETY: valid problem; the callback matches the C prototype.
        unsafe { ffi::SetIntermediateCallback(handle.0, Some(intermediate::<P>)) };
        let user_data = std::ptr::addr_of_mut!(session).cast::<c_void>();
        // SAFETY: all arrays have the lengths Ipopt expects (n or m); `user_data` points
        // to `session`, which outlives the call and is only accessed through it meanwhile.
        unsafe {
            ffi::IpoptSolve(
                handle.0,
                x.as_mut_ptr(),
                g.as_mut_ptr(),
                &mut objective,
                mult_g.as_mut_ptr(),
                mult_x_lower.as_mut_ptr(),
                mult_x_upper.as_mut_ptr(),
                user_data,
            )
        }
    };
    drop(session.guard.take());
    let mut status = IpoptStatus::from_code(code).ok_or(IpoptError::UnknownStatus(code))?;
    if session.panic.is_some() {
        // Ipopt only saw failed evaluations (and may even report an earlier acceptable
        // point as a success); the solve was stopped on the problem's behalf.
        status = IpoptStatus::UserRequestedStop;
    }
    Ok(IpoptSolution {
        status,
        x,
        objective,
        constraints: g,
        mult_g,
        mult_x_lower,
        mult_x_upper,
        iterations: session.iterations,
        wall_time: start.elapsed(),
        callback_panic: session.panic,
    })
}
