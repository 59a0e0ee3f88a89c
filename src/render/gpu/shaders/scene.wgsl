// The scene on the GPU (render::scene, render::texture): spheres, planes
// and rectangles with diffuse, emissive and mirror materials; constant,
// checker, chart and image textures; the environment. Scene space: m,
// first lens vertex at the origin, +z forward, +y up (left-handed).

struct SceneHeader {
    object_count: u32,
    light_count: u32,
    // 0 constant, 1 gradient, 2 image.
    env_kind: u32,
    env_texture: u32,
    // Constant colour or horizon (rgb); w: the image's strength.
    env_a: vec4<f32>,
    // Zenith (rgb).
    env_b: vec4<f32>,
    // The camera pose (render::pose): rotation columns and position.
    pose_right: vec4<f32>,
    pose_up: vec4<f32>,
    pose_forward: vec4<f32>,
    pose_position: vec4<f32>,
}

// A camera-space direction in the world (Scene::world_ray).
fn world_direction(d: vec3<f32>) -> vec3<f32> {
    return scene.pose_right.xyz * d.x + scene.pose_up.xyz * d.y + scene.pose_forward.xyz * d.z;
}

// A camera-space point in the world.
fn world_point(p: vec3<f32>) -> vec3<f32> {
    return world_direction(p) + scene.pose_position.xyz;
}

const SHAPE_SPHERE: u32 = 0u;
const SHAPE_PLANE: u32 = 1u;
const SHAPE_RECT: u32 = 2u;
const MATERIAL_DIFFUSE: u32 = 0u;
const MATERIAL_EMISSIVE: u32 = 1u;
const MATERIAL_MIRROR: u32 = 2u;

// One object. Sphere: a = (centre, radius). Plane: a = point, b = normal.
// Rect: a = centre, b = (u, |u|^2), c = (v, |v|^2), e.xyz = front normal
// (v x u, unit). d = (mirror tint, emissive strength). e.w: area, m^2
// (light sampling aims only at finite emitters, `light` = 1).
struct Object {
    shape: u32,
    material: u32,
    texture: u32,
    light: u32,
    a: vec4<f32>,
    b: vec4<f32>,
    c: vec4<f32>,
    d: vec4<f32>,
    e: vec4<f32>,
}

// kind: 0 constant (a), 1 checker (a, b, b.w squares), 2 chart, 3 image
// (texels from `offset`, width x height, row 0 at the top).
struct Texture {
    kind: u32,
    offset: u32,
    width: u32,
    height: u32,
    a: vec4<f32>,
    b: vec4<f32>,
}

@group(1) @binding(0) var<uniform> scene: SceneHeader;
@group(1) @binding(1) var<storage, read> objects: array<Object>;
@group(1) @binding(2) var<storage, read> textures: array<Texture>;
@group(1) @binding(3) var<storage, read> texels: array<f32>;
@group(1) @binding(4) var<storage, read> lights: array<u32>;

// Rays leaving a surface start this far along, relative to the scale of
// the scene point (f32 keeps about 1e-7 of it).
const EPSILON_REL: f32 = 2e-6;
const EPSILON_ABS_M: f32 = 1e-6;
const NO_HIT: f32 = 3.0e38;

fn epsilon_at(p: vec3<f32>) -> f32 {
    let m = max(max(abs(p.x), abs(p.y)), abs(p.z));
    return EPSILON_ABS_M + EPSILON_REL * m;
}

struct Hit {
    t: f32,
    point: vec3<f32>,
    // Facing the ray.
    normal: vec3<f32>,
    uv: vec2<f32>,
    front: bool,
    object: u32,
}

// Where the ray o + t d first meets object `ob` with t in (t_min, t_max):
// t, or NO_HIT. Only the distance: normals and texture coordinates are
// worked out for the nearest hit alone.
fn hit_distance(ob: Object, o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32) -> f32 {
    if (ob.shape == SHAPE_SPHERE) {
        let oc = o - ob.a.xyz;
        let b = dot(oc, d);
        // r^2 - |oc - b d|^2: no cancellation for small, far spheres.
        let f = oc - b * d;
        let disc = ob.a.w * ob.a.w - dot(f, f);
        if (disc < 0.0) {
            return NO_HIT;
        }
        let sq = sqrt(disc);
        let near = -b - sq;
        if (near > t_min && near < t_max) {
            return near;
        }
        let far = -b + sq;
        return select(NO_HIT, far, far > t_min && far < t_max);
    }
    // Planes and rectangles: their plane first.
    let n = select(ob.e.xyz, ob.b.xyz, ob.shape == SHAPE_PLANE);
    let denom = dot(n, d);
    if (abs(denom) < 1e-12) {
        return NO_HIT;
    }
    let t = dot(ob.a.xyz - o, n) / denom;
    if (!(t > t_min && t < t_max)) {
        return NO_HIT;
    }
    if (ob.shape == SHAPE_RECT) {
        let q = o + d * t - ob.a.xyz;
        if (abs(dot(q, ob.b.xyz) / ob.b.w) > 1.0 || abs(dot(q, ob.c.xyz) / ob.c.w) > 1.0) {
            return NO_HIT;
        }
    }
    return t;
}

// The nearest hit along o + t d (d unit), t in (epsilon, t_max).
fn scene_intersect(o: vec3<f32>, d: vec3<f32>, t_max: f32) -> Hit {
    var best = Hit(NO_HIT, vec3<f32>(0.0), vec3<f32>(0.0), vec2<f32>(0.0), true, 0u);
    let t_min = epsilon_at(o);
    for (var i = 0u; i < scene.object_count; i++) {
        let t = hit_distance(objects[i], o, d, t_min, best.t);
        if (t < best.t) {
            best.t = t;
            best.object = i;
        }
    }
    if (best.t >= t_max) {
        best.t = NO_HIT;
        return best;
    }
    let ob = objects[best.object];
    let p = o + d * best.t;
    best.point = p;
    var n: vec3<f32>;
    if (ob.shape == SHAPE_SPHERE) {
        n = (p - ob.a.xyz) / ob.a.w;
        best.uv = vec2<f32>(0.5 + atan2(n.x, n.z) / TAU, 0.5 + asin(clamp(n.y, -1.0, 1.0)) / PI);
    } else if (ob.shape == SHAPE_PLANE) {
        n = ob.b.xyz;
        best.uv = vec2<f32>(p.x, p.z);
        best.front = dot(n, d) < 0.0;
    } else {
        n = ob.e.xyz;
        let q = p - ob.a.xyz;
        best.uv = vec2<f32>(0.5 * (dot(q, ob.b.xyz) / ob.b.w + 1.0), 0.5 * (dot(q, ob.c.xyz) / ob.c.w + 1.0));
        best.front = dot(n, d) < 0.0;
    }
    best.normal = select(n, -n, dot(n, d) > 0.0);
    return best;
}

// True when nothing blocks the segment from a to b (any hit ends it).
fn scene_visible(a: vec3<f32>, b: vec3<f32>) -> bool {
    let v = b - a;
    let len = length(v);
    let eps = 2.0 * epsilon_at(b);
    if (len <= eps) {
        return true;
    }
    let d = v / len;
    let t_min = epsilon_at(a);
    for (var i = 0u; i < scene.object_count; i++) {
        if (hit_distance(objects[i], a, d, t_min, len - eps) < NO_HIT) {
            return false;
        }
    }
    return true;
}

fn texel(offset: u32, i: u32) -> vec3<f32> {
    let k = offset + 3u * i;
    return vec3<f32>(texels[k], texels[k + 1u], texels[k + 2u]);
}

// Bilinear lookup, u right, v up (v = 1 is row 0): ImageTexture::lookup.
fn image_lookup(tx: Texture, uv: vec2<f32>) -> vec3<f32> {
    if (tx.width == 0u || tx.height == 0u) {
        return vec3<f32>(0.0);
    }
    let x = max(clamp(uv.x, 0.0, 1.0) * f32(tx.width) - 0.5, 0.0);
    let y = max((1.0 - clamp(uv.y, 0.0, 1.0)) * f32(tx.height) - 0.5, 0.0);
    let x0 = min(u32(x), tx.width - 1u);
    let y0 = min(u32(y), tx.height - 1u);
    let x1 = min(x0 + 1u, tx.width - 1u);
    let y1 = min(y0 + 1u, tx.height - 1u);
    let fx = x - f32(x0);
    let fy = y - f32(y0);
    let top = texel(tx.offset, y0 * tx.width + x0) * (1.0 - fx) + texel(tx.offset, y0 * tx.width + x1) * fx;
    let bottom = texel(tx.offset, y1 * tx.width + x0) * (1.0 - fx) + texel(tx.offset, y1 * tx.width + x1) * fx;
    return top * (1.0 - fy) + bottom * fy;
}

fn rem2(x: f32) -> f32 {
    return x - 2.0 * floor(x / 2.0);
}

const CHART_WHITE: f32 = 0.85;
const CHART_BLACK: f32 = 0.04;
const CHART_CELLS: f32 = 12.0;
const STAR_SPOKES: f32 = 36.0;

// The lensbench test chart (render::texture::chart).
fn chart(uv: vec2<f32>) -> vec3<f32> {
    let c = uv - vec2<f32>(0.5);
    let r = length(c);
    if (r < 0.2) {
        let spoke = floor(atan2(c.y, c.x) / TAU * STAR_SPOKES * 2.0);
        return vec3<f32>(select(CHART_BLACK, CHART_WHITE, rem2(spoke) < 1.0));
    }
    if (r < 0.21) {
        return vec3<f32>(CHART_BLACK);
    }
    let cells = uv * CHART_CELLS;
    let off = abs(cells - round(cells));
    if (min(off.x, off.y) < 0.02) {
        return vec3<f32>(0.02);
    }
    let cell = floor(cells);
    if (cell.y == 0.0 && cell.x >= 3.0 && cell.x < 9.0) {
        switch u32(cell.x - 3.0) {
            case 0u: { return vec3<f32>(0.7, 0.1, 0.1); }
            case 1u: { return vec3<f32>(0.1, 0.6, 0.15); }
            case 2u: { return vec3<f32>(0.1, 0.15, 0.7); }
            case 3u: { return vec3<f32>(0.75, 0.7, 0.1); }
            case 4u: { return vec3<f32>(0.1, 0.6, 0.7); }
            default: { return vec3<f32>(0.7, 0.15, 0.6); }
        }
    }
    return vec3<f32>(select(CHART_BLACK, CHART_WHITE, rem2(cell.x + cell.y) < 1.0));
}

// Linear RGB of texture `index` at uv.
fn texture_at(index: u32, uv: vec2<f32>) -> vec3<f32> {
    let tx = textures[index];
    if (tx.kind == 0u) {
        return tx.a.xyz;
    }
    if (tx.kind == 1u) {
        let cell = floor(uv * tx.b.w);
        return select(tx.b.xyz, tx.a.xyz, rem2(cell.x + cell.y) < 1.0);
    }
    if (tx.kind == 2u) {
        return chart(uv);
    }
    return image_lookup(tx, uv);
}

// RGB radiance of the environment along unit dir.
fn environment(dir: vec3<f32>) -> vec3<f32> {
    if (scene.env_kind == 0u) {
        return scene.env_a.xyz;
    }
    if (scene.env_kind == 1u) {
        let t = clamp(dir.y, 0.0, 1.0);
        return scene.env_a.xyz * (1.0 - t) + scene.env_b.xyz * t;
    }
    let u = 0.5 + atan2(dir.x, dir.z) / TAU;
    let v = 0.5 + asin(clamp(dir.y, -1.0, 1.0)) / PI;
    return texture_at(scene.env_texture, vec2<f32>(u, v)) * scene.env_a.w;
}
