// The progressive spectral render on the GPU (render::renderer): one
// thread per pixel of a dispatch's rows, `spp` samples each; every
// number is a function of (seed, pixel, sample), as on the CPU.

struct Params {
    width: u32,
    height: u32,
    tile_x0: u32,
    tile_y0: u32,
    tile_width: u32,
    tile_height: u32,
    y0: u32,
    rows: u32,
    first_sample: u32,
    spp: u32,
    seed: u32,
    dispersion: u32,
    max_bounces: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
    film_mm: vec2<f32>,
    pad3: vec2<f32>,
}

@group(2) @binding(0) var<uniform> params: Params;
// XYZ sums of the tile's pixels (w unused).
@group(2) @binding(1) var<storage, read_write> accum: array<vec4<f32>>;

@compute @workgroup_size(8, 8)
fn render(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= params.tile_width || gid.y >= params.rows) {
        return;
    }
    let x = params.tile_x0 + gid.x;
    let y = params.y0 + gid.y;
    let pixel = y * params.width + x;
    let seed = params.seed;
    // 1 / (wavelengths x pdf(lambda)): the hero estimator's scale.
    let scale = SPECTRUM_SPAN_NM / f32(WAVELENGTHS);
    var sum = vec3<f32>(0.0);
    for (var i = params.first_sample; i < params.first_sample + params.spp; i++) {
        let jitter = sobol_2d(seed, pixel, i, DIM_FILM);
        let uv = vec2<f32>((f32(x) + jitter.x) / f32(params.width), (f32(y) + jitter.y) / f32(params.height));
        // Upright picture: the right column is film -x, the top row -y.
        let film = vec2<f32>(-(uv.x - 0.5) * params.film_mm.x, (uv.y - 0.5) * params.film_mm.y);
        let pupil = sobol_2d(seed, pixel, i, DIM_PUPIL);
        let wu = sobol_1d(seed, pixel, i, DIM_WAVELENGTH);
        var ray: CameraRay;
        if (params.dispersion == 0u) {
            ray = generate_ray(film, pupil, lens.design_wavelength_um);
        }
        let path_seed = hash32(pixel ^ hash32(i ^ hash32(seed)));
        for (var j = 0u; j < WAVELENGTHS; j++) {
            let nm = hero_wavelength(wu, j);
            if (params.dispersion != 0u) {
                ray = generate_ray(film, pupil, nm * 1e-3);
            }
            if (ray.weight > 0.0) {
                var rng = rng_new(hash32(path_seed + j));
                let l = radiance(world_point(ray.origin_m), world_direction(ray.direction), smits_bin(nm), params.max_bounces, &rng);
                sum += cie_xyz(nm) * (l * ray.weight * scale);
            }
        }
    }
    let k = (y - params.tile_y0) * params.tile_width + gid.x;
    accum[k] = accum[k] + vec4<f32>(sum, 0.0);
}
