//! Compute pipelines with explicit bind group layouts, shared by every stage.

/// Workgroup size of every stage in x and y (`@workgroup_size(8, 8)`, or 64 in one
/// dimension where an entry point lays them out as 8x8 itself: the row packets').
pub const WORKGROUP: u32 = 8;

/// How a binding is used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A uniform buffer.
    Uniform,
    /// A read-only storage buffer.
    Read,
    /// A read-write storage buffer.
    ReadWrite,
    /// A read-only 2D storage texture of this format, read with `textureLoad`.
    ReadTexture(wgpu::TextureFormat),
}

/// A binding of bind group 0 as a stage's WGSL declares it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Binding {
    /// The variable's name.
    pub name: String,
    /// `@binding(n)`.
    pub number: u32,
    /// How the stage uses it.
    pub kind: Kind,
}

/// The bindings of group 0 that a parsed stage declares, by binding number: the one
/// source of the bind group layouts, so no binding number is written twice.
pub fn bindings_of(module: &naga::Module) -> Vec<Binding> {
    let mut out: Vec<Binding> = module
        .global_variables
        .iter()
        .filter_map(|(_, var)| {
            let binding = var.binding.as_ref().filter(|b| b.group == 0)?;
            let kind = match var.space {
                naga::AddressSpace::Uniform => Kind::Uniform,
                naga::AddressSpace::Storage { access }
                    if access.contains(naga::StorageAccess::STORE) =>
                {
                    Kind::ReadWrite
                }
                naga::AddressSpace::Storage { .. } => Kind::Read,
                naga::AddressSpace::Handle => match module.types[var.ty].inner {
                    naga::TypeInner::Image {
                        class: naga::ImageClass::Storage { format, access },
                        ..
                    } if !access.contains(naga::StorageAccess::STORE) => Kind::ReadTexture(match format {
                        naga::StorageFormat::R32Uint => wgpu::TextureFormat::R32Uint,
                        naga::StorageFormat::Rgba32Uint => wgpu::TextureFormat::Rgba32Uint,
                        _ => return None,
                    }),
                    _ => return None,
                },
                _ => return None,
            };
            Some(Binding {
                name: var.name.clone().unwrap_or_default(),
                number: binding.binding,
                kind,
            })
        })
        .collect();
    out.sort_by_key(|b| b.number);
    out
}

/// Layout entries for compute bindings.
pub fn layout_entries(bindings: &[Binding]) -> Vec<wgpu::BindGroupLayoutEntry> {
    bindings
        .iter()
        .map(|&Binding { number, kind, .. }| wgpu::BindGroupLayoutEntry {
            binding: number,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: match kind {
                Kind::ReadTexture(format) => wgpu::BindingType::StorageTexture {
                    access: wgpu::StorageTextureAccess::ReadOnly,
                    format,
                    view_dimension: wgpu::TextureViewDimension::D2,
                },
                _ => wgpu::BindingType::Buffer {
                    ty: match kind {
                        Kind::Uniform => wgpu::BufferBindingType::Uniform,
                        Kind::Read => wgpu::BufferBindingType::Storage { read_only: true },
                        _ => wgpu::BufferBindingType::Storage { read_only: false },
                    },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
            },
            count: None,
        })
        .collect()
}

/// Whether stages are specialised before the driver sees them
/// ([`super::specialise`]); `STRAHL_SPECIALISE=0` hands wgpu the constants instead (for
/// measuring the two against each other).
fn specialising() -> bool {
    std::env::var("STRAHL_SPECIALISE").map_or(true, |v| v.trim() != "0")
}

/// A compute pipeline with its bind group layout.
pub struct StagePipeline {
    /// Layout of bind group 0.
    pub layout: wgpu::BindGroupLayout,
    /// The pipeline.
    pub pipeline: wgpu::ComputePipeline,
    /// Its bindings, as the stage declares them.
    pub bindings: Vec<Binding>,
}

impl StagePipeline {
    /// Compile a stage's source at its entry point `entry` with pipeline-overridable
    /// constants, through `cache` where there is one. naga parses the source once: its
    /// module gives the bind group layout ([`bindings_of`]) and goes to wgpu as it is.
    pub fn new(
        device: (&wgpu::Device, Option<&wgpu::PipelineCache>),
        stage: super::shaders::Stage,
        source: String,
        entry: &str,
        constants: &[(&str, f64)],
    ) -> Result<Self, String> {
        Self::from_module(device, stage, stage.parse(&source)?, entry, constants)
    }

    /// [`Self::new`] from the module naga parsed the stage's source into.
    pub fn from_module(
        (device, cache): (&wgpu::Device, Option<&wgpu::PipelineCache>),
        stage: super::shaders::Stage,
        parsed: naga::Module,
        entry: &str,
        constants: &[(&str, f64)],
    ) -> Result<Self, String> {
        // The layout declares every binding of the source, used by `entry` or not, so
        // that one set of buffers binds to every entry point and feature set.
        let bindings = bindings_of(&parsed);
        let (parsed, constants) = if specialising() {
            let m = super::specialise::specialise(&parsed, entry, constants).map_err(|e| format!("{}: {e}", stage.name))?;
            (m, &[][..])
        } else {
            (parsed, constants)
        };
        // Errors (a constant the stage does not declare, say) come back as values:
        // outside an error scope wgpu panics on them.
        let errors = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(stage.name),
            source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(parsed)),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(stage.name),
            entries: &layout_entries(&bindings),
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(stage.name),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(stage.name),
            layout: Some(&pipeline_layout),
            module: &module,
            entry_point: Some(entry),
            compilation_options: wgpu::PipelineCompilationOptions {
                constants,
                ..Default::default()
            },
            cache,
        });
        if let Some(e) = pollster::block_on(errors.pop()) {
            return Err(format!("{}: {e}", stage.name));
        }
        Ok(Self {
            layout,
            pipeline,
            bindings,
        })
    }

    /// The binding number of the stage's variable `name` (0 where it has none, which the
    /// bind group then rejects).
    pub fn binding_number(&self, name: &str) -> u32 {
        self.bindings
            .iter()
            .find(|b| b.name == name)
            .map_or(0, |b| b.number)
    }

    /// A bind group of whole buffers: `named` by their variables' names in the stage,
    /// `numbered` by binding number (the generated geometry arrays of `split.rs`).
    /// Every binding the stage declares must get exactly one buffer.
    pub fn bind_group(
        &self,
        device: &wgpu::Device,
        named: &[(&str, &wgpu::Buffer)],
        numbered: &[(u32, &wgpu::Buffer)],
    ) -> Result<wgpu::BindGroup, String> {
        self.bind_group_with_textures(device, named, numbered, &[])
    }

    /// [`Self::bind_group`] with textures too, by binding number.
    pub fn bind_group_with_textures(
        &self,
        device: &wgpu::Device,
        named: &[(&str, &wgpu::Buffer)],
        numbered: &[(u32, &wgpu::Buffer)],
        textures: &[(u32, &wgpu::TextureView)],
    ) -> Result<wgpu::BindGroup, String> {
        let mut entries: Vec<wgpu::BindGroupEntry> = Vec::new();
        for &(name, buffer) in named {
            let binding = self
                .bindings
                .iter()
                .find(|b| b.name == name)
                .ok_or_else(|| format!("the stage declares no binding `{name}`"))?;
            entries.push(wgpu::BindGroupEntry {
                binding: binding.number,
                resource: buffer.as_entire_binding(),
            });
        }
        entries.extend(numbered.iter().map(|&(binding, b)| wgpu::BindGroupEntry {
            binding,
            resource: b.as_entire_binding(),
        }));
        entries.extend(textures.iter().map(|&(binding, view)| wgpu::BindGroupEntry {
            binding,
            resource: wgpu::BindingResource::TextureView(view),
        }));
        entries.sort_by_key(|e| e.binding);
        let given: Vec<u32> = entries.iter().map(|e| e.binding).collect();
        let declared: Vec<u32> = self.bindings.iter().map(|b| b.number).collect();
        if given != declared {
            return Err(format!(
                "bindings given {given:?}, the stage declares {declared:?}"
            ));
        }
        Ok(device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &self.layout,
            entries: &entries,
        }))
    }

    /// Record a dispatch covering `size` invocations in workgroups of 8x8.
    pub fn dispatch(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        bind_group: &wgpu::BindGroup,
        size: [u32; 2],
    ) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: None,
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.dispatch_workgroups(size[0].div_ceil(WORKGROUP), size[1].div_ceil(WORKGROUP), 1);
    }

    /// Record a dispatch of as many workgroups as `args` holds (x, y, z as `u32`s).
    pub fn dispatch_indirect(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        bind_group: &wgpu::BindGroup,
        args: &wgpu::Buffer,
    ) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: None,
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.dispatch_workgroups_indirect(args, 0);
    }
}
