//! Every WGSL stage parses and validates with naga, and every module is used by a stage.

use strahl::gpu::shaders::STAGES;

#[test]
fn every_stage_validates() {
    let split = strahl::gpu::split::SplitLayout::unsplit();
    for stage in STAGES {
        for packets in [false, true] {
            if let Err(e) = stage.validate_from(&split, packets, None) {
                panic!("packets {packets}: {e}");
            }
        }
    }
    // The row packets reading their words from textures.
    let textured = split.with_textures([1; strahl::gpu::split::ARRAY_COUNT], 1);
    assert!(textured.textures.contains(&true));
    if let Err(e) = strahl::gpu::shaders::TRACE_STAGE.validate_from(&textured, true, None) {
        panic!("geometry textures: {e}");
    }
}

/// Without the row packets the trace stage uses no subgroup operation, so it runs on
/// adapters without `Features::SUBGROUP` (the GL backend); its packet form does use them.
#[test]
fn only_the_packet_form_needs_subgroups() {
    use naga::valid::{Capabilities, ValidationFlags, Validator};
    let split = strahl::gpu::split::SplitLayout::unsplit();
    let caps = Capabilities::all()
        - Capabilities::SUBGROUP
        - Capabilities::SUBGROUP_BARRIER
        - Capabilities::SUBGROUP_VERTEX_STAGE;
    for stage in STAGES {
        for packets in [false, true] {
            let source = stage.source_from(&split, packets, None);
            let module = naga::front::wgsl::parse_str(&source).unwrap();
            let valid = Validator::new(ValidationFlags::all(), caps).validate(&module);
            let uses_subgroups = packets && stage.name == "trace";
            assert_eq!(
                valid.is_err(),
                uses_subgroups,
                "{} with packets {packets}: {valid:?}",
                stage.name
            );
        }
    }
}

/// The host dispatches one workgroup per `WORKGROUP` x `WORKGROUP` pixels: every entry
/// point has that many invocations, as an 8x8 block or (the row packets' entry points,
/// which WGSL gives a lane index only in one dimension) a line that lays them out so.
#[test]
fn every_entry_point_covers_the_workgroup_the_host_dispatches() {
    use strahl::gpu::pipeline::WORKGROUP;
    let split = strahl::gpu::split::SplitLayout::unsplit();
    for stage in STAGES {
        for packets in [false, true] {
            let module = stage.validate_from(&split, packets, None).unwrap();
            for e in &module.entry_points {
                let size = e.workgroup_size;
                assert!(
                    size == [WORKGROUP, WORKGROUP, 1] || size == [WORKGROUP * WORKGROUP, 1, 1],
                    "{} `{}` (packets {packets}): workgroup size {size:?}",
                    stage.name,
                    e.name
                );
            }
        }
    }
}

#[test]
fn every_stage_has_a_main_entry_point() {
    for stage in STAGES {
        let module = stage.validate().unwrap();
        assert!(
            module.entry_points.iter().any(|e| e.name == "main"),
            "{} has no `main`",
            stage.name
        );
    }
}

#[test]
fn every_shader_file_is_part_of_a_stage() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut files = Vec::new();
    for dir in [root.clone(), root.join("shared")] {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "wgsl") {
                files.push(std::fs::read_to_string(&path).unwrap());
            }
        }
    }
    let split = strahl::gpu::split::SplitLayout::unsplit();
    let sources: Vec<String> = STAGES
        .iter()
        .flat_map(|s| [false, true].map(|packets| s.source_from(&split, packets, None)))
        .collect();
    for text in files {
        assert!(
            sources.iter().any(|s| s.contains(&text)),
            "a shader file is in no stage:\n{}",
            &text[..text.len().min(200)]
        );
    }
}

/// The shader directory a test works in, made afresh.
fn scratch_dir(name: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target")
        .join("test-output")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("shared")).unwrap();
    dir
}

/// Copy `shaders/` into `dir`.
fn copy_shaders(dir: &std::path::Path) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    for sub in ["", "shared"] {
        for entry in std::fs::read_dir(root.join(sub)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "wgsl") {
                std::fs::copy(&path, dir.join(sub).join(path.file_name().unwrap())).unwrap();
            }
        }
    }
}

#[test]
fn a_shader_dir_of_the_shaders_gives_the_built_in_sources() {
    use strahl::gpu::shaders::ShaderDir;
    use strahl::gpu::split::SplitLayout;
    let dir =
        ShaderDir::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders")).unwrap();
    let split = SplitLayout::unsplit();
    for stage in STAGES {
        for packets in [false, true] {
            assert_eq!(
                stage.source_from(&split, packets, Some(&dir)),
                stage.source_from(&split, packets, None),
                "{} with packets {packets}",
                stage.name
            );
        }
    }
}

#[test]
fn a_shader_dir_with_a_changed_module_uses_it() {
    use strahl::gpu::shaders::ShaderDir;
    use strahl::gpu::split::SplitLayout;
    let dir = scratch_dir("shader-dir-changed");
    copy_shaders(&dir);
    let path = dir.join("shared/rng.wgsl");
    let text = std::fs::read_to_string(&path).unwrap() + "\n// changed by the test\n";
    std::fs::write(&path, text).unwrap();
    let loaded = ShaderDir::load(&dir).unwrap();
    let split = SplitLayout::unsplit();
    for stage in STAGES {
        let source = stage.source_from(&split, false, Some(&loaded));
        assert_eq!(
            source.contains("// changed by the test"),
            stage.name == "trace",
            "{}",
            stage.name
        );
    }
}

/// The error of loading a copy of `shaders/` after `spoil` changed it.
fn load_error(name: &str, spoil: impl Fn(&std::path::Path)) -> String {
    let dir = scratch_dir(name);
    copy_shaders(&dir);
    spoil(&dir);
    match strahl::gpu::shaders::ShaderDir::load(&dir) {
        Ok(_) => panic!("{name}: the spoilt shaders loaded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_shader_dir_without_a_pipeline_constant_is_refused_by_name() {
    // Shaders copied before a constant was added, as they were (wgpu would panic at the
    // pipeline).
    let e = load_error("shader-dir-constant", |dir| {
        let path = dir.join("shared/features.wgsl");
        let text = std::fs::read_to_string(&path).unwrap();
        let kept: Vec<&str> = text
            .lines()
            .filter(|l| !l.starts_with("override NORMAL_MAPS"))
            .collect();
        assert!(kept.len() < text.lines().count());
        std::fs::write(&path, kept.join("\n")).unwrap();
        let shade = dir.join("shared/shade.wgsl");
        let text = std::fs::read_to_string(&shade).unwrap();
        assert!(text.contains("NORMAL_MAPS &&"));
        std::fs::write(&shade, text.replace("NORMAL_MAPS &&", "BUMP &&")).unwrap();
    });
    assert!(
        e.contains("NORMAL_MAPS") && e.contains("not declared"),
        "{e}"
    );
}

#[test]
fn a_shader_dir_missing_a_module_is_refused_by_name() {
    let e = load_error("shader-dir-missing", |dir| {
        std::fs::remove_file(dir.join("shared/bvh.wgsl")).unwrap()
    });
    assert!(e.contains("bvh.wgsl") && e.contains("cannot read"), "{e}");
}

#[test]
fn a_shader_dir_that_does_not_validate_is_refused() {
    let e = load_error("shader-dir-broken", |dir| {
        let path = dir.join("shared/bvh.wgsl");
        let text = std::fs::read_to_string(&path).unwrap() + "\nfn broken( {\n";
        std::fs::write(&path, text).unwrap();
    });
    assert!(
        e.contains("shader-dir-broken") && e.contains("trace"),
        "{e}"
    );
}

/// lavapipe compiles a shader again whenever its pipeline is bound anew if an `if` or a
/// loop bound depends on a uniform-buffer word read at a constant offset (it "inlines"
/// those words; shared/uniforms.wgsl): every frame paid a whole compile. So every
/// uniform buffer is read at a run-time index, except the one word that supplies it
/// (`tile_uniform[0].zero` in `load_uniforms`).
#[test]
fn uniform_buffers_are_read_at_run_time_offsets() {
    use naga::{AddressSpace, Expression};
    let split = strahl::gpu::split::SplitLayout::unsplit();
    for stage in STAGES {
        for packets in [false, true] {
            let module = stage.validate_from(&split, packets, None).unwrap();
            let uniform = |g: naga::Handle<naga::GlobalVariable>| {
                let var = &module.global_variables[g];
                (var.space == AddressSpace::Uniform).then(|| var.name.clone().unwrap_or_default())
            };
            let functions = module
                .functions
                .iter()
                .map(|(_, f)| f)
                .chain(module.entry_points.iter().map(|e| &e.function));
            let mut supplied = 0;
            for f in functions {
                let fname = f.name.clone().unwrap_or_default();
                for (h, e) in f.expressions.iter() {
                    let Expression::GlobalVariable(g) = *e else {
                        continue;
                    };
                    let Some(name) = uniform(g) else { continue };
                    for (_, user) in f.expressions.iter() {
                        match *user {
                            Expression::Access { base, .. } if base == h => {}
                            Expression::AccessIndex { base, index: 0 }
                                if base == h
                                    && name == "tile_uniform"
                                    && fname == "load_uniforms" =>
                            {
                                supplied += 1;
                            }
                            Expression::AccessIndex { base, .. }
                            | Expression::Load { pointer: base }
                                if base == h =>
                            {
                                panic!(
                                    "{} (packets {packets}): `{fname}` reads `{name}` at a constant offset: {user:?}",
                                    stage.name
                                )
                            }
                            _ => {}
                        }
                    }
                }
            }
            assert_eq!(supplied, 1, "{}: the index comes from one word", stage.name);
        }
    }
}

/// The length of the trace stage's task stack (`tasks`) in `module`.
fn task_stack_len(module: &naga::Module) -> u32 {
    let (_, tasks) = module
        .global_variables
        .iter()
        .find(|(_, g)| g.name.as_deref() == Some("tasks"))
        .expect("a private array `tasks`");
    match module.types[tasks.ty].inner {
        naga::TypeInner::Array {
            size: naga::ArraySize::Constant(n),
            ..
        } => n.get(),
        ref other => panic!("`tasks` is {other:?}"),
    }
}

/// The trace stage declares its task stack as long as the deepest ray tree needs
/// (`TASK_STACK_MAX`); the host sizes it to a scene's ray tree in the parsed module, which
/// still validates in both forms of the walk.
#[test]
fn the_task_stack_is_sized_in_the_parsed_module() {
    use strahl::gpu::{shaders::TRACE_STAGE, trace::size_task_stack};
    let split = strahl::gpu::split::SplitLayout::unsplit();
    for packets in [false, true] {
        let source = TRACE_STAGE.source_from(&split, packets, None);
        let mut module = naga::front::wgsl::parse_str(&source).unwrap();
        assert_eq!(task_stack_len(&module), strahl::frame::TASK_STACK_MAX);
        size_task_stack(&mut module, 6).unwrap();
        assert_eq!(task_stack_len(&module), 6);
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("packets {packets}: {e}"));
        assert!(size_task_stack(&mut module, 0).is_err());
    }
    let mut empty = naga::Module::default();
    assert!(
        size_task_stack(&mut empty, 3)
            .unwrap_err()
            .contains("tasks")
    );
}

/// A scene's task stack holds one more ray than its `max_depth` when it has a ray tree
/// (a mirror), one ray without (no material reflects, or `max_depth = 0`).
#[test]
fn the_task_stack_holds_the_ray_tree() {
    let stack = |depth: u32, reflect: f32| {
        let text = format!(
            "[image]\nwidth = 8\nheight = 8\nmax_depth = {depth}\n[camera]\nposition = [0.0, 0.0, 3.0]\nlook_at = [0.0, 0.0, 0.0]\n[materials.m]\ndiffuse = [0.5, 0.5, 0.5]\nreflect = {reflect}\n[[objects]]\ntype = \"sphere\"\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\nmaterial = \"m\"\n"
        );
        let scene = strahl::scene::Scene::from_toml(&text, std::path::Path::new("stack.toml"))
            .unwrap_or_else(|e| panic!("{e}"));
        let buffers = strahl::buffers::SceneBuffers::build(&scene, &Default::default()).unwrap();
        let frame = strahl::frame::frame(&scene, &buffers, 8, 8, depth, &scene.sampling);
        frame.features.task_stack
    };
    assert_eq!(stack(5, 0.5), 6);
    assert_eq!(stack(16, 0.5), 17);
    assert_eq!(stack(0, 0.5), 1);
    assert_eq!(stack(5, 0.0), 1);
}

/// The trace stage specialised to a scene's constants keeps only the walk that scene
/// takes: one mesh in world space keeps the packed walk and drops the flat and top-level
/// walks; a flat scene keeps its flat walk. Every entry point specialises to a module
/// that validates.
#[test]
fn specialising_drops_the_walks_a_scene_does_not_take() {
    use strahl::gpu::shaders::TRACE_STAGE;
    use strahl::gpu::specialise::specialise;
    let split = strahl::gpu::split::SplitLayout::unsplit();
    let module = TRACE_STAGE
        .parse(&TRACE_STAGE.source_from(&split, true, None))
        .unwrap();
    let has = |m: &naga::Module, name: &str| {
        m.functions
            .iter()
            .any(|(_, f)| f.name.as_deref() == Some(name))
    };
    for name in ["traverse_packet1", "traverse_flat1", "traverse_live"] {
        assert!(has(&module, name), "the source has no {name}");
    }
    let one_mesh = [
        ("TWO_LEVEL", 0.0),
        ("PACKED_NODES", 1.0),
        ("FLAT", 0.0),
        ("ANALYTIC", 0.0),
    ];
    let m = specialise(&module, "main_rows", &one_mesh).unwrap();
    assert!(has(&m, "traverse_packet1"));
    assert!(!has(&m, "traverse_flat1") && !has(&m, "traverse_live"));
    assert!(
        m.functions.len() * 3 < module.functions.len() * 2,
        "{} of {}",
        m.functions.len(),
        module.functions.len()
    );
    let flat = [("TWO_LEVEL", 1.0), ("PACKED_NODES", 1.0), ("FLAT", 1.0)];
    let m = specialise(&module, "main_rows", &flat).unwrap();
    assert!(has(&m, "traverse_flat1") && !has(&m, "traverse_live"));
    for ep in &module.entry_points {
        let m = specialise(&module, &ep.name, &[]).unwrap();
        assert_eq!(m.entry_points.len(), 1);
        assert!(m.overrides.is_empty());
    }
}
