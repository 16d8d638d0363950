// Pipeline-overridable switches: the host turns off what a scene does not use, so that
// the driver compiles (and runs) only the code the scene needs. Every switch only skips
// work whose result would not change the image. Twin: `Features` in src/frame.rs.

// Several objects, transforms or analytic primitives: walk the top-level BVH. Off: the
// scene is one mesh in world space, traversed directly.
override TWO_LEVEL: bool = true;
// Without TWO_LEVEL: traverse the mesh's packed BVH (half-precision child boxes).
override PACKED_NODES: bool = false;
// With TWO_LEVEL and the row packets only: few objects (`flat_objects`), so a ray tests
// the list of analytic objects and walks each mesh's packed BVH (PACKED_NODES, where
// there is a mesh) instead of the top-level BVH (shared/flat.wgsl, `traverse_flat1`).
override FLAT: bool = false;
// With FLAT: some mesh is an instance (in its own space); off: the one mesh is the world
// mesh, walked in world space.
override FLAT_INSTANCES: bool = false;
// With FLAT_INSTANCES: more meshes than FLAT_GROUPED_MESHES (32), so the flat walks test
// the boxes of groups of FLAT_GROUP meshes first (shared/flat.wgsl, `entered_groups`),
// and the meshes take more than one word of 32.
override FLAT_GROUPED: bool = false;
// With FLAT: more analytic objects than FLAT_GROUPED_MESHES (32), so the flat walks test
// the boxes of groups of FLAT_GROUP of them first (shared/flat.wgsl, `entered_analytic`),
// and they take more than one word of 32.
override FLAT_ANALYTIC_GROUPED: bool = false;
// Spheres, cylinders, quads or planes exist.
override ANALYTIC: bool = true;
// With ANALYTIC: which analytic kinds occur. The intersection and surface code of an
// absent kind is compiled out: lavapipe on Mesa 22.3 runs every case of a `switch` for
// every analytic object and surface (docs/performance.md).
override SPHERES: bool = true;
override CYLINDERS: bool = true;
override QUAD_SHAPES: bool = true;
override PLANES: bool = true;
// Some object is a mesh. Off (only analytic objects): the triangle surface code is
// compiled out, which Mesa 22.3 would run on the stand-in hit of every row with a miss.
override MESHES: bool = true;
// Some triangle has vertex normals or UVs.
override VERTEX_ATTRIBUTES: bool = true;
// Some material has a colour texture.
override TEXTURES: bool = true;
// Some material has a bump map or a normal map.
override BUMP: bool = true;
// With BUMP: some material has a normal map (else only bump maps).
override NORMAL_MAPS: bool = true;
// Some material has a specular colour.
override SPECULAR: bool = true;
// Secondary rays: max_depth > 0 and some material reflects or refracts.
override RAY_TREE: bool = true;
// Some material is transparent, so shadow rays look at every crossing.
override TRANSPARENT_SHADOWS: bool = true;
// The lights fit the trace stage's uniform light table (`light_at`).
override LIGHT_TABLE: bool = false;
// The filter reaches no neighbouring pixel (radius at most 0.5): the trace stage adds its
// samples to the film itself and the reconstruction stage does not run.
override FILM_IN_TRACE: bool = false;
// Depth, normal and albedo AOVs are written.
override AOVS: bool = false;
// The sampler (`SAMPLER_*`) and the reconstruction filter (`FILTER_*`).
override SAMPLER: u32 = 0u;
override FILTER: u32 = 0u;
