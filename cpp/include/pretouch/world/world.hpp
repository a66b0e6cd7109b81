#pragma once
/// \file world.hpp
/// A tabletop scene (a table and posed objects made of parts) and ray casting against it
/// through Embree. World frame: z up, metres. The table is a slab whose top is at
/// z = table.height; objects are placed by their pose (object frame -> world).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "pretouch/common/busy_flag.hpp"
#include "pretouch/world/material.hpp"
#include "pretouch/world/mesh.hpp"

namespace pretouch::world {

/// Largest |coordinate| the world accepts, for every point it is given (table, object
/// poses and vertices, ray origins, camera eyes and targets) [m]: 1e4 m, far beyond any
/// tabletop and far inside float (Embree computes in float; 1e39 is inf there and aborts
/// inside Embree). Checked before anything reaches Embree.
inline constexpr double kMaxCoordinate = 1e4;

/// Throws InputError naming `name` unless every component of p is finite with
/// |p_i| <= kMaxCoordinate.
void require_coordinate(const char* name, const Eigen::Vector3d& p);

/// One rigid piece of an object with one material (the coffee press's glass, its base).
struct Part {
  std::string name;
  TriangleMesh mesh;  ///< in the object frame [m]
  Material material;
  /// true: rigidly attached to the object's body; false: a part that comes away when
  /// lifted by itself, e.g. a press's plunger knob or a lid resting on its beaker (a grasp
  /// on it is GraspOutcome::LoosePart, gripper.hpp).
  bool fixed = true;
};

/// An object: parts that move together.
struct Object {
  std::string name;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< object frame -> world
  std::vector<Part> parts;
  double mass = 0.2;  ///< [kg]
};

/// The table: a slab top at z = height, centred at (center_x, center_y) in x and y.
struct Table {
  double height = 0.75;     ///< [m], top surface
  double center_x = 0.0;    ///< [m]
  double center_y = 0.0;    ///< [m]
  double size_x = 1.2;      ///< [m]
  double size_y = 0.8;      ///< [m]
  double thickness = 0.03;  ///< [m]
  Material material;
};

/// Object index of the table in hits and collisions; kNothing is "no hit".
constexpr int kTable = -1;
constexpr int kNothing = -2;

/// The first surface along a ray.
struct RayHit {
  int object = kNothing;  ///< object index, kTable, or kNothing
  int part = -1;
  double distance = std::numeric_limits<double>::infinity();  ///< along the unit ray [m]
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   ///< [m], world
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< unit, world, outward face normal
  bool hit() const { return object != kNothing; }
};

/// A raw hit of the batched query the camera uses (float, as Embree computes it).
struct RawHit {
  float t;                  ///< distance along the ray [m], inf when nothing is hit
  float nx, ny, nz;         ///< geometric normal, not normalized
  std::uint32_t geometry;   ///< Embree geometry id (see part_of_geometry)
};

/// The scene. Adding objects is cheap; the Embree acceleration structure is (re)built on
/// the first query after a change.
///
/// Thread safety: queries (cast, occluded, the batches, world_mesh, commit, and a
/// camera's capture, which holds a read_scope for the whole frame) may run from several
/// threads at once; the first query after a change builds the structure under a mutex
/// while the others wait for it. Changes (add_object, set_pose) refuse to overlap
/// anything: a change while another thread queries, or a query while another thread
/// changes, throws pretouch::ConcurrentUseError (the change is not applied; the other
/// call completes unharmed).
class World {
 public:
  explicit World(Table table = Table());
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Adds an object (validated: mass > 0, every part's mesh and material) and returns its
  /// index.
  int add_object(Object object);
  /// Moves object `index` to `pose` (object frame -> world).
  void set_pose(int index, const Eigen::Isometry3d& pose);

  const Table& table() const { return table_; }
  const std::vector<Object>& objects() const { return objects_; }
  const Object& object(int index) const;
  /// The material of (object, part); object kTable gives the table's.
  const Material& material(int object, int part) const;
  /// World-space mesh of (object, part); object kTable gives the table slab.
  const TriangleMesh& world_mesh(int object, int part) const;
  /// Centre of mass of object `index` [m, world]: the volume-weighted centroid of its
  /// parts (uniform density; parts are assumed not to overlap).
  Eigen::Vector3d center_of_mass(int index) const;

  /// First surface along origin + t * direction for 0 < t <= max_distance. `direction`
  /// needs not be unit (it is normalized; distance is metric).
  RayHit cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
              double max_distance = std::numeric_limits<double>::infinity()) const;
  /// Whether anything lies strictly between a and b (a shadow ray).
  bool occluded(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  /// Batched first hits for n rays sharing one origin: directions[3 i..] (any length; t is
  /// in units of the direction's length). `coherent` hints Embree that neighbouring rays
  /// are neighbours in space (camera rays).
  void cast_batch(const float origin[3], const float* directions, std::size_t n, float t_max,
                  RawHit* out, bool coherent = true) const;
  /// Shadow rays from one point to n targets; blocked[i] = 1 when something lies between.
  void occluded_batch(const float origin[3], const float* targets, std::size_t n,
                      std::uint8_t* blocked) const;
  /// (object, part) of an Embree geometry id.
  std::pair<int, int> part_of_geometry(std::uint32_t geometry) const;

  /// Builds the acceleration structure now (queries do it lazily).
  void commit() const;

  /// Marks a query spanning several calls (a camera frame): changes refuse to run until
  /// it ends. Throws ConcurrentUseError if a change is running now.
  ReadScope read_scope() const;

 private:
  struct Embree;
  struct Sync;
  void invalidate();
  void commit_locked() const;
  Table table_;
  std::vector<Object> objects_;
  mutable std::vector<std::vector<TriangleMesh>> world_meshes_;  // [object][part]
  TriangleMesh table_mesh_;
  mutable std::vector<std::pair<int, int>> geometry_parts_;
  mutable std::unique_ptr<Embree> embree_;
  std::unique_ptr<Sync> sync_;  // busy flags and the build mutex (not movable, so on the heap)
};

}  // namespace pretouch::world
