// Spectral support on the GPU (render::spectrum): hero wavelengths, the
// Wyman-Sloan-Shirley CIE 1931 fit and Smits' RGB uplift.

const SPECTRUM_LO_NM: f32 = 380.0;
const SPECTRUM_SPAN_NM: f32 = 400.0;
const WAVELENGTHS: u32 = 4u;

// Wavelength j (nm) of the hero set for u in [0, 1).
fn hero_wavelength(u: f32, j: u32) -> f32 {
    let hero = u * SPECTRUM_SPAN_NM;
    let x = hero + SPECTRUM_SPAN_NM * f32(j) / f32(WAVELENGTHS);
    return SPECTRUM_LO_NM + (x - SPECTRUM_SPAN_NM * floor(x / SPECTRUM_SPAN_NM));
}

fn lobe(l: f32, mu: f32, s1: f32, s2: f32) -> f32 {
    let s = select(s2, s1, l < mu);
    let t = (l - mu) / s;
    return exp(-0.5 * t * t);
}

fn cie_xyz(nm: f32) -> vec3<f32> {
    return vec3<f32>(
        1.056 * lobe(nm, 599.8, 37.9, 31.0) + 0.362 * lobe(nm, 442.0, 16.0, 26.7) - 0.065 * lobe(nm, 501.1, 20.4, 26.2),
        0.821 * lobe(nm, 568.8, 46.9, 40.5) + 0.286 * lobe(nm, 530.9, 16.3, 31.1),
        1.217 * lobe(nm, 437.0, 11.8, 36.0) + 0.681 * lobe(nm, 459.0, 26.0, 13.8),
    );
}

// The seven Smits basis values (white, cyan, magenta, yellow, red, green,
// blue) at one wavelength's bin: `smits_bin(nm)` is generated from the
// CPU's table into the prelude, one constant per bin (no table copied into
// each thread's memory).
struct SmitsBin {
    v: array<f32, 7>,
}

// The spectral value at the wavelength of basis `s` of linear RGB `rgb`
// (Smits' method).
fn rgb_to_spectrum(rgb_in: vec3<f32>, s: SmitsBin) -> f32 {
    let r = max(rgb_in.x, 0.0);
    let g = max(rgb_in.y, 0.0);
    let bl = max(rgb_in.z, 0.0);
    // Indices: 0 white, 1 cyan, 2 magenta, 3 yellow, 4 red, 5 green, 6 blue.
    if (r <= g && r <= bl) {
        if (g <= bl) {
            return r * s.v[0] + (g - r) * s.v[1] + (bl - g) * s.v[6];
        }
        return r * s.v[0] + (bl - r) * s.v[1] + (g - bl) * s.v[5];
    }
    if (g <= r && g <= bl) {
        if (r <= bl) {
            return g * s.v[0] + (r - g) * s.v[2] + (bl - r) * s.v[6];
        }
        return g * s.v[0] + (bl - g) * s.v[2] + (r - bl) * s.v[4];
    }
    if (r <= g) {
        return bl * s.v[0] + (r - bl) * s.v[3] + (g - r) * s.v[5];
    }
    return bl * s.v[0] + (g - bl) * s.v[3] + (r - g) * s.v[4];
}
