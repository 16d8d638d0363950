//! Progress of a study run: every render of the study reports its samples to one display
//! (installed for the run on its thread), so that it moves at least once a second.

use super::{SAMPLERS, StudyOptions};
use crate::film::FilterKind;
use crate::progress::{Progress, ProgressMode};
use std::cell::RefCell;

thread_local! {
    static CURRENT: RefCell<Option<Progress>> = const { RefCell::new(None) };
}

/// Run `f` with the study's progress display (`None` when no study is reporting).
pub fn with<T>(f: impl FnOnce(&mut Option<&mut Progress>) -> T) -> T {
    CURRENT.with(|c| {
        let mut current = c.borrow_mut();
        let mut progress = current.as_mut();
        f(&mut progress)
    })
}

/// The samples a study run traces: the reference, the comparisons and the convergence
/// series, every one for each seed.
pub fn study_samples(options: &StudyOptions) -> u64 {
    let pixels = options.width as u64 * options.height as u64;
    let k = options.reference_scale.max(1) as u64;
    let reference = pixels * k * k * options.reference_spp as u64;
    let seeds = options.seeds.len() as u64;
    let samplers = SAMPLERS.len() as u64;
    let comparisons: u64 = options.spp.iter().map(|&s| s as u64).sum::<u64>()
        * samplers
        * FilterKind::ALL.len() as u64
        * options.radii.len() as u64;
    let convergence = options
        .convergence_spp
        .iter()
        .map(|&s| s as u64)
        .sum::<u64>()
        * samplers;
    reference + (comparisons + convergence) * seeds * pixels
}

/// Run `f` (a study) showing its progress in `mode`, `total` samples in all.
pub fn reporting<T>(mode: ProgressMode, total: u64, f: impl FnOnce() -> T) -> T {
    CURRENT.with(|c| *c.borrow_mut() = Some(Progress::new(mode, total, None)));
    let result = f();
    CURRENT.with(|c| {
        if let Some(mut p) = c.borrow_mut().take() {
            p.finish();
        }
    });
    result
}
