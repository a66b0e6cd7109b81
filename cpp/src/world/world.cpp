#include "pretouch/world/world.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>

#include "embree_compat.hpp"
#include "pretouch/common/check.hpp"

namespace pretouch::world {

// Owns the Embree device and scene; one triangle geometry per part and one for the table.
struct World::Embree {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  Embree() {
    // One build thread: the core is single-threaded by design (benchmarks are per core) and
    // the machines running the tests are shared.
    device = rtcNewDevice("threads=1");
    if (!device) throw std::runtime_error("Embree: rtcNewDevice failed");
  }
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
  void add(const TriangleMesh& m) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), m.vertex_count()));
    for (std::size_t i = 0; i < m.vertices.size(); ++i) v[i] = static_cast<float>(m.vertices[i]);
    auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), m.triangle_count()));
    for (std::size_t i = 0; i < m.triangles.size(); ++i) t[i] = static_cast<unsigned>(m.triangles[i]);
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);  // ids are assigned 0, 1, 2, ... in attach order
    rtcReleaseGeometry(g);
  }
};

void require_coordinate(const char* name, const Eigen::Vector3d& p) {
  for (int i = 0; i < 3; ++i)
    if (!(std::abs(p[i]) <= kMaxCoordinate)) {
      std::ostringstream rule, got;
      rule << "finite with every |coordinate| <= " << kMaxCoordinate << " m";
      got << "[" << p.x() << ", " << p.y() << ", " << p.z() << "]";
      fail_argument(name, rule.str().c_str(), got.str());
    }
}

namespace {
void require_extent(const char* name, double v) {
  if (!(std::isfinite(v) && v > 0.0 && v <= 2.0 * kMaxCoordinate)) {
    std::ostringstream rule;
    rule << "finite, > 0 and <= " << 2.0 * kMaxCoordinate << " m";
    fail_argument(name, rule.str().c_str(), v);
  }
}
}  // namespace

// The busy flags and the build mutex; a struct on the heap so World stays movable.
struct World::Sync {
  ReadWriteBusy busy;
  std::mutex build;
  std::atomic<bool> dirty{true};
};

World::World(Table table) : table_(std::move(table)), sync_(std::make_unique<Sync>()) {
  require_coordinate("table (center_x, center_y, height)",
                     Eigen::Vector3d(table_.center_x, table_.center_y, table_.height));
  require_extent("table.size_x", table_.size_x);
  require_extent("table.size_y", table_.size_y);
  require_extent("table.thickness", table_.thickness);
  table_.material.validate("table.material");
  table_mesh_ = make_box(table_.size_x, table_.size_y, table_.thickness)
                    .transformed(Eigen::Isometry3d(Eigen::Translation3d(
                        table_.center_x, table_.center_y, table_.height - table_.thickness)));
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

int World::add_object(Object object) {
  WriteScope scope(sync_->busy, "World");
  const std::string where = "objects[" + std::to_string(objects_.size()) + "]";
  require_positive((where + ".mass").c_str(), object.mass);
  if (object.parts.empty()) fail_argument((where + ".parts").c_str(), "non-empty", 0);
  if (!object.pose.matrix().allFinite()) fail_argument((where + ".pose").c_str(), "finite", "non-finite");
  for (std::size_t p = 0; p < object.parts.size(); ++p) {
    const std::string pw = where + ".parts[" + std::to_string(p) + "]";
    object.parts[p].mesh.validate((pw + ".mesh").c_str());
    object.parts[p].material.validate((pw + ".material").c_str());
    // Every vertex where it will be, inside the stated range (Embree works in float).
    const TriangleMesh& m = object.parts[p].mesh;
    for (std::size_t v = 0; v < m.vertex_count(); ++v)
      require_coordinate((pw + ".mesh vertex " + std::to_string(v) + " in the world").c_str(),
                         object.pose * m.vertex(v));
  }
  objects_.push_back(std::move(object));
  invalidate();
  return static_cast<int>(objects_.size()) - 1;
}

void World::set_pose(int index, const Eigen::Isometry3d& pose) {
  WriteScope scope(sync_->busy, "World");
  if (index < 0 || index >= static_cast<int>(objects_.size()))
    fail_argument("index", "a valid object index", index);
  if (!pose.matrix().allFinite()) fail_argument("pose", "finite", "non-finite");
  for (const Part& part : objects_[static_cast<std::size_t>(index)].parts)
    for (std::size_t v = 0; v < part.mesh.vertex_count(); ++v)
      require_coordinate("pose (a vertex of the moved object in the world)", pose * part.mesh.vertex(v));
  objects_[static_cast<std::size_t>(index)].pose = pose;
  invalidate();
}

void World::invalidate() { sync_->dirty.store(true); }

ReadScope World::read_scope() const { return ReadScope(sync_->busy, "World"); }

const Object& World::object(int index) const {
  if (index < 0 || index >= static_cast<int>(objects_.size()))
    fail_argument("object", "a valid object index", index);
  return objects_[static_cast<std::size_t>(index)];
}

const Material& World::material(int obj, int part) const {
  if (obj == kTable) return table_.material;
  const Object& o = object(obj);
  if (part < 0 || part >= static_cast<int>(o.parts.size())) fail_argument("part", "a valid part index", part);
  return o.parts[static_cast<std::size_t>(part)].material;
}

const TriangleMesh& World::world_mesh(int obj, int part) const {
  if (obj == kTable) return table_mesh_;
  ReadScope scope(sync_->busy, "World");
  commit_locked();
  const Object& o = object(obj);
  if (part < 0 || part >= static_cast<int>(o.parts.size())) fail_argument("part", "a valid part index", part);
  return world_meshes_[static_cast<std::size_t>(obj)][static_cast<std::size_t>(part)];
}

Eigen::Vector3d World::center_of_mass(int index) const {
  const Object& o = object(index);
  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  for (const Part& p : o.parts) {
    const double v = std::abs(p.mesh.volume());
    if (v > 0.0) {
      volume += v;
      first += v * p.mesh.centroid();
    }
  }
  if (!(volume > 0.0)) fail_argument("object", "made of closed parts with volume", o.name);
  return o.pose * (first / volume);
}

void World::commit() const {
  ReadScope scope(sync_->busy, "World");
  commit_locked();
}

void World::commit_locked() const {
  // Double-checked: the common case (built, unchanged) takes no lock. Changes cannot run
  // during a query (the caller holds a read scope), so only queries race here.
  if (!sync_->dirty.load()) return;
  std::lock_guard<std::mutex> lock(sync_->build);
  if (!sync_->dirty.load()) return;
  if (!embree_) embree_ = std::make_unique<Embree>();
  if (embree_->scene) rtcReleaseScene(embree_->scene);
  embree_->scene = rtcNewScene(embree_->device);
  rtcSetSceneBuildQuality(embree_->scene, RTC_BUILD_QUALITY_HIGH);
  world_meshes_.assign(objects_.size(), {});
  geometry_parts_.clear();
  embree_->add(table_mesh_);
  geometry_parts_.emplace_back(kTable, 0);
  for (std::size_t o = 0; o < objects_.size(); ++o)
    for (std::size_t p = 0; p < objects_[o].parts.size(); ++p) {
      world_meshes_[o].push_back(objects_[o].parts[p].mesh.transformed(objects_[o].pose));
      embree_->add(world_meshes_[o].back());
      geometry_parts_.emplace_back(static_cast<int>(o), static_cast<int>(p));
    }
  rtcCommitScene(embree_->scene);
  if (rtcGetDeviceError(embree_->device) != RTC_ERROR_NONE)
    throw std::runtime_error("Embree: building the scene failed");
  sync_->dirty.store(false);
}

std::pair<int, int> World::part_of_geometry(std::uint32_t geometry) const {
  if (geometry >= geometry_parts_.size()) return {kNothing, -1};
  return geometry_parts_[geometry];
}

namespace {
void init_ray(RTCRay& r, const float o[3], const float d[3], float tnear, float tfar) {
  r.org_x = o[0];
  r.org_y = o[1];
  r.org_z = o[2];
  r.dir_x = d[0];
  r.dir_y = d[1];
  r.dir_z = d[2];
  r.tnear = tnear;
  r.tfar = tfar;
  r.time = 0.0f;
  r.mask = 0xFFFFFFFFu;  // Embree 4 masks rays by default; let every ray see everything
  r.id = 0;
  r.flags = 0;
}
}  // namespace

RayHit World::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                   double max_distance) const {
  require_coordinate("origin", origin);
  const double len = direction.norm();
  if (!(std::isfinite(len) && len > 0.0)) fail_argument("direction", "finite and non-zero", len);
  if (!(max_distance > 0.0)) fail_argument("max_distance", "> 0", max_distance);
  ReadScope scope(sync_->busy, "World");
  commit_locked();
  const Eigen::Vector3d d = direction / len;
  const float o[3] = {float(origin.x()), float(origin.y()), float(origin.z())};
  const float df[3] = {float(d.x()), float(d.y()), float(d.z())};
  RTCRayHit rh;
  init_ray(rh.ray, o, df, 0.0f,
           std::isfinite(max_distance) ? float(max_distance) : std::numeric_limits<float>::infinity());
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  embree::intersect1(embree_->scene, rh, false);
  RayHit out;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return out;
  std::tie(out.object, out.part) = part_of_geometry(rh.hit.geomID);
  out.distance = rh.ray.tfar;
  out.point = origin + out.distance * d;
  // Embree's Ng for counter-clockwise triangles (a, b, c) is (b - a) x (c - a)... in a
  // left- or right-handed sense depending on version; recompute from our own mesh so the
  // sign is certain (outward for outward-wound meshes).
  const TriangleMesh& m = out.object == kTable ? table_mesh_ : world_meshes_[std::size_t(out.object)][std::size_t(out.part)];
  const std::size_t t = rh.hit.primID;
  const Eigen::Vector3d a = m.vertex(m.triangles[3 * t]), b = m.vertex(m.triangles[3 * t + 1]),
                        c = m.vertex(m.triangles[3 * t + 2]);
  out.normal = (b - a).cross(c - a).normalized();
  return out;
}

bool World::occluded(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  require_coordinate("a", a);
  require_coordinate("b", b);
  ReadScope scope(sync_->busy, "World");
  commit_locked();
  const Eigen::Vector3d d = b - a;
  const double len = d.norm();
  if (!(len > 0.0)) return false;
  const float o[3] = {float(a.x()), float(a.y()), float(a.z())};
  const float df[3] = {float(d.x() / len), float(d.y() / len), float(d.z() / len)};
  RTCRay r;
  // Skip 0.1 mm at each end so that a segment between two surface points does not hit
  // its own end surfaces.
  init_ray(r, o, df, 1e-4f, float(len) - 1e-4f);
  embree::occluded1(embree_->scene, r);
  return r.tfar < 0.0f;  // Embree sets tfar to -inf on occlusion
}

void World::cast_batch(const float origin[3], const float* directions, std::size_t n, float t_max,
                       RawHit* out, bool coherent) const {
  require_coordinate("origin", Eigen::Vector3d(origin[0], origin[1], origin[2]));
  if (!(t_max > 0.0)) fail_argument("t_max", "> 0", t_max);
  ReadScope scope(sync_->busy, "World");
  commit_locked();
  // Packets of 8 neighbouring rays: Embree traverses them together with SIMD, which for
  // coherent camera rays is about twice the single-ray rate.
  alignas(32) RTCRayHit8 rh;
  alignas(32) int valid[8];
  for (std::size_t base = 0; base < n; base += 8) {
    const std::size_t m = std::min<std::size_t>(8, n - base);
    for (std::size_t k = 0; k < 8; ++k) {
      valid[k] = k < m ? -1 : 0;
      const float* d = directions + 3 * (base + (k < m ? k : 0));
      rh.ray.org_x[k] = origin[0];
      rh.ray.org_y[k] = origin[1];
      rh.ray.org_z[k] = origin[2];
      rh.ray.dir_x[k] = d[0];
      rh.ray.dir_y[k] = d[1];
      rh.ray.dir_z[k] = d[2];
      rh.ray.tnear[k] = 0.0f;
      rh.ray.tfar[k] = t_max;
      rh.ray.time[k] = 0.0f;
      rh.ray.mask[k] = 0xFFFFFFFFu;
      rh.ray.id[k] = 0;
      rh.ray.flags[k] = 0;
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    embree::intersect8(valid, embree_->scene, rh, coherent);
    for (std::size_t k = 0; k < m; ++k) {
      RawHit& h = out[base + k];
      if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
        h.t = std::numeric_limits<float>::infinity();
        h.nx = h.ny = h.nz = 0.0f;
        h.geometry = RTC_INVALID_GEOMETRY_ID;
      } else {
        h.t = rh.ray.tfar[k];
        h.nx = rh.hit.Ng_x[k];
        h.ny = rh.hit.Ng_y[k];
        h.nz = rh.hit.Ng_z[k];
        h.geometry = rh.hit.geomID[k];
      }
    }
  }
}

void World::occluded_batch(const float origin[3], const float* targets, std::size_t n,
                           std::uint8_t* blocked) const {
  require_coordinate("origin", Eigen::Vector3d(origin[0], origin[1], origin[2]));
  ReadScope scope(sync_->busy, "World");
  commit_locked();
  alignas(32) RTCRay8 r;
  alignas(32) int valid[8];
  for (std::size_t base = 0; base < n; base += 8) {
    const std::size_t m = std::min<std::size_t>(8, n - base);
    for (std::size_t k = 0; k < 8; ++k) {
      valid[k] = 0;
      if (k >= m) continue;
      const float* t = targets + 3 * (base + k);
      const float d[3] = {t[0] - origin[0], t[1] - origin[1], t[2] - origin[2]};
      const float len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      blocked[base + k] = 0;
      if (!(len > 2e-4f)) continue;  // target at the origin: nothing can lie between
      valid[k] = -1;
      r.org_x[k] = origin[0];
      r.org_y[k] = origin[1];
      r.org_z[k] = origin[2];
      r.dir_x[k] = d[0] / len;
      r.dir_y[k] = d[1] / len;
      r.dir_z[k] = d[2] / len;
      r.tnear[k] = 1e-4f;
      r.tfar[k] = len - 1e-4f;
      r.time[k] = 0.0f;
      r.mask[k] = 0xFFFFFFFFu;
      r.id[k] = 0;
      r.flags[k] = 0;
    }
    embree::occluded8(valid, embree_->scene, r);
    for (std::size_t k = 0; k < m; ++k)
      if (valid[k]) blocked[base + k] = r.tfar[k] < 0.0f ? 1 : 0;
  }
}

}  // namespace pretouch::world
