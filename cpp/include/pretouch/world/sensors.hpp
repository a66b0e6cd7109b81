#pragma once
/// \file sensors.hpp
/// The sensors a PR2-like gripper carries, as geometry against the true scene: the seashell
/// pipe opening's view of the surface in front of it, the IR beam sensor's four beams across
/// the finger gap, and the fingertip pressure arrays. Lengths [m], forces [N], times [s].
/// Frames: the wrist frame of gripper.hpp (x = approach, y = closing, the left finger at +y).
///
/// These are the instantaneous readings of one pose; the sampling in time (sensor rates,
/// the high-pass filter, the motions) is orchestrated in python/pretouch/world/sensors.py.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <limits>
#include <vector>

#include "pretouch/world/gripper.hpp"
#include "pretouch/world/world.hpp"

namespace pretouch::world {

// ---------------------------------------------------------------------------------------
// Seashell pipe opening

/// Where the opening sits on a fingertip (the overload of seashell_geometry taking a
/// gripper; docs/decisions.md F20).
enum class SeashellMount {
  /// On the pad's inner face at the fingertip frame, looking along the closing direction:
  /// the pipe that sees what the closing hand approaches (thesis 4.1's pre-grasp stop).
  Pad,
  /// On the finger's end face (wrist x = finger_x_max), tip_inset outward of the pad face,
  /// looking along the approach (wrist +x): the thesis's "tip-mounted" sensor of 4.2, 5.4.3
  /// and 6.2 (the authors' probe frame at wrist (0.18, 0.049, 0), moved along wrist x).
  Tip,
};

/// How the pipe opening is sampled by rays, and where it sits on the fingertip.
struct SeashellParams {
  SeashellMount mount = SeashellMount::Pad;
  /// Tip mount: the opening's centre this far outward of the pad's inner face [m], on the
  /// end face. 4 mm: the authors' frame, 0.049 m off the wrist axis, with the pads at the
  /// open hand's +-0.045 m; it must lie in [pipe_radius, finger_thickness - pipe_radius].
  double tip_inset = 4e-3;
  /// Opening radius a [m]: the thesis's brass pipe (docs/reference.md section 2), 2.5 mm.
  double pipe_radius = 2.5e-3;
  /// Rings of rays over the opening's disk at r = a k / disk_rings, k = 1..disk_rings,
  /// plus the centre ray; 2 rings x 8 rays = 17 rays (the disk's mean gap within about
  /// 1 % of the exact area mean on a tilted plane, since the rings are area-weighted).
  int disk_rings = 2;
  /// Rays per ring (disk and extent rings), evenly spaced in angle.
  int rays_per_ring = 8;
  /// Rings beyond the disk that measure how far the facing surface extends (the acoustics'
  /// obstacle radius d), evenly spaced from 2 a to extent_max_radius.
  int extent_rings = 5;
  /// Largest obstacle radius measured [m]; a surface still there is reported as infinite.
  /// 10 a = 25 mm: beyond it Dalmont's 30 (h/d)^2.6 term is under 2.1 % of the eq. (3.6)
  /// denominator for gaps h <= 2 mm, where the sensor detects (docs/world.md).
  double extent_max_radius = 25e-3;
  /// A ring ray belongs to the facing surface when it hits the same object within this gap
  /// of the disk's mean [m]: 3 mm, about a pipe radius, the depth of the opening's near field.
  double extent_tolerance = 3e-3;
  /// Rays are this long beyond the opening [m]; farther surfaces are "nothing": 50 mm is ten
  /// times the sensor's 0-5 mm working range.
  double max_range = 0.05;
  /// Rays start this far behind the opening, inside the finger [m], so that a surface pressed
  /// into the pad still reads (as a negative distance). 10 mm, below the finger's 33 mm.
  double back_offset = 0.01;
  void validate() const;
};

/// What the opening sees. Distances are signed along the pipe axis from the opening plane
/// (negative: the surface is pressed past the opening, down to -back_offset).
struct SeashellGeometry {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();     ///< opening centre [m], world
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  ///< pipe axis, unit, world
  double distance_mean = std::numeric_limits<double>::infinity();    ///< over the disk rays that hit [m]
  double distance_min = std::numeric_limits<double>::infinity();     ///< [m]
  double distance_center = std::numeric_limits<double>::infinity();  ///< the axis ray [m]
  double hit_fraction = 0.0;  ///< share of the disk's rays that hit within max_range
  int object = kNothing;      ///< the object (or kTable) nearest the opening
  int part = -1;
  /// Radius of the facing surface [m]: the largest extent ring whose rays all hit it; inf
  /// beyond extent_max_radius; a * sqrt(hit_fraction) (the covered area's equivalent radius)
  /// when it does not even cover the disk.
  double obstacle_radius = 0.0;
  double absorption = 0.0;  ///< of the facing part's material, in [0, 1]
  double porosity = 0.0;    ///< of the facing part's material, in [0, 1]
  bool hit() const { return object != kNothing; }
};

/// The opening centred at `origin` with axis `direction` (normalized here).
SeashellGeometry seashell_geometry(const World& world, const Eigen::Vector3d& origin,
                                   const Eigen::Vector3d& direction,
                                   const SeashellParams& params = SeashellParams());
/// The opening on a fingertip. Pad mount: at the fingertip frame's origin (on the pad's
/// inner face), looking along the closing direction (-y of the wrist for the left finger,
/// +y for the right). Tip mount: at (finger_x_max, +-(opening / 2 + tip_inset), 0) of the
/// wrist (+ for the left finger), looking along the wrist's x.
SeashellGeometry seashell_geometry(const World& world, const Gripper& gripper, const Eigen::Isometry3d& wrist,
                                   double opening, bool left, const SeashellParams& params = SeashellParams());

// ---------------------------------------------------------------------------------------
// IR beam sensor (thesis 3.5)

/// The four emitter/receiver pairs. The thesis shows the beams orthogonal to the finger
/// surfaces but gives no positions: assumed on the pad's centre line (z = 0) at a 10 mm pitch
/// from 5 mm short of the fingertip's end inwards, channel 1 nearest the tip.
struct BeamParams {
  /// Wrist-frame x of channels 1-4 [m]: 0.180, 0.170, 0.160, 0.150 (the pad spans 0.138-0.185).
  std::array<double, 4> x{0.180, 0.170, 0.160, 0.150};
  double z = 0.0;  ///< wrist-frame z of the beams [m]
  /// Fraction of the IR power passing each transparent surface crossed: 0.9 (about 4 %
  /// Fresnel reflection at n = 1.5 plus scattering and the lens effect of curved walls).
  /// Clear glass transmits near-IR (850-950 nm), so a glass wall (2 surfaces, 0.81) does not
  /// break a beam (threshold: transmission below 0.22), nor does a bottle (4 surfaces, 0.66);
  /// its opaque label does.
  double transparent_transmission = 0.9;
  /// Receiver byte (8-bit ADC) with the beam clear and fully blocked: the photodiode amplifier
  /// output rises as the light falls. 20 and 250: assumed rails.
  double clear_byte = 20.0, dark_byte = 250.0;
  /// Deployed host code: byte x 4 above 800 is broken (docs/reference.md section 5).
  double broken_threshold = 800.0;
  void validate() const;
};

struct BeamReading {
  double transmission = 1.0;  ///< fraction of the emitter's light reaching the receiver
  int byte = 0;               ///< receiver ADC byte, 0-255
  bool broken = false;        ///< byte x 4 > broken_threshold
  int surfaces = 0;           ///< surfaces crossed
  int object = kNothing;      ///< first object the beam meets, or kNothing
};

/// The four beams from the right finger's pad (emitters) to the left finger's (receivers).
/// Diffuse, porous and specular surfaces are opaque; transparent ones pass
/// transparent_transmission each. Opening 0 gives clear beams (nothing between the pads).
std::array<BeamReading, 4> ir_beams(const World& world, const Gripper& gripper, const Eigen::Isometry3d& wrist,
                                    double opening, const BeamParams& params = BeamParams());

// ---------------------------------------------------------------------------------------
// Fingertip pressure sensor (thesis 4.1, the PR2's capacitive pad arrays)

/// The pad's pressure array: the PR2 fingertip has 22 elements, 15 of them a 5 x 3 grid
/// on the inner pad face; the 7 on the tip, sides and back are not modelled (a grasp's
/// contact is on the pad).
struct PressureParams {
  int elements_x = 5;  ///< along the finger (approach)
  int elements_z = 3;  ///< across the finger
  /// Rays start this far inside the finger [m]: the deepest penetration seen, 10 mm.
  double back_offset = 0.01;
  void validate() const;
};

struct PadPressure {
  std::vector<double> elements;  ///< force per element [N], x-major (elements_x x elements_z)
  double total = 0.0;            ///< [N]: min(k * penetration, crush_force)
  double penetration = 0.0;      ///< deepest surface past the pad face [m], >= 0
  bool crushed = false;          ///< k * penetration reached the crush force
  int object = kNothing;         ///< the part pressed deepest
  int part = -1;
};

/// One pad's contact force. The object is rigid in the world but gives like a spring at the
/// pad: total = k * penetration with k the deepest part's stiffness [N/m], saturating at its
/// crush_force (it buckles: the force plateaus, the crushed flag is set). The total is
/// shared among the elements in proportion to each one's own penetration.
PadPressure pad_pressure(const World& world, const Gripper& gripper, const Eigen::Isometry3d& wrist, double opening,
                         bool left, const PressureParams& params = PressureParams());

/// First-order high-pass, y[n] = alpha y[n-1] + (x[n] - x[n-1]) with alpha = exp(-dt / tau):
/// the step-invariant discretization of s tau / (1 + s tau), so a unit step gives exactly
/// exp(-t / tau) at t = n dt (cutoff 1 / (2 pi tau)). The PR2 gripper controller detects
/// contact on such a high-passed pressure signal as well as on the raw one (thesis 4.1).
class HighPass {
 public:
  /// \param tau time constant [s], > 0  \param dt sample interval [s], > 0
  HighPass(double tau, double dt);
  double alpha() const { return alpha_; }
  /// Feeds x[n] and returns y[n]; the first sample after construction or reset gives 0
  /// (the filter starts settled at it).
  double step(double x);
  void reset();
  /// Filters a whole sequence from a settled start.
  std::vector<double> filter(const std::vector<double>& x);

 private:
  double alpha_;
  double y_ = 0.0, x_prev_ = 0.0;
  bool started_ = false;
};

}  // namespace pretouch::world
