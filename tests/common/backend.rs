//! Which committed inputs this test build can load.

/// Whether a problem or study file loads in this build: one on the ripopt backend needs the
/// cargo feature `ripopt` (the README's test command has it); without it the loader refuses
/// it by design, before any work.
pub fn loads_in_this_build(text: &str) -> bool {
    cfg!(feature = "ripopt") || !text.contains(r#"backend = "ripopt""#)
}
