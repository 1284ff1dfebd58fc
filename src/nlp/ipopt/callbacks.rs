//! The per-solve [`SolveState`] and the `extern "C"` trampolines Ipopt calls back into.
//!
//! Ipopt's `user_data` pointer is the address of the [`SolveState`] that
//! [`solve`](super::solve) creates on its stack and keeps alive (and otherwise
//! untouched) for the whole `IpoptSolve` call. Each trampoline first checks the
//! dimensions Ipopt passes (`n`, `m`, `nele_jac`, `nele_hess`) against the ones stored in
//! the solve state and reports an evaluation error (`FALSE`) on a mismatch, so the slices
//! it builds from Ipopt's arrays never use a length other than the one Ipopt announced.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::MutexGuard;

use super::ffi::{Bool, Index, Number, UserDataPtr, FALSE, TRUE};
use super::{lock_ipopt, NlpProblem};

/// Per-solve state reached through Ipopt's `user_data` pointer.
pub(super) struct SolveState<'a, P: NlpProblem + ?Sized> {
    pub(super) problem: &'a mut P,
    /// Number of variables, as passed to `CreateIpoptProblem`.
    pub(super) n: usize,
    /// Number of constraints, as passed to `CreateIpoptProblem`.
    pub(super) m: usize,
    /// Jacobian structure; its length is the `nele_jac` passed to `CreateIpoptProblem`.
    pub(super) jac: Vec<(Index, Index)>,
    /// Hessian structure; its length (0 if `None`) is the `nele_hess` passed to
    /// `CreateIpoptProblem`.
    pub(super) hess: Option<Vec<(Index, Index)>>,
    pub(super) iterations: usize,
    pub(super) panic: Option<String>,
    /// Held while control is inside Ipopt, released during problem evaluations.
    pub(super) guard: Option<MutexGuard<'static, ()>>,
}

impl<P: NlpProblem + ?Sized> SolveState<'_, P> {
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
                self.panic = Some(panic_message(payload.as_ref()));
                None
            }
        }
    }
}

/// The message of a caught panic (its `&str` or `String` payload).
pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panic with a non-string payload".to_owned())
}

/// Recover the solve state from Ipopt's `user_data`.
///
/// # Safety
/// `user_data` must be the pointer to the live `SolveState<P>` passed to `IpoptSolve`, and
/// no other reference to that solve state may be used while the returned one is.
// SAFETY: the contract above is what makes the cast and the exclusive borrow sound:
// Ipopt hands `user_data` back unmodified, `solve` does not touch `solve_state` during
// `IpoptSolve`, and Ipopt runs one callback at a time on the solving thread.
unsafe fn solve_state<'s, 'a, P: NlpProblem + ?Sized>(
    user_data: UserDataPtr,
) -> &'s mut SolveState<'a, P> {
    // SAFETY: by the caller's contract `user_data` is the non-null, aligned address of a
    // live `SolveState<'a, P>` (the same `P` the trampolines were instantiated with) that
    // nothing else accesses while the returned reference is in use.
    unsafe { &mut *user_data.cast::<SolveState<'a, P>>() }
}

/// Build a slice from an Ipopt array, or an empty slice for a null pointer or length 0.
///
/// # Safety
/// A non-null `ptr` must point to `len` initialised numbers that stay valid and
/// unmodified while the slice is used (i.e. during the callback).
// SAFETY: the contract above is exactly the precondition of `slice::from_raw_parts`;
// callers pass the array Ipopt gave the callback with the length Ipopt announced for it.
unsafe fn in_slice<'s>(ptr: *const Number, len: usize) -> &'s [f64] {
    if ptr.is_null() || len == 0 {
        &[]
    } else {
        // SAFETY: `ptr` is non-null and, by the caller's contract, points to `len`
        // initialised `f64`s valid for `'s`: one C `double` array, hence aligned and
        // within `isize::MAX` bytes.
        unsafe { std::slice::from_raw_parts(ptr, len) }
    }
}

/// Mutable variant of [`in_slice`].
///
/// # Safety
/// A non-null `ptr` must point to `len` writable numbers that nothing else reads or
/// writes while the slice is used (i.e. during the callback). Ipopt's output arrays may
/// hold stale or never-written numbers; the problem methods only write them
/// ([`NlpProblem`]: "write … into"), so no such value is relied on.
// SAFETY: the contract above is exactly the precondition of `slice::from_raw_parts_mut`;
// callers pass an output array Ipopt gave the callback with the length Ipopt announced.
unsafe fn out_slice<'s>(ptr: *mut Number, len: usize) -> &'s mut [f64] {
    if ptr.is_null() || len == 0 {
        &mut []
    } else {
        // SAFETY: `ptr` is non-null and, by the caller's contract, points to `len`
        // writable `f64`s exclusively ours for `'s`: one C `double` array (distinct from
        // Ipopt's input arrays), hence aligned and within `isize::MAX` bytes.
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

/// `true` if the dimension `got` that Ipopt passed to a callback is the stored `expected`.
fn dim_ok(got: Index, expected: usize) -> bool {
    usize::try_from(got) == Ok(expected)
}

/// Write a sparsity structure into Ipopt's index arrays.
///
/// # Safety
/// `rows` and `cols` must point to `structure.len()` writable indices.
// SAFETY: the contract above covers every write of the loop (offsets `0..len`); callers
// have checked that Ipopt's `nele_jac` / `nele_hess` equals `structure.len()`.
unsafe fn write_structure(structure: &[(Index, Index)], rows: *mut Index, cols: *mut Index) {
    for (k, &(r, c)) in structure.iter().enumerate() {
        // SAFETY: `k < structure.len()`, and by the caller's contract `rows` and `cols`
        // point to at least `structure.len()` writable, aligned `Index` values.
        unsafe {
            *rows.add(k) = r;
            *cols.add(k) = c;
        }
    }
}

/// `Eval_F_CB` trampoline: [`NlpProblem::objective`].
///
/// # Safety
/// Called by Ipopt only: `user_data` is the live `SolveState` of this solve, `x` points to
/// `n` numbers and `obj_value` to one writable number.
// SAFETY: sound under the contract above, which Ipopt's C interface guarantees for the
// `Eval_F_CB` registered by `solve` (it passes back the `user_data` given to
// `IpoptSolve`); `n` is checked against the solve state before `x` is read.
pub(super) unsafe extern "C" fn eval_f<P: NlpProblem + ?Sized>(
    n: Index,
    x: *mut Number,
    _new_x: Bool,
    obj_value: *mut Number,
    user_data: UserDataPtr,
) -> Bool {
    // SAFETY: `user_data` is the pointer to the live `SolveState<P>` that `solve` passed to
    // `IpoptSolve` and does not touch until it returns; this is the only reference.
    let s = unsafe { solve_state::<P>(user_data) };
    if !dim_ok(n, s.n) || obj_value.is_null() {
        return FALSE;
    }
    // SAFETY: Ipopt's `x` holds `n` numbers for the duration of the call, and `n == s.n`
    // was checked above.
    let x = unsafe { in_slice(x, s.n) };
    match s.call(|p| p.objective(x)) {
        Some(Some(v)) => {
            // SAFETY: `obj_value` is non-null (checked above) and points to the one
            // writable `Number` Ipopt provides for the result.
            unsafe { *obj_value = v };
            TRUE
        }
        _ => FALSE,
    }
}

/// `Eval_Grad_F_CB` trampoline: [`NlpProblem::objective_grad`].
///
/// # Safety
/// Called by Ipopt only: `user_data` is the live `SolveState` of this solve, `x` points to
/// `n` numbers and `grad_f` to `n` writable numbers.
// SAFETY: sound under the contract above, which Ipopt's C interface guarantees for the
// `Eval_Grad_F_CB` registered by `solve`; `n` is checked before any slice is built.
pub(super) unsafe extern "C" fn eval_grad_f<P: NlpProblem + ?Sized>(
    n: Index,
    x: *mut Number,
    _new_x: Bool,
    grad_f: *mut Number,
    user_data: UserDataPtr,
) -> Bool {
    // SAFETY: `user_data` is the pointer to the live `SolveState<P>` that `solve` passed to
    // `IpoptSolve` and does not touch until it returns; this is the only reference.
    let s = unsafe { solve_state::<P>(user_data) };
    if !dim_ok(n, s.n) {
        return FALSE;
    }
    // SAFETY: Ipopt's `x` holds `n` numbers during the call, and `n == s.n` (checked).
    let x = unsafe { in_slice(x, s.n) };
    // SAFETY: Ipopt's `grad_f` is a separate output array of `n` writable numbers during
    // the call, and `n == s.n` (checked).
    let grad = unsafe { out_slice(grad_f, s.n) };
    to_bool(s.call(|p| p.objective_grad(x, grad)) == Some(true))
}

/// `Eval_G_CB` trampoline: [`NlpProblem::constraints`].
///
/// # Safety
/// Called by Ipopt only: `user_data` is the live `SolveState` of this solve, `x` points to
/// `n` numbers and `g` to `m` writable numbers.
// SAFETY: sound under the contract above, which Ipopt's C interface guarantees for the
// `Eval_G_CB` registered by `solve`; `n` and `m` are checked before any slice is built.
pub(super) unsafe extern "C" fn eval_g<P: NlpProblem + ?Sized>(
    n: Index,
    x: *mut Number,
    _new_x: Bool,
    m: Index,
    g: *mut Number,
    user_data: UserDataPtr,
) -> Bool {
    // SAFETY: `user_data` is the pointer to the live `SolveState<P>` that `solve` passed to
    // `IpoptSolve` and does not touch until it returns; this is the only reference.
    let s = unsafe { solve_state::<P>(user_data) };
    if !dim_ok(n, s.n) || !dim_ok(m, s.m) {
        return FALSE;
    }
    // SAFETY: Ipopt's `x` holds `n` numbers during the call, and `n == s.n` (checked).
    let x = unsafe { in_slice(x, s.n) };
    // SAFETY: Ipopt's `g` is a separate output array of `m` writable numbers during the
    // call, and `m == s.m` (checked).
    let g = unsafe { out_slice(g, s.m) };
    to_bool(s.call(|p| p.constraints(x, g)) == Some(true))
}

/// `Eval_Jac_G_CB` trampoline: the stored Jacobian structure (when `values` is null)
/// or [`NlpProblem::jacobian_values`].
///
/// # Safety
/// Called by Ipopt only: `user_data` is the live `SolveState` of this solve; in structure
/// mode (`values` null) `i_row` and `j_col` point to `nele_jac` writable indices,
/// otherwise `x` points to `n` numbers and `values` to `nele_jac` writable numbers.
// SAFETY: sound under the contract above, which Ipopt's C interface guarantees for the
// `Eval_Jac_G_CB` registered by `solve`; `n`, `m` and `nele_jac` are checked first.
pub(super) unsafe extern "C" fn eval_jac_g<P: NlpProblem + ?Sized>(
    n: Index,
    x: *mut Number,
    _new_x: Bool,
    m: Index,
    nele_jac: Index,
    i_row: *mut Index,
    j_col: *mut Index,
    values: *mut Number,
    user_data: UserDataPtr,
) -> Bool {
    // SAFETY: `user_data` is the pointer to the live `SolveState<P>` that `solve` passed to
    // `IpoptSolve` and does not touch until it returns; this is the only reference.
    let s = unsafe { solve_state::<P>(user_data) };
    if !dim_ok(n, s.n) || !dim_ok(m, s.m) || !dim_ok(nele_jac, s.jac.len()) {
        return FALSE;
    }
    if values.is_null() {
        if i_row.is_null() || j_col.is_null() {
            return FALSE;
        }
        // SAFETY: in structure mode Ipopt's `i_row` and `j_col` (non-null, checked) hold
        // `nele_jac` writable indices, and `nele_jac == s.jac.len()` (checked).
        unsafe { write_structure(&s.jac, i_row, j_col) };
        return TRUE;
    }
    // SAFETY: Ipopt's `x` holds `n` numbers during the call, and `n == s.n` (checked).
    let x = unsafe { in_slice(x, s.n) };
    // SAFETY: Ipopt's `values` is a separate output array of `nele_jac` writable numbers
    // during the call, and `nele_jac == s.jac.len()` (checked).
    let vals = unsafe { out_slice(values, s.jac.len()) };
    to_bool(s.call(|p| p.jacobian_values(x, vals)) == Some(true))
}

/// `Eval_H_CB` trampoline: the stored Hessian structure (when `values` is null) or
/// [`NlpProblem::hessian_values`]; fails if the problem has no exact Hessian.
///
/// # Safety
/// Called by Ipopt only: `user_data` is the live `SolveState` of this solve; in structure
/// mode (`values` null) `i_row` and `j_col` point to `nele_hess` writable indices,
/// otherwise `x` points to `n` numbers, `lambda` to `m` numbers and `values` to
/// `nele_hess` writable numbers.
// SAFETY: sound under the contract above, which Ipopt's C interface guarantees for the
// `Eval_H_CB` registered by `solve`; `n`, `m` and `nele_hess` are checked first.
pub(super) unsafe extern "C" fn eval_h<P: NlpProblem + ?Sized>(
    n: Index,
    x: *mut Number,
    _new_x: Bool,
    obj_factor: Number,
    m: Index,
    lambda: *mut Number,
    _new_lambda: Bool,
    nele_hess: Index,
    i_row: *mut Index,
    j_col: *mut Index,
    values: *mut Number,
    user_data: UserDataPtr,
) -> Bool {
    // SAFETY: `user_data` is the pointer to the live `SolveState<P>` that `solve` passed to
    // `IpoptSolve` and does not touch until it returns; this is the only reference.
    let s = unsafe { solve_state::<P>(user_data) };
    let Some(hess) = s.hess.as_ref() else {
        return FALSE;
    };
    let nele = hess.len();
    if !dim_ok(n, s.n) || !dim_ok(m, s.m) || !dim_ok(nele_hess, nele) {
        return FALSE;
    }
    if values.is_null() {
        if i_row.is_null() || j_col.is_null() {
            return FALSE;
        }
        // SAFETY: in structure mode Ipopt's `i_row` and `j_col` (non-null, checked) hold
        // `nele_hess` writable indices, and `nele_hess == hess.len()` (checked).
        unsafe { write_structure(hess, i_row, j_col) };
        return TRUE;
    }
    // SAFETY: Ipopt's `x` holds `n` numbers during the call, and `n == s.n` (checked).
    let x = unsafe { in_slice(x, s.n) };
    // SAFETY: Ipopt's `lambda` holds `m` numbers during the call, and `m == s.m`
    // (checked).
    let lambda = unsafe { in_slice(lambda, s.m) };
    // SAFETY: Ipopt's `values` is a separate output array of `nele_hess` writable
    // numbers during the call, and `nele_hess == hess.len()` (checked).
    let vals = unsafe { out_slice(values, nele) };
    to_bool(s.call(|p| p.hessian_values(x, obj_factor, lambda, vals)) == Some(true))
}

/// `Intermediate_CB` trampoline: records the iteration counter and stops Ipopt after a
/// callback panic. Runs no problem code, so it keeps the Ipopt lock.
///
/// # Safety
/// Called by Ipopt only: `user_data` is the live `SolveState` of this solve.
// SAFETY: sound under the contract above, which Ipopt's C interface guarantees for the
// `Intermediate_CB` registered by `solve`; no array is read.
pub(super) unsafe extern "C" fn intermediate<P: NlpProblem + ?Sized>(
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
    // SAFETY: `user_data` is the pointer to the live `SolveState<P>` that `solve` passed to
    // `IpoptSolve` and does not touch until it returns; this is the only reference.
    let s = unsafe { solve_state::<P>(user_data) };
    s.iterations = usize::try_from(iter_count).unwrap_or(0);
    to_bool(s.panic.is_none())
}
