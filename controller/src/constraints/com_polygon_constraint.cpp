#include "odilab/controller/constraints/com_polygon_constraint.hpp"

#include <algorithm>
#include <cmath>

#include "constraint_support.hpp"
#include "odilab/core/error.hpp"

namespace odilab::controller {

namespace {

std::string vertex_text(const std::vector<Eigen::Vector2d>& vertices, std::size_t i) {
  return "vertex " + std::to_string(i) + " (" + core::format_number(vertices[i].x()) + ", " +
         core::format_number(vertices[i].y()) + ")";
}

/// Throws InvalidInput("polygon") unless the vertices are >= 3 finite points of a strictly
/// convex counter-clockwise polygon: every vertex strictly left of every edge it is not on
/// (which also rules out clockwise order, repeated vertices, collinear triples and polygons
/// that wind more than once).
void check_polygon(const std::vector<Eigen::Vector2d>& vertices) {
  const std::size_t n = vertices.size();
  if (n < 3) {
    throw core::InvalidInput("polygon", std::to_string(n) + " vertices", ">= 3 vertices");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!vertices[i].allFinite()) {
      throw core::InvalidInput("polygon", vertex_text(vertices, i), "finite vertices");
    }
  }
  double scale = 0;
  for (std::size_t i = 0; i < n; ++i) {
    scale = std::max(scale, (vertices[(i + 1) % n] - vertices[i]).norm());
  }
  const double tolerance = 1e-12 * scale * scale;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = vertices[i];
    const Eigen::Vector2d e = vertices[(i + 1) % n] - a;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i || j == (i + 1) % n) {
        continue;
      }
      const Eigen::Vector2d w = vertices[j] - a;
      const double cross = e.x() * w.y() - e.y() * w.x();
      if (!(cross > tolerance)) {
        throw core::InvalidInput(
            "polygon", vertex_text(vertices, j) + " not strictly left of edge " + std::to_string(i),
            "a strictly convex polygon with its vertices counter-clockwise");
      }
    }
  }
}

}  // namespace

ComPolygonConstraint::ComPolygonConstraint(const core::RobotModel& model,
                                           std::vector<Eigen::Vector2d> vertices,
                                           BoundFunction margin, std::string name)
    : Constraint(std::move(name)), margin_(std::move(margin)), com_jacobian_(3, model.nv()) {
  check_polygon(vertices);
  if (!margin_) {
    throw core::InvalidInput("margin", "an empty function", "a bound function");
  }
  vertices_ = std::move(vertices);
}

void ComPolygonConstraint::set_polygon(std::vector<Eigen::Vector2d> vertices) {
  if (vertices.size() != vertices_.size()) {
    throw core::InvalidInput("polygon", std::to_string(vertices.size()) + " vertices",
                             std::to_string(vertices_.size()) + " vertices (as constructed)");
  }
  check_polygon(vertices);
  vertices_ = std::move(vertices);
}

std::string ComPolygonConstraint::row_name(int i) const {
  return "edge" + std::to_string(detail::row_index(i, vertices_.size()));
}

void ComPolygonConstraint::evaluate(const core::RobotModel& model, double t_s,
                                    std::span<RowEvaluation> rows) {
  detail::check_rows(rows, size(), model.nv());
  const Eigen::Vector3d c = model.com();
  model.com_jacobian(com_jacobian_);
  const Eigen::Vector3d drift = model.com_jacobian_drift();
  const Eigen::VectorXd& v = model.v();
  const BoundSignal margin = margin_(t_s);
  const std::size_t n = vertices_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = vertices_[i];
    const Eigen::Vector2d e = (vertices_[(i + 1) % n] - p).normalized();
    const Eigen::Vector2d normal(-e.y(), e.x());  // inward for a counter-clockwise polygon
    RowEvaluation& out = rows[i];
    // eq. 7: s = n_i' (c_xy - p_i) >= margin(t), J_s = n_i' Jc_xy, Jdot_s v = n_i' (Jcdot v)_xy.
    out.value = normal.dot(c.head<2>() - p);
    out.jacobian.noalias() = normal.transpose() * com_jacobian_.topRows<2>();
    out.rate = out.jacobian.dot(v);
    out.drift = normal.dot(drift.head<2>());
    out.bound = margin;
  }
}

}  // namespace odilab::controller
