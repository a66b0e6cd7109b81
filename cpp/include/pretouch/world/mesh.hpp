#pragma once
/// \file mesh.hpp
/// Triangle meshes of scene parts and the procedural primitives the object library is
/// built from. All lengths in metres; a primitive is built in its own frame with z up and
/// its base on z = 0 (so an object placed at a table height stands on the table).
/// Triangles wind counter-clockwise seen from outside, so geometric normals point out.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace pretouch::world {

/// A triangle mesh: vertices[3 i + 0..2] is vertex i [m]; triangles[3 t + 0..2] are the
/// vertex indices of triangle t.
struct TriangleMesh {
  std::vector<double> vertices;
  std::vector<std::int32_t> triangles;

  std::size_t vertex_count() const { return vertices.size() / 3; }
  std::size_t triangle_count() const { return triangles.size() / 3; }
  Eigen::Vector3d vertex(std::size_t i) const {
    return {vertices[3 * i], vertices[3 * i + 1], vertices[3 * i + 2]};
  }
  /// Throws std::invalid_argument (naming `name`) unless sizes are multiples of 3, every
  /// index is in range, every coordinate finite and there is at least one triangle.
  void validate(const char* name = "mesh") const;
  /// Appends another mesh (indices shifted).
  void append(const TriangleMesh& other);
  /// The mesh with every vertex mapped through `pose`.
  TriangleMesh transformed(const Eigen::Isometry3d& pose) const;
  /// Axis-aligned bounds (min, max) [m].
  std::pair<Eigen::Vector3d, Eigen::Vector3d> bounds() const;
  /// Enclosed volume [m^3] by the divergence theorem (exact for a closed, outward-wound
  /// mesh; meaningless for an open one).
  double volume() const;
  /// Centroid of the enclosed solid [m] (same conditions as volume()).
  Eigen::Vector3d centroid() const;
};

/// A box of full sizes (sx, sy, sz) [m], centred in x and y, base on z = 0.
TriangleMesh make_box(double sx, double sy, double sz);

/// A closed frustum of a cone (a cylinder when r_bottom == r_top; a cone when r_top == 0),
/// axis z, base on z = 0, `segments` facets around (>= 3). Radii [m], height [m].
/// Default facets around a round shape: 32 keeps a 4 cm bottle's polygon within 0.2 % of its
/// radius (1 - cos(pi / 32)).
inline constexpr int kRoundSegments = 32;
/// Default gable-carton fin [m], and Lego-like studs: radius, height [m] and facets.
inline constexpr double kGableFinHeight = 0.01, kGableFinThickness = 0.004;
inline constexpr double kStudRadius = 0.0024, kStudHeight = 0.0017;
inline constexpr int kStudSegments = 16;

TriangleMesh make_frustum(double r_bottom, double r_top, double height, int segments = kRoundSegments);

/// A cylinder: make_frustum(radius, radius, height, segments).
TriangleMesh make_cylinder(double radius, double height, int segments = kRoundSegments);

/// A gable-top carton (milk box): a box sx x sy x body_height with a roof of height
/// `gable_height` whose ridge runs along y, and a fin of thickness `fin_thickness` and
/// height `fin_height` along the ridge. Sizes [m].
TriangleMesh make_gable_box(double sx, double sy, double body_height, double gable_height,
                            double fin_height = kGableFinHeight,
                            double fin_thickness = kGableFinThickness);

/// A Lego-like brick: a box sx x sy x sz with nx x ny cylindrical studs of radius
/// `stud_radius` and height `stud_height` on top, on a pitch of sx / nx and sy / ny.
TriangleMesh make_studded_brick(double sx, double sy, double sz, int nx, int ny,
                                double stud_radius = kStudRadius, double stud_height = kStudHeight,
                                int segments = kStudSegments);

}  // namespace pretouch::world
