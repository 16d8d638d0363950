//! Render a scene file (or a bare model) to an image, with progress.
//!
//! `cargo run --release --example render_file -- scenes/example.toml example.png`

use strahl::{Backend, RenderOptions, Renderer, Scene};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let input = args.next().unwrap_or_else(|| "scenes/example.toml".into());
    let output = args.next().unwrap_or_else(|| "example.png".into());

    let scene = Scene::load(&input)?;
    let renderer = Renderer::new(Backend::Auto)?;
    let mut shown = 0;
    let mut progress = |done: f64| {
        let percent = (done * 100.0) as u32;
        if percent >= shown + 10 || percent == 100 {
            eprintln!("{percent}%");
            shown = percent;
        }
    };
    let image = renderer.render_with(
        &scene,
        RenderOptions {
            progress: Some(&mut progress),
            ..RenderOptions::default()
        },
    )?;
    image.save(&output)?;
    println!(
        "{input} -> {output}: {}x{} on {}",
        image.width(),
        image.height(),
        renderer.device()
    );
    Ok(())
}
