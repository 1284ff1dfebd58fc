//! Build script: link Ipopt's C interface dynamically.
//!
//! The Debian package `coinor-libipopt-dev` installs `libipopt.so` (Ipopt 3.11.9, MUMPS
//! linear solver) in `/usr/lib`. That directory is always searched; in addition every
//! `-L` directory reported by `pkg-config --libs-only-L ipopt` is added, when pkg-config
//! is available. The library is linked as a shared library (never statically): its
//! own dependencies (MUMPS, LAPACK, BLAS, gfortran) are recorded in its `DT_NEEDED`
//! entries and resolved by the dynamic loader.

use std::process::Command;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=PKG_CONFIG_PATH");
    println!("cargo:rustc-link-search=native=/usr/lib");
    if let Ok(out) = Command::new("pkg-config")
        .args(["--libs-only-L", "ipopt"])
        .output()
    {
        if out.status.success() {
            let flags = String::from_utf8_lossy(&out.stdout);
            for dir in flags
                .split_whitespace()
                .filter_map(|f| f.strip_prefix("-L"))
            {
                if dir != "/usr/lib" {
                    println!("cargo:rustc-link-search=native={dir}");
                }
            }
        }
    }
    println!("cargo:rustc-link-lib=dylib=ipopt");
}
