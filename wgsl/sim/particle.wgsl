// The ParticlePool record (ParticlePoolSorted has its own, below), shared by the simulation
// (common.wgsl) and the renderer. Its numpy twin is layout.PARTICLE_DTYPE (tests/test_layout.py
// checks them).
struct Particle {
    position: vec3<f32>,   // world space, m
    density: f32,          // kg/m^3 (eq. 2, self term included)
    velocity: vec3<f32>,   // m/s
    pressure: f32,         // Pa (eq. 6)
    force: vec3<f32>,      // internal force density f^p + f^v, N/m^3 (eqs. 5, 8)
    lifetime: f32,         // remaining life, s; <= 0 marks a free slot
    temperature: f32,      // excess over the ambient air, K
    smoke: f32,            // visible amount, 1 at emission, 0..1 as it dissipates
    age: f32,              // s since emission
    material: u32,         // the emitter's material index (0: the scene's smoke)
}

// ParticlePoolSorted's record: what the SPH passes read and write of a particle in grid order
// (the force and the lifetime stay in ParticlePool: the force pass integrates each particle
// into its slot as soon as its force is summed, and reads the lifetime there). Two fields to a
// vec4, so a pass that reads both fields of a vec4 loads it as one (SortedVec4s); 32 bytes,
// where a whole Particle was 48, is a third less for the candidate loads to fetch. Its numpy
// twin is layout.SORTED_DTYPE.
struct SortedParticle {
    position: vec3<f32>,   // world space, m
    density: f32,          // kg/m^3 (written by the density pass)
    velocity: vec3<f32>,   // m/s
    pressure: f32,         // Pa (written by the density pass)
}

// The same record as two vec4 (tests/test_layout.py checks the offsets against
// SortedParticle's).
struct SortedVec4s {
    position_density: vec4<f32>,
    velocity_pressure: vec4<f32>,
}
