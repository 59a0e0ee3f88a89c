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

// Smits' basis spectra, ten bins over 380-720 nm: white, cyan, magenta,
// yellow, red, green, blue.
const SMITS = array<array<f32, 10>, 7>(
    array<f32, 10>(1.0000, 1.0000, 0.9999, 0.9993, 0.9992, 0.9998, 1.0000, 1.0000, 1.0000, 1.0000),
    array<f32, 10>(0.9710, 0.9426, 1.0007, 1.0007, 1.0007, 1.0007, 0.1564, 0.0000, 0.0000, 0.0000),
    array<f32, 10>(1.0000, 1.0000, 0.9685, 0.2229, 0.0000, 0.0458, 0.8369, 1.0000, 1.0000, 0.9959),
    array<f32, 10>(0.0001, 0.0000, 0.1088, 0.6651, 1.0000, 1.0000, 0.9996, 0.9586, 0.9685, 0.9840),
    array<f32, 10>(0.1012, 0.0515, 0.0000, 0.0000, 0.0000, 0.0000, 0.8325, 1.0149, 1.0149, 1.0149),
    array<f32, 10>(0.0000, 0.0000, 0.0273, 0.7937, 1.0000, 0.9418, 0.1719, 0.0000, 0.0000, 0.0025),
    array<f32, 10>(1.0000, 1.0000, 0.8916, 0.3323, 0.0000, 0.0000, 0.0003, 0.0369, 0.0483, 0.0496),
);

// The seven basis values at one wavelength's bin.
struct SmitsBin {
    v: array<f32, 7>,
}

fn smits_bin(nm: f32) -> SmitsBin {
    let b = u32(min(max(floor((nm - 380.0) / 34.0), 0.0), 9.0));
    var table = SMITS;
    var out: SmitsBin;
    for (var i = 0u; i < 7u; i++) {
        out.v[i] = table[i][b];
    }
    return out;
}

// The spectral value at `nm` of linear RGB `rgb` (Smits' method).
fn rgb_to_spectrum(rgb_in: vec3<f32>, nm: f32) -> f32 {
    let s = smits_bin(nm);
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
