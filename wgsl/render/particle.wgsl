// The ParticlePool record as the renderer reads it. The same 48 bytes as `Particle` in
// common.wgsl (layout.PARTICLE_DTYPE; tests/test_render_units.py checks this copy against the
// dtype): common.wgsl itself cannot be included here, its grid helpers need the simulation's
// `u: SimUniforms` declared by the including shader.
struct Particle {
    position: vec3<f32>,   // world space, m
    density: f32,          // kg/m^3
    velocity: vec3<f32>,   // m/s
    pressure: f32,         // Pa
    force: vec3<f32>,      // N/m^3
    lifetime: f32,         // remaining life, s; <= 0 marks a free slot
}
