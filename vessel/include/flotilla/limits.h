// The ranges Flotilla accepts, in one place: the scene loader refuses values outside them (so
// that `check` catches what `run` would fail on) and the simulations judge divergence by them.
#ifndef FLOTILLA_LIMITS_H_
#define FLOTILLA_LIMITS_H_

namespace flotilla::limits {

// a vessel faster than this has diverged; initial velocities and v0 must be below it
inline constexpr double kMaxSpeed = 1e3;     // m/s, |u| and |v|
inline constexpr double kMaxYawRate = 1e3;   // rad/s, |r|
// positions: UTM-like offsets (1e7 m) fit; MuJoCo resets a state whose qpos exceeds 1e10
inline constexpr double kMaxPosition = 1e9;  // m, |x| and |y| at load
// any other number of a scene (gains, states, disturbances, hull inertia and damping): products
// of two stay far from overflow
inline constexpr double kMaxMagnitude = 1e15;
// hull inertia: MuJoCo clamps pivots of the mass matrix below 1e-15
inline constexpr double kMinInertia = 1e-6;
// time step and run length
inline constexpr double kMinTimestep = 1e-7;  // s
inline constexpr double kMaxTimestep = 1.0;   // s
inline constexpr double kMaxSteps = 1e10;     // duration / dt
inline constexpr double kMaxRunTime = kMaxSteps * kMaxTimestep;  // s: no run is longer
// a leaders' path slower than this stands still (its course is undefined)
inline constexpr double kMinPathSpeed = 1e-6;  // m/s
// names of vessels: letters, digits, '_', '-', '.'; at most this long
inline constexpr int kMaxNameLength = 64;

}  // namespace flotilla::limits

#endif  // FLOTILLA_LIMITS_H_
