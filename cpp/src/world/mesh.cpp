#include "pretouch/world/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "pretouch/common/check.hpp"

namespace pretouch::world {

void TriangleMesh::validate(const char* name) const {
  const std::string n(name);
  if (vertices.size() % 3 != 0)
    fail_argument((n + ".vertices").c_str(), "a flat (V, 3) array", vertices.size());
  if (triangles.size() % 3 != 0)
    fail_argument((n + ".triangles").c_str(), "a flat (T, 3) array", triangles.size());
  if (triangles.empty()) fail_argument((n + ".triangles").c_str(), "non-empty", 0);
  for (double v : vertices)
    if (!std::isfinite(v)) fail_argument((n + ".vertices").c_str(), "finite", v);
  const auto count = static_cast<std::int64_t>(vertex_count());
  for (std::int32_t i : triangles)
    if (i < 0 || i >= count)
      fail_argument((n + ".triangles").c_str(), "indices in [0, vertex count)", i);
}

void TriangleMesh::append(const TriangleMesh& other) {
  const auto offset = static_cast<std::int32_t>(vertex_count());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (std::int32_t i : other.triangles) triangles.push_back(i + offset);
}

TriangleMesh TriangleMesh::transformed(const Eigen::Isometry3d& pose) const {
  TriangleMesh out;
  out.triangles = triangles;
  out.vertices.resize(vertices.size());
  for (std::size_t i = 0; i < vertex_count(); ++i) {
    const Eigen::Vector3d p = pose * vertex(i);
    out.vertices[3 * i] = p.x();
    out.vertices[3 * i + 1] = p.y();
    out.vertices[3 * i + 2] = p.z();
  }
  return out;
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> TriangleMesh::bounds() const {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (std::size_t i = 0; i < vertex_count(); ++i) {
    lo = lo.cwiseMin(vertex(i));
    hi = hi.cwiseMax(vertex(i));
  }
  return {lo, hi};
}

namespace {
// Signed volume of each tetrahedron (origin, a, b, c) and its centroid; summing over a
// closed mesh gives the solid's volume and first moment.
void moments(const TriangleMesh& m, double& volume, Eigen::Vector3d& first) {
  volume = 0.0;
  first.setZero();
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const Eigen::Vector3d a = m.vertex(m.triangles[3 * t]);
    const Eigen::Vector3d b = m.vertex(m.triangles[3 * t + 1]);
    const Eigen::Vector3d c = m.vertex(m.triangles[3 * t + 2]);
    const double v = a.dot(b.cross(c)) / 6.0;
    volume += v;
    first += v * (a + b + c) / 4.0;
  }
}
}  // namespace

double TriangleMesh::volume() const {
  double v;
  Eigen::Vector3d f;
  moments(*this, v, f);
  return v;
}

Eigen::Vector3d TriangleMesh::centroid() const {
  double v;
  Eigen::Vector3d f;
  moments(*this, v, f);
  if (!(std::abs(v) > 0.0)) fail_argument("mesh", "a closed mesh with non-zero volume", v);
  return f / v;
}

namespace {
void add_vertex(TriangleMesh& m, double x, double y, double z) {
  m.vertices.push_back(x);
  m.vertices.push_back(y);
  m.vertices.push_back(z);
}
void add_tri(TriangleMesh& m, int a, int b, int c) {
  m.triangles.push_back(a);
  m.triangles.push_back(b);
  m.triangles.push_back(c);
}
// Quad a-b-c-d counter-clockwise seen from outside.
void add_quad(TriangleMesh& m, int a, int b, int c, int d) {
  add_tri(m, a, b, c);
  add_tri(m, a, c, d);
}
}  // namespace

TriangleMesh make_box(double sx, double sy, double sz) {
  require_positive("sx", sx);
  require_positive("sy", sy);
  require_positive("sz", sz);
  TriangleMesh m;
  const double x = sx / 2, y = sy / 2;
  // 0-3 bottom, 4-7 top, counter-clockwise seen from +z.
  add_vertex(m, -x, -y, 0);
  add_vertex(m, x, -y, 0);
  add_vertex(m, x, y, 0);
  add_vertex(m, -x, y, 0);
  add_vertex(m, -x, -y, sz);
  add_vertex(m, x, -y, sz);
  add_vertex(m, x, y, sz);
  add_vertex(m, -x, y, sz);
  add_quad(m, 0, 3, 2, 1);  // bottom, seen from -z
  add_quad(m, 4, 5, 6, 7);  // top
  add_quad(m, 0, 1, 5, 4);  // -y
  add_quad(m, 1, 2, 6, 5);  // +x
  add_quad(m, 2, 3, 7, 6);  // +y
  add_quad(m, 3, 0, 4, 7);  // -x
  return m;
}

TriangleMesh make_frustum(double r_bottom, double r_top, double height, int segments) {
  require_positive("r_bottom", r_bottom);
  require_non_negative("r_top", r_top);
  require_positive("height", height);
  if (segments < 3) fail_argument("segments", ">= 3", segments);
  TriangleMesh m;
  const bool apex = r_top == 0.0;
  for (int i = 0; i < segments; ++i) {
    const double a = 2.0 * M_PI * i / segments;
    add_vertex(m, r_bottom * std::cos(a), r_bottom * std::sin(a), 0.0);
  }
  for (int i = 0; i < segments && !apex; ++i) {
    const double a = 2.0 * M_PI * i / segments;
    add_vertex(m, r_top * std::cos(a), r_top * std::sin(a), height);
  }
  const int bottom_centre = static_cast<int>(m.vertex_count());
  add_vertex(m, 0, 0, 0);
  const int top_centre = static_cast<int>(m.vertex_count());
  add_vertex(m, 0, 0, height);
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    add_tri(m, bottom_centre, j, i);  // bottom cap, seen from -z
    if (apex) {
      add_tri(m, i, j, top_centre);
    } else {
      add_quad(m, i, j, segments + j, segments + i);
      add_tri(m, top_centre, segments + i, segments + j);
    }
  }
  return m;
}

TriangleMesh make_cylinder(double radius, double height, int segments) {
  require_positive("radius", radius);
  return make_frustum(radius, radius, height, segments);
}

TriangleMesh make_gable_box(double sx, double sy, double body_height, double gable_height,
                            double fin_height, double fin_thickness) {
  require_positive("sx", sx);
  require_positive("sy", sy);
  require_positive("body_height", body_height);
  require_positive("gable_height", gable_height);
  require_non_negative("fin_height", fin_height);
  require_non_negative("fin_thickness", fin_thickness);
  if (fin_thickness >= sx) fail_argument("fin_thickness", "< sx", fin_thickness);
  TriangleMesh m;
  const double x = sx / 2, y = sy / 2, h = body_height, r = body_height + gable_height;
  add_vertex(m, -x, -y, 0);  // 0
  add_vertex(m, x, -y, 0);   // 1
  add_vertex(m, x, y, 0);    // 2
  add_vertex(m, -x, y, 0);   // 3
  add_vertex(m, -x, -y, h);  // 4
  add_vertex(m, x, -y, h);   // 5
  add_vertex(m, x, y, h);    // 6
  add_vertex(m, -x, y, h);   // 7
  add_vertex(m, 0, -y, r);   // 8 ridge ends
  add_vertex(m, 0, y, r);    // 9
  add_quad(m, 0, 3, 2, 1);
  add_quad(m, 0, 1, 5, 4);
  add_quad(m, 1, 2, 6, 5);
  add_quad(m, 2, 3, 7, 6);
  add_quad(m, 3, 0, 4, 7);
  add_quad(m, 5, 6, 9, 8);  // +x roof slope
  add_quad(m, 7, 4, 8, 9);  // -x roof slope
  add_tri(m, 4, 5, 8);      // -y gable end
  add_tri(m, 6, 7, 9);      // +y gable end
  if (fin_height > 0.0 && fin_thickness > 0.0) {
    // The sealed fin: a thin box on the ridge, sunk into the roof so the solid is closed.
    TriangleMesh fin = make_box(fin_thickness, sy, fin_height + gable_height * 0.1);
    fin = fin.transformed(Eigen::Isometry3d(Eigen::Translation3d(0, 0, r - gable_height * 0.1)));
    m.append(fin);
  }
  return m;
}

TriangleMesh make_studded_brick(double sx, double sy, double sz, int nx, int ny,
                                double stud_radius, double stud_height, int segments) {
  if (nx < 1) fail_argument("nx", ">= 1", nx);
  if (ny < 1) fail_argument("ny", ">= 1", ny);
  require_positive("stud_radius", stud_radius);
  require_positive("stud_height", stud_height);
  TriangleMesh m = make_box(sx, sy, sz);
  const double px = sx / nx, py = sy / ny;
  if (2 * stud_radius >= std::min(px, py))
    fail_argument("stud_radius", "< half the stud pitch", stud_radius);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      TriangleMesh stud = make_cylinder(stud_radius, stud_height, segments);
      const double cx = -sx / 2 + px * (i + 0.5), cy = -sy / 2 + py * (j + 0.5);
      m.append(stud.transformed(Eigen::Isometry3d(Eigen::Translation3d(cx, cy, sz))));
    }
  return m;
}

}  // namespace pretouch::world
