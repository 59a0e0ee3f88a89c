// Sample generation on the GPU, bit for bit the CPU's
// (render::sampling): Owen-scrambled Sobol points as sobol_burley makes
// them (Burley's hash-based Owen scrambling with the LK hash), under the
// same per-pixel, per-purpose scramble, and a 32-bit PCG for path
// decisions after the first bounce.

// Sobol points per sequence; later samples move to a fresh scramble.
const SEQUENCE_LENGTH: u32 = 65536u;
// Sample purposes (render::sampling::dims).
const DIM_FILM: u32 = 0u;
const DIM_PUPIL: u32 = 1u;
const DIM_WAVELENGTH: u32 = 2u;

// Chris Wellons' lowbias32 (render::sampling::hash).
fn hash32(x_in: u32) -> u32 {
    var x = x_in;
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    x ^= x >> 16u;
    return x;
}

// sobol_burley's hash: lowbias32 with zero not mapped to zero.
fn sobol_hash(n: u32) -> u32 {
    return hash32(n ^ 0xe6fe3bebu);
}

fn owen_scramble_rev(n_in: u32, scramble: u32) -> u32 {
    var n = n_in;
    n ^= n * 0x3d20adeau;
    n += scramble;
    n *= (scramble >> 16u) | 1u;
    n ^= n * 0x05526c56u;
    n ^= n * 0x53a22864u;
    return n;
}

// The bit-reversed Sobol value of a bit-reversed index in dimension 0 or 1:
// the XOR of the direction vectors of the index's set bits (16 of them).
fn sobol_rev(index_rev: u32, dimension: u32) -> u32 {
    var sobol = 0u;
    var index = index_rev & 0xffff0000u;
    for (var k = 0u; k < 16u; k++) {
        if ((index & (0x80000000u >> k)) != 0u) {
            sobol ^= SOBOL_REV_VECTORS[k][dimension];
        }
    }
    return sobol;
}

fn sobol_sample(sample_index: u32, dimension: u32, seed: u32) -> f32 {
    let shuffled = owen_scramble_rev(reverseBits(sample_index), sobol_hash(seed ^ 0x79c68e4au));
    let sobol = sobol_rev(shuffled, dimension);
    var lane: u32;
    switch dimension & 3u {
        case 0u: { lane = 0x912f69bau; }
        case 1u: { lane = 0x174f18abu; }
        case 2u: { lane = 0x691e72cau; }
        default: { lane = 0xb40cc1b8u; }
    }
    let scramble = (dimension >> 2u) ^ (seed * 0x9c8f2d3bu) ^ lane;
    let bits = reverseBits(owen_scramble_rev(sobol, sobol_hash(scramble)));
    return bitcast<f32>((bits >> 9u) | 0x3f800000u) - 1.0;
}

// The scramble of (seed, pixel, sample block, purpose), as SobolSampler's.
fn sobol_scramble(seed: u32, pixel: u32, index: u32, purpose: u32) -> u32 {
    let block = index / SEQUENCE_LENGTH;
    return hash32(seed ^ hash32((pixel * 0x9E3779B9u) ^ hash32(block ^ (purpose * 0x85EBCA6Bu))));
}

fn sobol_1d(seed: u32, pixel: u32, index: u32, purpose: u32) -> f32 {
    return sobol_sample(index % SEQUENCE_LENGTH, 0u, sobol_scramble(seed, pixel, index, purpose));
}

fn sobol_2d(seed: u32, pixel: u32, index: u32, purpose: u32) -> vec2<f32> {
    let s = sobol_scramble(seed, pixel, index, purpose);
    let i = index % SEQUENCE_LENGTH;
    return vec2<f32>(sobol_sample(i, 0u, s), sobol_sample(i, 1u, s));
}

// PCG-RXS-M-XS 32 (O'Neill 2014): one 32-bit state per path.
struct Rng {
    state: u32,
}

fn rng_new(seed: u32) -> Rng {
    var r = Rng(seed * 747796405u + 2891336453u);
    return r;
}

fn rng_u32(r: ptr<function, Rng>) -> u32 {
    let old = (*r).state;
    (*r).state = old * 747796405u + 2891336453u;
    let word = ((old >> ((old >> 28u) + 4u)) ^ old) * 277803737u;
    return (word >> 22u) ^ word;
}

fn rng_f32(r: ptr<function, Rng>) -> f32 {
    // 24 random bits: exactly representable, below 1.
    return f32(rng_u32(r) >> 8u) * (1.0 / 16777216.0);
}

fn rng_2d(r: ptr<function, Rng>) -> vec2<f32> {
    let a = rng_f32(r);
    return vec2<f32>(a, rng_f32(r));
}
