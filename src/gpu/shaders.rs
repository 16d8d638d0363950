//! WGSL sources: each stage file with the shared modules it uses prepended (WGSL has no
//! includes), and their validation by naga.

/// A shared WGSL module: its path under `shaders/` and its text.
type Source = (&'static str, &'static str);

const TYPES: Source = (
    "shared/types.wgsl",
    include_str!("../../shaders/shared/types.wgsl"),
);
const FEATURES: Source = (
    "shared/features.wgsl",
    include_str!("../../shaders/shared/features.wgsl"),
);
const UNIFORMS: Source = (
    "shared/uniforms.wgsl",
    include_str!("../../shaders/shared/uniforms.wgsl"),
);
const RNG: Source = (
    "shared/rng.wgsl",
    include_str!("../../shaders/shared/rng.wgsl"),
);
const CAMERA: Source = (
    "shared/camera.wgsl",
    include_str!("../../shaders/shared/camera.wgsl"),
);
const INTERSECT: Source = (
    "shared/intersect.wgsl",
    include_str!("../../shaders/shared/intersect.wgsl"),
);
const BVH: Source = (
    "shared/bvh.wgsl",
    include_str!("../../shaders/shared/bvh.wgsl"),
);
const LANES: Source = (
    "shared/lanes.wgsl",
    include_str!("../../shaders/shared/lanes.wgsl"),
);
/// Takes the place of [`LANES`] where the trace stage uses row packets.
const ROWS: Source = (
    "shared/rows.wgsl",
    include_str!("../../shaders/shared/rows.wgsl"),
);
/// The row packets' walks of flat scenes, beside [`ROWS`].
const FLAT: Source = (
    "shared/flat.wgsl",
    include_str!("../../shaders/shared/flat.wgsl"),
);
const TEXTURE: Source = (
    "shared/texture.wgsl",
    include_str!("../../shaders/shared/texture.wgsl"),
);
const SHADE: Source = (
    "shared/shade.wgsl",
    include_str!("../../shaders/shared/shade.wgsl"),
);
/// The ray tree with the row packets (`row_step`, `trace_radiance_row`).
const ROW_TREE: Source = (
    "shared/row_tree.wgsl",
    include_str!("../../shaders/shared/row_tree.wgsl"),
);
/// The wavefront form of the row packets' trace (`main_hits`, `main_shade`).
const WAVEFRONT: Source = (
    "shared/wavefront.wgsl",
    include_str!("../../shaders/shared/wavefront.wgsl"),
);
const SAMPLING: Source = (
    "shared/sampling.wgsl",
    include_str!("../../shaders/shared/sampling.wgsl"),
);
const FILTER: Source = (
    "shared/filter.wgsl",
    include_str!("../../shaders/shared/filter.wgsl"),
);
const TRACE: Source = ("trace.wgsl", include_str!("../../shaders/trace.wgsl"));
const RECONSTRUCT: Source = (
    "reconstruct.wgsl",
    include_str!("../../shaders/reconstruct.wgsl"),
);

/// A compute stage: its name and the modules that make up its source, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stage {
    /// The stage's name (its file under `shaders/` without `.wgsl`).
    pub name: &'static str,
    modules: &'static [Source],
}

/// The trace stage (`shaders/trace.wgsl`).
pub const TRACE_STAGE: Stage = Stage {
    name: "trace",
    modules: &[
        TYPES, FEATURES, UNIFORMS, RNG, CAMERA, INTERSECT, BVH, LANES, TEXTURE, SHADE, ROW_TREE,
        WAVEFRONT, SAMPLING, FILTER, TRACE,
    ],
};

/// The reconstruction stage (`shaders/reconstruct.wgsl`).
pub const RECONSTRUCT_STAGE: Stage = Stage {
    name: "reconstruct",
    modules: &[TYPES, FEATURES, UNIFORMS, FILTER, RECONSTRUCT],
};

/// Every stage.
pub const STAGES: [Stage; 2] = [TRACE_STAGE, RECONSTRUCT_STAGE];

/// WGSL modules read at run time from a directory laid out like `shaders/`, used in
/// place of the copies built into strahl: for work on the shaders without rebuilding
/// (`STRAHL_SHADER_DIR`) and for `strahl bench --against-shaders`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ShaderDir {
    /// The directory.
    pub path: std::path::PathBuf,
    texts: Vec<(&'static str, String)>,
}

impl ShaderDir {
    /// Read every module of every stage from `dir` and validate each stage with naga.
    pub fn load(dir: &std::path::Path) -> crate::Result<Self> {
        let mut texts: Vec<(&'static str, String)> = Vec::new();
        for stage in STAGES {
            for (module, _) in stage.modules(false).chain(stage.modules(true)) {
                if texts.iter().any(|(m, _)| *m == module) {
                    continue;
                }
                let path = dir.join(module);
                let text = std::fs::read_to_string(&path)
                    .map_err(|error| crate::Error::Read { path, error })?;
                texts.push((module, text));
            }
        }
        let out = Self {
            path: dir.to_path_buf(),
            texts,
        };
        let split = super::split::SplitLayout::unsplit();
        // Every pipeline constant the host sets must be an `override` of each stage.
        let constants = crate::frame::Features::all(0, 0).constants();
        for stage in STAGES {
            for packets in [false, true] {
                let module = stage
                    .validate_from(&split, packets, Some(&out))
                    .map_err(|e| crate::Error::Gpu(format!("shaders in {}: {e}", dir.display())))?;
                let declared = |name: &str| {
                    module.overrides.iter().any(|(_, o)| o.name.as_deref() == Some(name))
                };
                if let Some((name, _)) = constants.iter().find(|(name, _)| !declared(name)) {
                    return Err(crate::Error::Gpu(format!(
                        "shaders in {}: {}: the pipeline constant {name} is not declared (an `override` of shared/features.wgsl)",
                        dir.display(),
                        stage.name
                    )));
                }
            }
        }
        Ok(out)
    }

    /// The directory `STRAHL_SHADER_DIR` names, loaded; `None` when it is not set.
    pub fn from_env() -> crate::Result<Option<Self>> {
        std::env::var_os("STRAHL_SHADER_DIR")
            .map(|dir| Self::load(std::path::Path::new(&dir)))
            .transpose()
    }

    /// The text of `module` (a path under `shaders/`).
    fn text(&self, module: &str) -> &str {
        self.texts
            .iter()
            .find(|(m, _)| *m == module)
            .map(|(_, t)| t.as_str())
            .expect("every stage module is read")
    }
}

impl Stage {
    /// The stage's modules in order; with `packets`, shared/rows.wgsl and
    /// shared/flat.wgsl (the row packets) in place of shared/lanes.wgsl.
    pub fn modules(&self, packets: bool) -> impl Iterator<Item = Source> + '_ {
        self.modules.iter().flat_map(move |&m| {
            let rows = packets && m == LANES;
            [if rows { ROWS } else { m }].into_iter().chain(rows.then_some(FLAT))
        })
    }

    /// The complete WGSL source of the stage, with its geometry arrays in one binding
    /// each and each lane walking alone.
    pub fn source(&self) -> String {
        self.source_with(&super::split::SplitLayout::unsplit())
    }

    /// The complete WGSL source of the stage with the geometry arrays cut as `split`
    /// says (only the trace stage reads them).
    pub fn source_with(&self, split: &super::split::SplitLayout) -> String {
        self.source_from(split, false, None)
    }

    /// [`source_with`](Self::source_with), with the row packets when `packets` (the
    /// device needs `Features::SUBGROUP`) and with the modules read from `dir` when given
    /// instead of the built-in ones.
    pub fn source_from(
        &self,
        split: &super::split::SplitLayout,
        packets: bool,
        dir: Option<&ShaderDir>,
    ) -> String {
        let mut out = String::new();
        if self.name == TRACE_STAGE.name {
            out.push_str(&split.wgsl(packets));
        }
        for (path, text) in self.modules(packets) {
            out.push_str("// ---- ");
            out.push_str(path);
            out.push_str(" ----\n");
            out.push_str(dir.map_or(text, |d| d.text(path)));
            out.push('\n');
        }
        out
    }

    /// Parse and validate the stage with naga; the error names the module and line.
    pub fn validate(&self) -> Result<naga::Module, String> {
        self.validate_with(&super::split::SplitLayout::unsplit())
    }

    /// [`validate`](Self::validate) the stage with its geometry arrays cut as `split` says.
    pub fn validate_with(&self, split: &super::split::SplitLayout) -> Result<naga::Module, String> {
        self.validate_from(split, false, None)
    }

    /// This stage's `source` parsed by naga (errors name the stage and the line).
    pub fn parse(&self, source: &str) -> Result<naga::Module, String> {
        naga::front::wgsl::parse_str(source)
            .map_err(|e| format!("{}: {}", self.name, e.emit_to_string(source)))
    }

    /// [`validate_with`](Self::validate_with), with the row packets when `packets`, over
    /// the modules of `dir` when given.
    pub fn validate_from(
        &self,
        split: &super::split::SplitLayout,
        packets: bool,
        dir: Option<&ShaderDir>,
    ) -> Result<naga::Module, String> {
        let source = self.source_from(split, packets, dir);
        let module = self.parse(&source)?;
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&module)
        .map_err(|e| format!("{}: {}", self.name, e.emit_to_string(&source)))?;
        Ok(module)
    }
}
