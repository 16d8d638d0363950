//! `strahl assets` and `strahl info`: the procedural assets, and the adapters wgpu finds.

use crate::output::AtomicFile;
use anyhow::Context as _;
use std::path::Path;

/// Run `strahl info`: one line per GPU adapter.
pub(crate) fn info() -> anyhow::Result<()> {
    let adapters = crate::gpu::adapters();
    if adapters.is_empty() {
        println!("no GPU adapters found (`--backend cpu` renders on the CPU)");
    }
    for a in adapters {
        println!("{}", crate::gpu::describe(&a));
    }
    Ok(())
}

/// Run `strahl assets DIR`: write the meshes and textures, one line each.
pub(crate) fn assets(dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    for mesh in crate::assets::meshes() {
        let path = dir.join(mesh.name);
        let mut file = AtomicFile::create(&path)?;
        std::io::Write::write_all(file.writer(), mesh.text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
        file.commit()?;
        println!("{} ({} triangles)", path.display(), mesh.triangles);
    }
    for t in crate::assets::textures() {
        let path = dir.join(t.name);
        let mut file = AtomicFile::create(&path)?;
        let encoder = image::codecs::png::PngEncoder::new(file.writer());
        image::ImageEncoder::write_image(
            encoder,
            &t.rgba,
            t.width,
            t.height,
            image::ExtendedColorType::Rgba8,
        )
        .with_context(|| format!("writing {}", path.display()))?;
        file.commit()?;
        println!("{} ({}x{})", path.display(), t.width, t.height);
    }
    Ok(())
}
