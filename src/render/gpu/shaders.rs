//! The WGSL programs, composed from the modules in `shaders/` (WGSL has no
//! includes): each program is the modules it needs, in order, after a
//! generated prelude holding sobol_burley's direction vectors so the GPU's
//! Sobol points are the CPU's, bit for bit.

use std::fmt::Write;

const SAMPLING: &str = include_str!("shaders/sampling.wgsl");
const LENS: &str = include_str!("shaders/lens.wgsl");
const SPECTRUM: &str = include_str!("shaders/spectrum.wgsl");
const SCENE: &str = include_str!("shaders/scene.wgsl");
const INTEGRATOR: &str = include_str!("shaders/integrator.wgsl");
const RENDER: &str = include_str!("shaders/render.wgsl");
const CAMERA_RAYS: &str = include_str!("shaders/camera_rays.wgsl");
const DISPLAY: &str = include_str!("shaders/display.wgsl");

/// One composed program: its label and WGSL text.
#[derive(Clone, Debug)]
pub struct Program {
    /// For wgpu's labels and error messages.
    pub label: &'static str,
    /// The whole WGSL source.
    pub source: String,
}

/// The Sobol direction vectors of dimensions 0 and 1 (bit-reversed, as
/// sobol_burley keeps them), taken from the crate itself: vector k is the
/// bit-reversed Sobol value of the bit-reversed index with only bit k set.
fn prelude() -> String {
    let mut text = String::from("const SOBOL_REV_VECTORS = array<vec2<u32>, 16>(\n");
    for k in 0..16 {
        let index_rev = 0x8000_0000u32 >> k;
        let v = |dim| sobol_burley::parts::sobol_rev(index_rev, dim);
        let _ = writeln!(text, "    vec2<u32>({:#010x}u, {:#010x}u),", v(0), v(1));
    }
    text.push_str(");\n\n");
    smits(&mut text);
    text
}

/// `smits_bin(nm)`: the CPU's Smits table as one constant per bin (ten
/// bins of 34 nm from 380 nm, clamped), so the GPU uplifts colours with
/// the same numbers and no per-thread table.
fn smits(text: &mut String) {
    use crate::render::spectrum::SMITS;
    text.push_str("fn smits_bin(nm: f32) -> SmitsBin {\n");
    text.push_str("    let b = u32(min(max(floor((nm - 380.0) / 34.0), 0.0), 9.0));\n    switch b {\n");
    for bin in 0..10 {
        let values: Vec<String> = SMITS.iter().map(|basis| format!("{:?}", basis[bin] as f32)).collect();
        let case = if bin == 9 {
            "default".to_owned()
        } else {
            format!("case {bin}u")
        };
        let _ = writeln!(
            text,
            "        {case}: {{ return SmitsBin(array<f32, 7>({})); }}",
            values.join(", ")
        );
    }
    text.push_str("    }\n}\n");
}

fn compose(label: &'static str, modules: &[&str]) -> Program {
    let mut source = prelude();
    for m in modules {
        source.push('\n');
        source.push_str(m);
    }
    Program { label, source }
}

/// The render kernel (`render`): camera, scene, path tracer, film.
#[must_use]
pub fn render() -> Program {
    compose(
        "lensbench render",
        &[SAMPLING, LENS, SPECTRUM, SCENE, INTEGRATOR, RENDER],
    )
}

/// Camera rays alone (`camera_rays`, `camera_ray_throughput`).
#[must_use]
pub fn camera_rays() -> Program {
    compose("lensbench camera rays", &[SAMPLING, LENS, SPECTRUM, CAMERA_RAYS])
}

/// The display passes (`reduce`, `finalize`, `tonemap`).
#[must_use]
pub fn display() -> Program {
    compose("lensbench display", &[SPECTRUM, DISPLAY])
}

/// Every program, for validation.
#[must_use]
pub fn all() -> Vec<Program> {
    vec![render(), camera_rays(), display()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::gpu::layout;

    fn parse(p: &Program) -> naga::Module {
        naga::front::wgsl::parse_str(&p.source)
            .unwrap_or_else(|e| panic!("{}: {}", p.label, e.emit_to_string(&p.source)))
    }

    #[test]
    fn every_program_parses_and_validates() {
        for p in all() {
            let module = parse(&p);
            naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty())
                .validate(&module)
                .unwrap_or_else(|e| panic!("{}: {}", p.label, e.emit_to_string(&p.source)));
        }
    }

    /// The size WGSL gives struct `name` in `module`.
    fn wgsl_size(module: &naga::Module, name: &str) -> u32 {
        module
            .types
            .iter()
            .find_map(|(_, ty)| match &ty.inner {
                naga::TypeInner::Struct { span, .. } if ty.name.as_deref() == Some(name) => Some(*span),
                _ => None,
            })
            .unwrap_or_else(|| panic!("no struct {name}"))
    }

    #[test]
    fn rust_structs_have_the_wgsl_sizes() {
        let render = parse(&render());
        let rays = parse(&camera_rays());
        let display = parse(&display());
        let cases: [(&naga::Module, &str, usize); 11] = [
            (&render, "LensHeader", size_of::<layout::LensHeader>()),
            (&render, "Surface", size_of::<layout::GpuSurface>()),
            (&render, "Region", size_of::<layout::GpuRegion>()),
            (&render, "SceneHeader", size_of::<layout::SceneHeader>()),
            (&render, "Object", size_of::<layout::GpuObject>()),
            (&render, "Texture", size_of::<layout::GpuTexture>()),
            (&render, "Params", size_of::<layout::RenderParams>()),
            (&display, "DisplayParams", size_of::<layout::DisplayParams>()),
            (&rays, "RayJob", size_of::<layout::RayJob>()),
            (&rays, "RaySample", size_of::<layout::RaySample>()),
            (&rays, "RayResult", size_of::<layout::RayResult>()),
        ];
        for (module, name, rust) in cases {
            assert_eq!(wgsl_size(module, name) as usize, rust, "{name}");
        }
    }

    #[test]
    fn the_prelude_holds_sixteen_direction_vectors() {
        // Whether they are the right ones is the GPU Sobol test's job.
        assert_eq!(prelude().matches("vec2<u32>(").count(), 16);
    }
}
