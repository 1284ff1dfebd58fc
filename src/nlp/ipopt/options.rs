//! Ipopt options: [`IpoptOptions`], free-form [`OptionValue`]s, and applying them to a
//! created problem in the documented order.

use std::ffi::CString;

use super::ffi::{self, FALSE};
use super::{Handle, IpoptError};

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

impl Handle {
    /// Set one option, mapping a rejection to [`IpoptError::InvalidOption`].
    fn set(&self, name: &str, value: &OptionValue) -> Result<(), IpoptError> {
        let rejected = || IpoptError::InvalidOption {
            name: name.to_owned(),
            value: value.to_string(),
        };
        let key = CString::new(name).map_err(|_| rejected())?;
        let key_ptr = key.as_ptr().cast_mut();
        let ok = match value {
            OptionValue::Str(v) => {
                let val = CString::new(v.as_str()).map_err(|_| rejected())?;
                // SAFETY: `self.0` is the live, non-null problem owned by this `Handle`
                // (freed only when the handle drops, after this borrow). `key` and `val`
                // are NUL-terminated `CString`s that outlive the call; Ipopt only reads
                // them and copies the option (the `*mut` is the header's missing `const`).
                unsafe { ffi::AddIpoptStrOption(self.0, key_ptr, val.as_ptr().cast_mut()) }
            }
            OptionValue::Num(v) => {
                // SAFETY: `self.0` is the live problem owned by this `Handle`; `key` is a
                // NUL-terminated `CString` that outlives the call and is only read.
                unsafe { ffi::AddIpoptNumOption(self.0, key_ptr, *v) }
            }
            OptionValue::Int(v) => {
                // SAFETY: `self.0` is the live problem owned by this `Handle`; `key` is a
                // NUL-terminated `CString` that outlives the call and is only read.
                unsafe { ffi::AddIpoptIntOption(self.0, key_ptr, *v) }
            }
        };
        if ok == FALSE {
            Err(rejected())
        } else {
            Ok(())
        }
    }

    /// Apply all options in the documented order.
    pub(super) fn apply(
        &self,
        options: &IpoptOptions,
        exact_hessian: bool,
    ) -> Result<(), IpoptError> {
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
