#![deny(clippy::undocumented_unsafe_blocks)]
//! Thin safe wrapper over Ipopt's C interface (`IpStdCInterface.h`).
//!
//! # Design
//!
//! * **Linking.** The crate links the system's shared `libipopt` (Debian's Ipopt 3.11.9
//!   with MUMPS, see `build.rs`). Only the C interface is used: `CreateIpoptProblem`,
//!   `AddIpopt{Str,Num,Int}Option`, `SetIntermediateCallback`, `IpoptSolve` and
//!   `FreeIpoptProblem`, declared by hand in `ffi.rs` (no bindgen).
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
//!   pointer carries the per-solve `SolveState` (the problem, the sparsity structures, the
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
//!
//! # Layout
//!
//! * `mod.rs`: these docs, the re-exports, the process-wide lock, the problem handle and
//!   [`solve`].
//! * `ffi.rs`: the raw declarations of `IpStdCInterface.h`.
//! * `problem.rs`: the [`NlpProblem`] trait and the validation of its sparsity structures.
//! * `options.rs`: [`IpoptOptions`], [`OptionValue`] and applying them to a problem.
//! * `status.rs`: [`IpoptStatus`], [`IpoptSolution`] and [`IpoptError`].
//! * `callbacks.rs`: the per-solve state behind Ipopt's `user_data` and the
//!   `extern "C"` trampolines; each checks the dimensions Ipopt passes against the
//!   solve state's before touching an array.
//!
//! Every `unsafe` block carries a `// SAFETY:` comment
//! (`clippy::undocumented_unsafe_blocks` is denied here).

mod callbacks;
mod ffi;
mod options;
mod problem;
mod status;

use std::ffi::c_void;
use std::sync::{Mutex, MutexGuard, PoisonError};
use std::time::Instant;

pub use options::{IpoptOptions, OptionValue};
pub use problem::NlpProblem;
pub use status::{IpoptError, IpoptSolution, IpoptStatus};

#[cfg(feature = "ripopt")]
pub(crate) use callbacks::panic_message;
use callbacks::{eval_f, eval_g, eval_grad_f, eval_h, eval_jac_g, intermediate, SolveState};
use ffi::Index;
use problem::convert_structure;

/// The process-wide lock held while control is inside Ipopt (see the module docs,
/// section *Threads*). It guards no data.
static IPOPT_LOCK: Mutex<()> = Mutex::new(());

/// Acquire [`IPOPT_LOCK`]; poisoning is irrelevant because the lock guards no data.
fn lock_ipopt() -> MutexGuard<'static, ()> {
    IPOPT_LOCK.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Owner of an `IpoptProblem`; frees it on drop. Must only be created and dropped
/// while the Ipopt lock is held. Invariant: the pointer is non-null, came from
/// `CreateIpoptProblem` and is freed by nobody else, so it is valid for the handle's
/// whole lifetime.
struct Handle(ffi::IpoptProblem);

impl Drop for Handle {
    fn drop(&mut self) {
        // SAFETY: by the `Handle` invariant the pointer came from a successful (non-null)
        // `CreateIpoptProblem` and has not been freed; dropping is the single place that
        // frees it, and no borrow of the handle (hence no use of the pointer) outlives it.
        unsafe { ffi::FreeIpoptProblem(self.0) };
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
    let dims = index_dimensions(n, m)?;
    let (jac, hess) = sparsity_structures(problem, n, m)?;
    let mut arrays = IpoptArrays::of(problem, n, m);
    let exact_hessian = hess.is_some();
    let mut solve_state = SolveState {
        problem,
        n,
        m,
        jac,
        hess,
        iterations: 0,
        panic: None,
        guard: Some(lock_ipopt()),
    };
    let code = create_and_solve(&mut solve_state, &mut arrays, dims, options, exact_hessian)?;
    drop(solve_state.guard.take());
    let mut status = IpoptStatus::from_code(code).ok_or(IpoptError::UnknownStatus(code))?;
    if solve_state.panic.is_some() {
        // Ipopt only saw failed evaluations (and may even report an earlier acceptable
        // point as a success); the solve was stopped on the problem's behalf.
        status = IpoptStatus::UserRequestedStop;
    }
    Ok(IpoptSolution {
        status,
        x: arrays.x,
        objective: arrays.objective,
        constraints: arrays.g,
        mult_g: arrays.mult_g,
        mult_x_lower: arrays.mult_x_lower,
        mult_x_upper: arrays.mult_x_upper,
        iterations: solve_state.iterations,
        wall_time: start.elapsed(),
        callback_panic: solve_state.panic,
    })
}

/// The numbers of variables `n ≥ 1` and constraints `m` as Ipopt's `Index`.
fn index_dimensions(n: usize, m: usize) -> Result<(Index, Index), IpoptError> {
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
    Ok((n_idx, m_idx))
}

/// A sparse matrix structure as Ipopt takes it: `(row, column)` per entry.
type Structure = Vec<(Index, Index)>;

/// The validated structures of the constraint Jacobian (m × n, at least one entry when
/// m > 0) and, if the problem has an exact Hessian, of its lower triangle (n × n).
fn sparsity_structures<P: NlpProblem + ?Sized>(
    problem: &P,
    n: usize,
    m: usize,
) -> Result<(Structure, Option<Structure>), IpoptError> {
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
    Ok((jac, hess))
}

/// The arrays of one solve: the variable and constraint bounds Ipopt reads, the starting
/// point and multipliers it reads and overwrites with the solution's, the constraints and
/// objective it writes.
struct IpoptArrays {
    x_l: Vec<f64>,
    x_u: Vec<f64>,
    g_l: Vec<f64>,
    g_u: Vec<f64>,
    x: Vec<f64>,
    g: Vec<f64>,
    objective: f64,
    mult_g: Vec<f64>,
    mult_x_lower: Vec<f64>,
    mult_x_upper: Vec<f64>,
}

impl IpoptArrays {
    /// The bounds (unbounded unless the problem sets them), starting point and initial
    /// multipliers of `problem` with `n` variables and `m` constraints.
    fn of<P: NlpProblem + ?Sized>(problem: &mut P, n: usize, m: usize) -> Self {
        let mut a = Self {
            x_l: vec![f64::NEG_INFINITY; n],
            x_u: vec![f64::INFINITY; n],
            g_l: vec![f64::NEG_INFINITY; m],
            g_u: vec![f64::INFINITY; m],
            x: vec![0.0; n],
            g: vec![f64::NAN; m],
            objective: f64::NAN,
            mult_g: vec![0.0; m],
            mult_x_lower: vec![0.0; n],
            mult_x_upper: vec![0.0; n],
        };
        problem.bounds(&mut a.x_l, &mut a.x_u);
        problem.constraint_bounds(&mut a.g_l, &mut a.g_u);
        problem.initial_point(&mut a.x);
        // (Ipopt reads them only with `warm_start_init_point = yes`; otherwise they are outputs)
        problem.initial_multipliers(&mut a.mult_g, &mut a.mult_x_lower, &mut a.mult_x_upper);
        a
    }
}

/// Create the Ipopt problem of `solve_state` (dimensions `(n, m)`), apply `options` and
/// run `IpoptSolve` on `arrays`; returns Ipopt's status code. Must be called while
/// `solve_state.guard` holds the lock: the problem is created and dropped under it, and the
/// callbacks release it only temporarily and re-acquire it before returning to Ipopt.
fn create_and_solve<P: NlpProblem + ?Sized>(
    solve_state: &mut SolveState<'_, P>,
    arrays: &mut IpoptArrays,
    (n_idx, m_idx): (Index, Index),
    options: &IpoptOptions,
    exact_hessian: bool,
) -> Result<i32, IpoptError> {
    // Lengths fit in `Index`: checked by `convert_structure`.
    let nele_jac = solve_state.jac.len() as Index;
    let nele_hess = solve_state.hess.as_ref().map_or(0, |h| h.len() as Index);
    // SAFETY: `x_l`, `x_u` hold `n = n_idx` numbers and `g_l`, `g_u` hold `m = m_idx`
    // numbers (`IpoptArrays::of`; Ipopt copies them during the call and keeps no pointer);
    // `nele_jac` and `nele_hess` are the lengths of the structures stored in `solve_state`,
    // which the trampolines check again on every call. The trampolines are instantiated for
    // this `P`, match the C prototypes of `ffi`, and are only ever called with the
    // `user_data` given to `IpoptSolve` below (a `SolveState<P>`).
    let ptr = unsafe {
        ffi::CreateIpoptProblem(
            n_idx,
            arrays.x_l.as_mut_ptr(),
            arrays.x_u.as_mut_ptr(),
            m_idx,
            arrays.g_l.as_mut_ptr(),
            arrays.g_u.as_mut_ptr(),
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
    // SAFETY: `handle.0` is the live problem created above (non-null, freed only when
    // `handle` drops); `intermediate::<P>` matches `Intermediate_CB` and expects the
    // same `SolveState<P>` user data as the other trampolines.
    unsafe { ffi::SetIntermediateCallback(handle.0, Some(intermediate::<P>)) };
    let user_data = std::ptr::from_mut(solve_state).cast::<c_void>();
    // SAFETY: `handle.0` is the live problem created above with these `n` and `m`;
    // `x`, `mult_x_lower`, `mult_x_upper` hold `n` numbers, `g` and `mult_g` hold `m`,
    // `objective` is one number, all live and unaliased until the call returns.
    // `user_data` points to `solve_state`, a `SolveState<P>` that outlives the call and
    // that this function does not touch until the call returns, so the trampolines'
    // mutable access through it is exclusive.
    let code = unsafe {
        ffi::IpoptSolve(
            handle.0,
            arrays.x.as_mut_ptr(),
            arrays.g.as_mut_ptr(),
            &mut arrays.objective,
            arrays.mult_g.as_mut_ptr(),
            arrays.mult_x_lower.as_mut_ptr(),
            arrays.mult_x_upper.as_mut_ptr(),
            user_data,
        )
    };
    Ok(code)
}
