// The film to the screen on the GPU (render::film): auto exposure from the
// log-average luminance (a reduction), then exposure, the soft-shoulder
// tone curve and sRGB encoding into packed 8-bit RGBA rows.

struct DisplayParams {
    width: u32,
    height: u32,
    row_stride: u32,
    partial_count: u32,
    inv_spp: f32,
    manual_scale: f32,
    auto_exposure: u32,
    pad: u32,
    white: vec4<f32>,
}

@group(0) @binding(0) var<uniform> display: DisplayParams;
@group(0) @binding(1) var<storage, read> film_sums: array<vec4<f32>>;
// Per workgroup: (sum of ln Y, count of lit pixels).
@group(0) @binding(2) var<storage, read_write> partials: array<vec2<f32>>;
// [0]: the exposure scale.
@group(0) @binding(3) var<storage, read_write> exposure: array<f32>;
@group(0) @binding(4) var<storage, read_write> rgba: array<u32>;

const GROUP: u32 = 256u;
var<workgroup> scratch: array<vec2<f32>, 256>;

// Linear Rec.709 of the pixel's mean XYZ, white-balanced.
fn pixel_rgb(i: u32) -> vec3<f32> {
    let xyz = film_sums[i].xyz * display.inv_spp;
    let rgb = vec3<f32>(
        3.2404542 * xyz.x - 1.5371385 * xyz.y - 0.4985314 * xyz.z,
        -0.9692660 * xyz.x + 1.8760108 * xyz.y + 0.0415560 * xyz.z,
        0.0556434 * xyz.x - 0.2040259 * xyz.y + 1.0572252 * xyz.z,
    );
    return rgb / display.white.xyz;
}

fn luminance(rgb: vec3<f32>) -> f32 {
    return 0.2126 * rgb.x + 0.7152 * rgb.y + 0.0722 * rgb.z;
}

fn finite_positive(x: f32) -> bool {
    return x > 0.0 && (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

fn reduce_scratch(lid: u32) {
    for (var stride = GROUP / 2u; stride > 0u; stride /= 2u) {
        workgroupBarrier();
        if (lid < stride) {
            scratch[lid] += scratch[lid + stride];
        }
    }
    workgroupBarrier();
}

@compute @workgroup_size(256)
fn reduce(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    var v = vec2<f32>(0.0);
    if (gid.x < display.width * display.height) {
        let y = luminance(pixel_rgb(gid.x));
        if (finite_positive(y)) {
            v = vec2<f32>(log(y), 1.0);
        }
    }
    scratch[lid.x] = v;
    reduce_scratch(lid.x);
    if (lid.x == 0u) {
        partials[wid.x] = scratch[0];
    }
}

@compute @workgroup_size(256)
fn finalize(@builtin(local_invocation_id) lid: vec3<u32>) {
    var v = vec2<f32>(0.0);
    for (var i = lid.x; i < display.partial_count; i += GROUP) {
        v += partials[i];
    }
    scratch[lid.x] = v;
    reduce_scratch(lid.x);
    if (lid.x == 0u) {
        let total = scratch[0];
        var scale = display.manual_scale;
        if (display.auto_exposure != 0u) {
            scale = 1.0;
            if (total.y > 0.0) {
                scale = 0.18 / exp(total.x / total.y);
            }
        }
        exposure[0] = scale;
    }
}

fn tone_map(v_in: f32) -> f32 {
    let v = max(v_in, 0.0);
    return v * (1.0 + v / 16.0) / (1.0 + v);
}

fn srgb_encode(v_in: f32) -> f32 {
    let v = clamp(v_in, 0.0, 1.0);
    if (v <= 0.0031308) {
        return 12.92 * v;
    }
    return 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}

fn to_byte(v: f32) -> u32 {
    return u32(round(srgb_encode(tone_map(v)) * 255.0));
}

@compute @workgroup_size(16, 16)
fn tonemap(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= display.width || gid.y >= display.height) {
        return;
    }
    let rgb = pixel_rgb(gid.y * display.width + gid.x) * exposure[0];
    rgba[gid.y * display.row_stride + gid.x] = to_byte(rgb.x) | (to_byte(rgb.y) << 8u) | (to_byte(rgb.z) << 16u) | (255u << 24u);
}
