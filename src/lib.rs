//! strahl: a Whitted-style raytracer whose work runs in WGSL compute shaders through
//! wgpu, with a CPU twin of every stage over the same flat buffers.
//!
//! The pipeline: [`scene`] loads and checks a scene file, [`buffers`] builds the
//! two-level [`bvh`] and packs everything into the Pod [`types`], the trace and
//! reconstruction stages run on the GPU ([`gpu`]) or the CPU ([`cpu`]) tile by tile
//! ([`render`]), and [`output`] writes the image.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod assets;
pub mod bench;
pub mod buffers;
pub mod bvh;
pub mod cli;
pub mod cpu;
pub mod decode;
pub mod diff;
pub mod error;
pub mod film;
pub mod film_exr;
pub mod gpu;
pub mod interrupt;
pub mod job;
pub mod merge;
pub mod model;
pub mod output;
pub mod progress;
pub mod render;
pub mod scene;
pub mod study;
pub mod thumbnails;
pub mod types;
pub mod view;

pub use error::{Error, Result};
