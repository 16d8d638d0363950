//! strahl's integration tests, in one binary (one link of wgpu and naga instead of one
//! per file): each module is one concern, as its own doc comment says. Tests that need a
//! GPU use lavapipe where there is no GPU; with `CI=true` a missing adapter fails them.
//! Run one module with `cargo test --release --test it MODULE::`.

mod common;
mod model_data;

mod analytic;
mod api;
mod bad_input;
mod bvh;
mod cli;
mod cli_tools;
mod closed_form;
mod cpu_packets;
mod farm_recipe;
mod film_in_trace;
mod flat_packets;
mod fuzz;
mod gpu_vs_cpu;
mod hostile;
mod layers;
mod layout;
mod materials;
mod models;
mod models_cli;
mod packets;
mod pipeline_cache;
mod production;
mod quad_triangles;
mod quick_compile;
mod robust_cli;
mod sampling;
mod scene_features;
mod shaders;
mod shading;
mod shared_models;
mod sparse_rows;
mod study;
mod view;
mod watertight;
mod wavefront;
