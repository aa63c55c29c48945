// The ParticlePool / ParticlePoolSorted record, shared by the simulation (common.wgsl) and the
// renderer. Its numpy twin is layout.PARTICLE_DTYPE (tests/test_layout.py checks them).
struct Particle {
    position: vec3<f32>,   // world space, m
    density: f32,          // kg/m^3 (eq. 2, self term included)
    velocity: vec3<f32>,   // m/s
    pressure: f32,         // Pa (eq. 6)
    force: vec3<f32>,      // internal force density f^p + f^v, N/m^3 (eqs. 5, 8)
    lifetime: f32,         // remaining life, s; <= 0 marks a free slot
}

// The same record with two fields to a vec4 where they share one (tests/test_layout.py checks
// the offsets against Particle's), for passes that read both fields of a vec4 with one load.
struct ParticleVec4s {
    position_density: vec4<f32>,
    velocity_pressure: vec4<f32>,
    force: vec3<f32>,
    lifetime: f32,
}
