// The particle records shared by the simulation (common.wgsl) and the renderer: Particle (the
// ParticlePool) and SortedParticle (ParticlePoolSorted), declared in pywgsmoke/sim/layout.py.
#include "gen/particle.wgsl"

// SortedParticle as two vec4 (tests/test_layout.py checks the offsets against
// SortedParticle's): the order the force pass reads ParticlePoolSorted's vec4 in
// (sim/sph/pairs.wgsl).
struct SortedVec4s {
    position_density: vec4<f32>,
    velocity_pressure: vec4<f32>,
}
