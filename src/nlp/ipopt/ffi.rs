//! Raw declarations of `IpStdCInterface.h` (Ipopt 3.11), written by hand (no bindgen).
//!
//! Only the types and functions the wrapper uses are declared. Nothing here is safe to
//! call directly; the safe layer is in the sibling modules.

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

/// `TRUE` of the C interface.
pub const TRUE: Bool = 1;
/// `FALSE` of the C interface.
pub const FALSE: Bool = 0;

/// Opaque `struct IpoptProblemInfo`.
#[repr(C)]
pub struct IpoptProblemInfo {
    _opaque: [u8; 0],
}

/// `IpoptProblem`.
pub type IpoptProblem = *mut IpoptProblemInfo;

/// `Eval_F_CB`.
pub type EvalF = unsafe extern "C" fn(Index, *mut Number, Bool, *mut Number, UserDataPtr) -> Bool;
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

// SAFETY: these signatures match `IpStdCInterface.h` of Ipopt 3.11 (the version linked
// by `build.rs`) argument for argument: `Index`, `Int` and `Bool` are C `int`, `Number` is
// C `double`, `IpoptProblem` is a pointer to the opaque `IpoptProblemInfo`, the callback
// types are the C prototypes above (`Option<fn>` has the nullable function-pointer
// layout), and `enum ApplicationReturnStatus` is returned as an `int`. The `char *`
// parameters lack `const` in the header but are only read by Ipopt.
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
    pub fn AddIpoptStrOption(problem: IpoptProblem, keyword: *mut c_char, val: *mut c_char)
        -> Bool;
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
