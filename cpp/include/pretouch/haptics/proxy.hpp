#pragma once
/// \file proxy.hpp
/// The 3-DOF proxy of thesis 6.2.2: the proxy (the desired position of the gripper's
/// seashell sensor) follows the haptic interaction point (HIP) but may not come within the
/// forbidden radius r of any cloud point (Ryden & Chizeck's forbidden-region virtual
/// fixtures, docs/reference.md section 7); force = spring-damper between HIP and proxy.
///
/// Method: a god-object / constraint-projection proxy (Zilles & Salisbury 1995; Ruspini,
/// Kolarov & Khatib 1997) on the union of spheres. Each update repeats, up to
/// max_iterations times:
///   1. the active constraints are the spheres whose surface the proxy touches; each is
///      linearised to its tangent plane n_i . dx >= 0 (n_i outward at the proxy);
///   2. the wanted move d = HIP - proxy is projected onto that set of half-spaces (the
///      exact least-squares projection, solved over the faces spanned by 1, 2 or 3 active
///      constraints: plane, crease, corner);
///   3. the proxy moves along the projected move, clipped at the first sphere the segment
///      enters (an exact segment-sphere test over every point within reach, gathered once
///      per update), and at most min(r, remaining max_step) per iteration.
/// Because every move is a segment tested against every sphere it could touch, the proxy
/// never crosses a sphere, so it cannot pass a gap narrower than 2r between points; because
/// the projection is exact and a move stops where the projected move vanishes, a proxy at
/// its constrained minimum stays put (no jitter). Sliding over a curved surface leaves the
/// tangent plane and re-contacts the sphere on the next iteration, so the proxy walks the
/// union's surface. Why this method: it needs no surface reconstruction or normals from
/// the raw cloud (the points are the constraints), it is exact for 1-3 overlapping
/// spheres, and its cost is set by the points within reach, not the cloud's size.
///
/// A point inserted with the proxy inside its sphere does not shove the proxy out (that
/// would be a force step): the proxy may move only outward from it until it is outside.

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

#include "pretouch/haptics/cloud.hpp"

namespace pretouch::haptics {

/// Proxy and coupling parameters. Defaults: docs/haptics.md says where each comes from.
struct ProxyParams {
  double radius = 0.003;      ///< forbidden radius r [m] around every point (inside the
                              ///< seashell sensor's 1-5 mm reliable range)
  double stiffness = 800.0;   ///< coupling spring k [N/m] (below the Geomagic Touch's
                              ///< 1.02 N/mm stiffest-axis limit)
  double damping = 1.0;       ///< coupling damper b [N s/m], on the HIP-proxy velocity
  double force_limit = 3.3;   ///< force magnitude cap [N] (the Touch's maximum force)
  double max_step = 0.01;     ///< most the proxy moves in one update [m]
  int max_iterations = 16;    ///< constraint iterations per update
  /// Throws InputError naming the first field that breaks its rule.
  void validate() const;
};

/// One update's outcome.
struct HapticState {
  Eigen::Vector3d hip = Eigen::Vector3d::Zero();    ///< HIP given [m] (may be non-finite)
  Eigen::Vector3d proxy = Eigen::Vector3d::Zero();  ///< proxy after the update [m]
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< force for the device [N], finite
  bool valid = false;        ///< false: the HIP was not finite; force is zero, proxy held
  bool saturated = false;    ///< the force magnitude was capped at force_limit
  int active_constraints = 0;///< spheres the proxy touches after the update
  int iterations = 0;        ///< constraint iterations used
  double separation = 0.0;   ///< |HIP - proxy| [m]
};

/// The haptic renderer: owns the proxy and a SphereCloud (cell = radius). update() is
/// for one thread (the haptic loop); cloud()->insert() may be called from any thread.
class HapticRenderer {
 public:
  /// \param params  validated here (InputError names the field)
  /// \param merge_distance  duplicate threshold of the cloud [m] (see SphereCloud)
  explicit HapticRenderer(const ProxyParams& params = ProxyParams(), double merge_distance = 1e-6);

  /// One haptic tick. \param hip the HIP [m]; \param dt time since the previous tick [s],
  /// finite and > 0 (InputError otherwise). A non-finite HIP gives zero force with
  /// valid = false and holds the proxy (never a NaN force). The first valid HIP places the
  /// proxy there.
  HapticState update(const Eigen::Vector3d& hip, double dt);
  /// Forgets the proxy: the next valid HIP places it afresh.
  void reset();

  const ProxyParams& params() const { return params_; }
  std::shared_ptr<SphereCloud> cloud() const { return cloud_; }
  bool has_proxy() const { return has_proxy_; }
  Eigen::Vector3d proxy() const { return proxy_; } ///< [m]; meaningful when has_proxy()

  /// Runs update() on each column of `hips` (3 x N, metres) and returns each update's
  /// duration [ns] (steady clock). With period > 0 [s] each tick waits for its slot of a
  /// fixed-rate clock, as a real loop would. For the benchmark.
  std::vector<std::int64_t> time_updates(const Eigen::Matrix3Xd& hips, double dt, double period);

 private:
  Eigen::Vector3d project_move(const Eigen::Vector3d& d) const;

  ProxyParams params_;
  std::shared_ptr<SphereCloud> cloud_;
  bool has_proxy_ = false;
  bool has_previous_ = false;
  Eigen::Vector3d proxy_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_hip_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_proxy_ = Eigen::Vector3d::Zero();
  // Scratch buffers reused across updates (no allocation in the loop once warm).
  std::vector<std::uint32_t> candidates_;
  std::vector<Eigen::Vector3d> nearby_;  // the spheres within reach, copied contiguous
  std::vector<Eigen::Vector3d> normals_;
};

}  // namespace pretouch::haptics
