#pragma once
/// \file camera.hpp
/// A Kinect v1-like structured-light depth camera (docs/reference.md section 6). Frames: the
/// camera's optical frame, z forward, x right, y down (ROS `*_optical_frame`); its pose
/// maps that frame to the world.
///
/// A pixel (u, v) looks along ((u - cx) / fx, (v - cy) / fy, 1). Its depth is the first
/// surface's z in the camera frame, then:
///  - no return when nothing is hit, or the first surface is Transparent (the ray still
///    stops there: a shadow on the table behind), or a Specular surface is seen nearer
///    than its mirror angle or beyond its grazing angle, or any surface beyond
///    `grazing_angle`, or the point is hidden from the IR projector (`baseline` away along
///    camera x: the Kinect's parallax shadow);
///  - noise: z + N(0, (noise_k z^2)^2); noise_k = 1.6e-3 1/m gives the 4 cm at 5 m of
///    Khoshelham and Elberink 2012 (sigma = 1.6 mm at 1 m, 6.4 mm at 2 m);
///  - quantization in disparity: the Kinect measures disparity d = fx b / z in steps of
///    1/8 pixel, so depth comes in steps of z^2 / (8 fx b) (about 3.2 mm at 1 m, 1.3 cm at
///    2 m with fx = 525 px, b = 0.075 m);
///  - range gate on the final z: [min_range, max_range] = [0.5, 4.0] m.
/// The noise of pixel i is drawn from a counter-based generator keyed by (seed, i), so a
/// frame depends only on the scene, the pose and the seed.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

#include "pretouch/world/world.hpp"

namespace pretouch::world {

/// Why a pixel has no depth (or Valid).
enum class PixelStatus : std::uint8_t {
  Valid = 0,
  NoSurface = 1,      ///< nothing within max_range along the ray
  Transparent = 2,    ///< first surface transparent (blocks what lies behind)
  Specular = 3,       ///< specular surface at a mirror or grazing angle
  Grazing = 4,        ///< any surface beyond the camera's grazing angle
  Shadow = 5,         ///< hidden from the IR projector
  OutOfRange = 6,     ///< depth outside [min_range, max_range]
};

/// Intrinsics and error model. Defaults: Kinect v1 (docs/reference.md section 6).
struct CameraParams {
  int width = 640;
  int height = 480;
  double fx = 525.0;  ///< [px]
  double fy = 525.0;  ///< [px]
  double cx = 319.5;  ///< [px]
  double cy = 239.5;  ///< [px]
  double min_range = 0.5;  ///< [m] depth
  double max_range = 4.0;  ///< [m] depth
  double noise_k = 1.6e-3;  ///< [1/m] sigma_z = noise_k z^2; 0 turns noise off
  /// Disparity step [px]; 0 turns quantization off. The Kinect reports 1/8 px.
  double disparity_step = 0.125;
  /// Projector-camera baseline [m] for quantization and for the parallax shadow. The
  /// projector sits at x = -baseline in the camera frame (left of the IR camera in the
  /// image). 0 disables the shadow test.
  double baseline = 0.075;
  /// [rad] beyond this incidence no surface returns depth (85 deg).
  double grazing_angle = 85.0 * 3.14159265358979323846 / 180.0;
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// One frame: organized, row-major (v, u), width * height pixels.
struct DepthFrame {
  int width = 0;
  int height = 0;
  std::vector<double> points;         ///< 3 per pixel, camera frame [m]; NaN for no return
  std::vector<PixelStatus> status;    ///< why, per pixel
  std::vector<std::int32_t> labels;   ///< true object index of the surface the ray met
                                      ///< (kTable, kNothing), even when it gave no depth
  std::size_t valid_count() const;
};

class DepthCamera {
 public:
  explicit DepthCamera(CameraParams params = CameraParams());
  const CameraParams& params() const { return params_; }
  /// Unit-z ray directions in the camera frame: ((u - cx)/fx, (v - cy)/fy, 1) per pixel.
  const std::vector<float>& ray_directions() const { return rays_; }
  /// Renders `world` from `pose` (camera optical frame -> world) with noise seed `seed`.
  /// Holds the world's read scope for the whole frame (a concurrent set_pose is refused
  /// with ConcurrentUseError); several threads may capture with one camera at once.
  DepthFrame capture(const World& world, const Eigen::Isometry3d& pose, std::uint64_t seed) const;

 private:
  CameraParams params_;
  std::vector<float> rays_;
};

/// A camera pose (optical frame -> world) at `eye` looking at `target`, image "up" as
/// close to world `up` as possible. When the view is along `up` (straight down), image up
/// is world +x instead (+y when the view is along x). Throws InputError when eye ==
/// target, or a point is outside kMaxCoordinate [m].
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                          const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

}  // namespace pretouch::world
