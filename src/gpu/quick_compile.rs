//! Quick compiles for small jobs on llvmpipe. A cold render on lavapipe spends most of
//! a small job compiling the stages: llvmpipe optimises each shader's LLVM IR and
//! generates its code at `-O2`, 0.4 s to 1.4 s for `scenes/example.toml` on Mesa 22.3 and
//! 25, where its frame takes 0.04 s to 0.08 s. Mesa's `GALLIVM_PERF=nopt` skips the IR
//! passes and generates code at `-O0`: the compile takes a fraction, the frames run 1.4x
//! to 3.5x longer (docs/performance.md). So a job whose rays take less than the compile
//! it saves finishes sooner unoptimised; the images are the same to the bit.
//!
//! llvmpipe reads the variable once, when Vulkan first lists the devices, so the choice
//! is the process's and comes before any GPU instance: `strahl render` makes it from the
//! job's size ([`suits`]) and sets the variable through the binary ([`crate::cli::main`]),
//! since the library has no `unsafe` and setting the environment needs it. Where a user
//! has set `GALLIVM_PERF` (even to nothing), strahl leaves it. Mesa keys its shader cache
//! by these flags, so unoptimised code never reaches an optimised job. Other drivers do
//! not read the variable.

/// The environment variable llvmpipe reads its performance flags from.
pub const VARIABLE: &str = "GALLIVM_PERF";

/// The flag that turns llvmpipe's optimisation off.
pub const NO_OPT: &str = "nopt";

/// Most rays a job may be expected to trace for the quick compile to pay: measured cold
/// on Mesa 22.3 (the stricter of the two; on Mesa 25 the quick compile paid up to 7.4 M
/// rays), it gained 0.2-0.4 s at 0.15-0.74 M rays, was level at 2.3 M and lost 0.1-0.7 s
/// from 1.3 M on (docs/performance.md).
pub const MOST_RAYS: u64 = 1_000_000;

/// The rays a job is expected to trace: a camera ray per sample and a shadow ray per
/// sample and light (secondary rays left out: they depend on what the rays hit).
pub fn expected_rays(camera_samples: u64, lights: usize) -> u64 {
    camera_samples.saturating_mul(1 + lights as u64)
}

/// Whether a job of `camera_samples` camera rays under `lights` lights finishes sooner
/// with llvmpipe's quick compile.
pub fn suits(camera_samples: u64, lights: usize) -> bool {
    expected_rays(camera_samples, lights) <= MOST_RAYS
}

/// Whether `value` (of [`VARIABLE`]) holds [`NO_OPT`] among its comma-separated flags.
pub fn holds_no_opt(value: &str) -> bool {
    value.split([',', ' ', ':', ';']).any(|f| f.trim() == NO_OPT)
}

/// Whether this process asked llvmpipe for quick compiles.
pub fn in_effect() -> bool {
    std::env::var(VARIABLE).is_ok_and(|v| holds_no_opt(&v))
}

/// Whether the user left [`VARIABLE`] unset, so that strahl may choose.
pub fn unset() -> bool {
    std::env::var_os(VARIABLE).is_none()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_jobs_suit_and_large_ones_do_not() {
        // scenes/example.toml: 640x480, 1 spp, two lights.
        assert!(suits(640 * 480, 2));
        // The bench scenes: 1024x768, 1 spp, two lights (level on Mesa 22.3).
        assert!(!suits(1024 * 768, 2));
        // scenes/room.toml: 640x480, 4 spp, two lights.
        assert!(!suits(640 * 480 * 4, 2));
        assert!(suits(MOST_RAYS, 0));
        assert!(!suits(MOST_RAYS + 1, 0));
        assert!(!suits(u64::MAX, 3));
    }

    #[test]
    fn the_flag_is_found_among_others() {
        assert!(holds_no_opt("nopt"));
        assert!(holds_no_opt("brilinear,nopt"));
        assert!(!holds_no_opt(""));
        assert!(!holds_no_opt("no_quad_lod"));
        assert!(!holds_no_opt("noopt"));
    }
}
