//! strahl: a Whitted-style raytracer whose work runs in WGSL compute shaders through
//! wgpu, with a CPU twin of every stage over the same flat buffers.
//!
//! Load a scene (a scene file, TOML text, a bare model, or a [`SceneBuilder`]), render it
//! with a [`Renderer`] on a [`Backend`], and use the [`Image`] it returns:
//!
//! ```
//! use strahl::{Backend, Camera, Light, Material, Renderer, Scene};
//!
//! let mut b = Scene::builder();
//! b.size(64, 48).camera(Camera { position: [0.0, 1.0, 4.0], ..Camera::default() });
//! let red = b.material(Material::matte([0.8, 0.1, 0.1]));
//! b.sphere([0.0, 0.0, 0.0], 1.0, red);
//! b.light(Light::Point { position: [3.0, 4.0, 5.0], color: [1.0; 3] });
//! let image = Renderer::new(Backend::Cpu)?.render(&b.build()?)?;
//! assert!(image.pixel(32, 24)[0] > image.pixel(32, 24)[2]); // red in the middle
//! # Ok::<(), strahl::Error>(())
//! ```
//!
//! [`Image::save`] writes PNG, EXR or HDR as `strahl render` does, and [`diff`] compares
//! images the way `strahl diff` does (for golden-image tests). The command-line program
//! is [`cli`]. Everything else is internal; the `internals` feature exposes it, unstable,
//! for strahl's own tests and benchmarks.

// One `unsafe` call, explained where it is: `wgpu::Device::create_pipeline_cache`
// (src/gpu/disk_cache.rs), which wgpu 30 marks unsafe for the cache data it trusts.
#![deny(unsafe_code)]
#![warn(missing_docs)]
// Without `internals`, items that only strahl's tests and benchmarks reach are dead to
// rustc (and their re-exports unused); with it (every test build, where clippy runs)
// everything is reachable and both lints see what they saw before.
#![cfg_attr(not(feature = "internals"), allow(dead_code, unused_imports))]

/// Declares internal modules: `pub` (hidden from the docs) with the `internals` feature,
/// `pub(crate)` without it.
macro_rules! internal {
    ($($m:ident),* $(,)?) => {
        $(
            #[cfg(feature = "internals")]
            #[doc(hidden)]
            pub mod $m;
            #[cfg(not(feature = "internals"))]
            pub(crate) mod $m;
        )*
    };
}

internal!(
    assets, bench, buffers, bvh, cpu, decode, error, film, film_exr, frame, gpu, image, interrupt,
    job, merge, model, output, progress, render, rng, scene, study, thumbnails, tile, types, view,
);

mod api;
pub mod cli;
pub mod diff;

pub use api::*;
pub use error::{Error, Location, Result};
