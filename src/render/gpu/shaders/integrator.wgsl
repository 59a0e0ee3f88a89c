// Light transport at one wavelength on the GPU (render::integrator): next-
// event estimation and cosine-weighted diffuse bounces, combined by the
// power heuristic.

fn spectral(texture: u32, uv: vec2<f32>, basis: SmitsBin) -> f32 {
    return rgb_to_spectrum(texture_at(texture, uv), basis);
}

fn power_heuristic(a: f32, b: f32) -> f32 {
    let a2 = a * a;
    let b2 = b * b;
    if (a2 + b2 > 0.0) {
        return a2 / (a2 + b2);
    }
    return 0.0;
}

// An orthonormal pair perpendicular to unit n (glam's
// any_orthonormal_pair, Duff et al.).
fn orthonormal_pair(n: vec3<f32>) -> array<vec3<f32>, 2> {
    let sign = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    return array<vec3<f32>, 2>(
        vec3<f32>(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        vec3<f32>(b, sign + n.y * n.y * a, -n.y),
    );
}

fn cosine_hemisphere(n: vec3<f32>, u: vec2<f32>) -> vec3<f32> {
    let r = sqrt(u.x);
    let phi = TAU * u.y;
    let tb = orthonormal_pair(n);
    return normalize(tb[0] * (r * cos(phi)) + tb[1] * (r * sin(phi)) + n * sqrt(max(1.0 - u.x, 0.0)));
}

// Solid-angle pdf of light sampling choosing `point` on object i from
// `origin`.
fn light_pdf(i: u32, origin: vec3<f32>, point: vec3<f32>, normal: vec3<f32>) -> f32 {
    let ob = objects[i];
    if (ob.light == 0u) {
        return 0.0;
    }
    let to = point - origin;
    let dist2 = dot(to, to);
    let cos_l = abs(dot(normal, -normalize(to)));
    if (cos_l <= 0.0) {
        return 0.0;
    }
    return dist2 / (cos_l * ob.e.w * f32(scene.light_count));
}

// A point on emitter `ob` (uniform in area) and its front normal.
fn sample_emitter(ob: Object, u: vec2<f32>) -> array<vec3<f32>, 2> {
    if (ob.shape == SHAPE_SPHERE) {
        let z = 1.0 - 2.0 * u.x;
        let r = sqrt(max(1.0 - z * z, 0.0));
        let phi = TAU * u.y;
        let n = vec3<f32>(r * cos(phi), r * sin(phi), z);
        return array<vec3<f32>, 2>(ob.a.xyz + n * ob.a.w, n);
    }
    return array<vec3<f32>, 2>(ob.a.xyz + ob.b.xyz * (2.0 * u.x - 1.0) + ob.c.xyz * (2.0 * u.y - 1.0), ob.e.xyz);
}

// Light sampling: one emitter chosen at random, MIS-weighted.
fn direct(p: vec3<f32>, n: vec3<f32>, basis: SmitsBin, rng: ptr<function, Rng>) -> f32 {
    let count = scene.light_count;
    if (count == 0u) {
        return 0.0;
    }
    let pick = min(u32(rng_f32(rng) * f32(count)), count - 1u);
    let ob = objects[lights[pick]];
    let qn = sample_emitter(ob, rng_2d(rng));
    let to = qn[0] - p;
    let dist2 = dot(to, to);
    let w = to / sqrt(dist2);
    let cos_s = dot(n, w);
    let cos_l = dot(qn[1], -w);
    if (cos_s <= 0.0 || cos_l <= 0.0 || !scene_visible(p, qn[0])) {
        return 0.0;
    }
    let pdf_light = dist2 / (cos_l * ob.e.w * f32(count));
    let pdf_bsdf = cos_s / PI;
    let uv = select(vec2<f32>(0.0), vec2<f32>(0.5), ob.shape == SHAPE_RECT);
    let le = spectral(ob.texture, uv, basis) * ob.d.w;
    return le * cos_s / PI / pdf_light * power_heuristic(pdf_light, pdf_bsdf);
}

// Spectral radiance at the wavelength of `basis` (its Smits bin) seen
// looking along unit dir from origin.
fn radiance(origin: vec3<f32>, dir: vec3<f32>, basis: SmitsBin, max_bounces: u32, rng: ptr<function, Rng>) -> f32 {
    var o = origin;
    var d = dir;
    var throughput = 1.0;
    var total = 0.0;
    // pdf of the diffuse sample that made this segment; < 0 for camera
    // rays and mirror bounces (no MIS there).
    var bsdf_pdf = -1.0;
    for (var bounce = 0u; bounce <= max_bounces + 1u; bounce++) {
        let hit = scene_intersect(o, d, NO_HIT);
        if (hit.t >= NO_HIT) {
            total += throughput * rgb_to_spectrum(environment(d), basis);
            break;
        }
        let ob = objects[hit.object];
        if (ob.material == MATERIAL_EMISSIVE) {
            if (hit.front) {
                let le = spectral(ob.texture, hit.uv, basis) * ob.d.w;
                var w = 1.0;
                if (bsdf_pdf >= 0.0) {
                    w = power_heuristic(bsdf_pdf, light_pdf(hit.object, o, hit.point, hit.normal));
                }
                total += throughput * le * w;
            }
            break;
        }
        let offset = hit.normal * epsilon_at(hit.point);
        if (ob.material == MATERIAL_MIRROR) {
            throughput *= rgb_to_spectrum(ob.d.xyz, basis);
            d = d - hit.normal * (2.0 * dot(d, hit.normal));
            o = hit.point + offset;
            bsdf_pdf = -1.0;
        } else {
            if (bounce > max_bounces) {
                break;
            }
            let albedo = spectral(ob.texture, hit.uv, basis);
            let p = hit.point + offset;
            total += throughput * albedo * direct(p, hit.normal, basis, rng);
            d = cosine_hemisphere(hit.normal, rng_2d(rng));
            bsdf_pdf = max(dot(d, hit.normal), 0.0) / PI;
            throughput *= albedo;
            o = p;
        }
        if (throughput == 0.0) {
            break;
        }
    }
    return total;
}
