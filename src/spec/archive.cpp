#include "multilift/spec/archive.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "multilift/geometry/so3.hpp"
#include "multilift/spec/format.hpp"

namespace multilift {

void seed_field(Archive& a, const Field& f, std::uint64_t& seed) {
  // Read through a double, the archives' number; kept in the spec as the integer.
  double number = static_cast<double>(seed);
  a.number(f, number, Bound::non_negative);
  a.check([&seed, &number, key = f.key] {
    if (number != std::floor(number) || number > 9007199254740992.0)
      throw SpecError(key, "must be a whole number from 0 to 2^53, found " + shortest(number));
    seed = static_cast<std::uint64_t>(number);
  });
}

SpecError::SpecError(std::string key, const std::string& message)
    : std::invalid_argument(key.empty() ? message : key + ": " + message),
      key_(std::move(key)),
      message_(message) {}

SpecError SpecError::found(std::string key, const std::string& message) {
  SpecError e(std::move(key), message);
  e.ends_in_value_ = true;
  return e;
}

namespace {

// Unit vectors and rotations are accepted within this, then normalised exactly.
constexpr double unit_tolerance = 1e-9;
constexpr double symmetry_tolerance = 1e-12;

void check_unit(Vec3& v, const std::string& symbol) {
  const double deviation = v.norm() - 1.0;
  if (!(std::abs(deviation) <= unit_tolerance))
    throw SpecError("", "must be a unit vector (within 1e-9), but |" + symbol +
                            "| - 1 = " + sci_text(deviation) + " for " + vector_text(v));
  // A vector already unit to rounding (as normalising makes it, or the angles of the
  // paper give it) is kept as it is, so that a resolved scenario reads back exactly.
  if (std::abs(deviation) > 2.0 * std::numeric_limits<double>::epsilon()) v.normalize();
}

}  // namespace

namespace rule {

VectorRule unit_vector(const char* symbol) {
  VectorRule r;
  r.kind = "unit vector";
  r.type = r.entry = "unit [x, y, z]";
  r.expected = "(a unit vector)";
  r.entries = "unit vectors " + std::string(symbol) + " [x, y, z]";
  r.one = "a unit vector [x, y, z]";
  r.check = [s = std::string(symbol)](Vec3& v) { check_unit(v, s); };
  return r;
}

VectorRule direction(const char* symbol) {
  VectorRule r = unit_vector(symbol);
  r.kind = "direction";
  r.type = "unit [x, y, z] or {theta, phi}";
  r.entry = "direction";
  r.entries =
      "unit vectors " + std::string(symbol) + " or {theta: DEG, phi: DEG} (see link_direction)";
  r.angles = true;
  return r;
}

NumberRule mass() {
  return NumberRule(Bound::positive, [](double& m) {
    if (!(m >= min_mass && m <= max_mass))
      throw SpecError("", "must be a mass from 1e-9 to 1e9 kg (the physical range, "
                          "docs/hardening.md), found " + number_text(m));
  });
}

NumberRule gain() {
  return NumberRule(Bound::positive, [](double& k) {
    if (!(k <= max_gain))
      throw SpecError("",
                      "must be a gain of at most 1e15 (the physical range, "
                      "docs/hardening.md), found " +
                          number_text(k));
  });
}

NumberRule epsilon() {
  return NumberRule(Bound::positive, [](double& e) {
    if (!(e >= min_epsilon && e <= max_epsilon))
      throw SpecError("",
                      "must be from 1e-6 to 1e6 (the physical range, docs/hardening.md), "
                      "found " +
                          number_text(e));
  });
}

NumberRule length() {
  return NumberRule(Bound::positive, [](double& l) {
    if (!(l >= min_length && l <= max_length))
      throw SpecError("",
                      "must be a length from 1e-9 to 1e9 m (the physical range, "
                      "docs/hardening.md), found " +
                          number_text(l));
  });
}

VectorRule place() {
  VectorRule r;
  r.check = [](Vec3& v) {
    if (!(v.cwiseAbs().maxCoeff() <= max_length))
      throw SpecError("",
                      "must lie within 1e9 m of the origin in each coordinate (the "
                      "physical range, docs/hardening.md), found " +
                          vector_text(v));
  };
  return r;
}

NumberRule gravity() {
  return NumberRule(Bound::any, [](double& g) {
    if (!(std::abs(g) <= max_gravity))
      throw SpecError("",
                      "must be at most 1e6 m/s² in size (the physical range, "
                      "docs/hardening.md), found " +
                          number_text(g));
  });
}

MatrixRule inertia() {
  MatrixRule r;
  r.kind = "inertia";
  r.type = "[3 numbers] or 3 rows of 3";
  r.diagonal = true;
  r.check = [](Mat3& J) {
    const double scale = J.cwiseAbs().maxCoeff();
    const Mat3 asymmetry = (J - J.transpose()).cwiseAbs();
    if (asymmetry.maxCoeff() > symmetry_tolerance * scale) {
      int ri = 0, ci = 0;
      asymmetry.maxCoeff(&ri, &ci);
      throw SpecError("", "must be symmetric, but entry (" + std::to_string(ri + 1) + "," +
                              std::to_string(ci + 1) + ") = " + number_text(J(ri, ci)) +
                              " differs from (" + std::to_string(ci + 1) + "," +
                              std::to_string(ri + 1) + ") = " + number_text(J(ci, ri)));
    }
    J = 0.5 * (J + J.transpose());
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(J, Eigen::EigenvaluesOnly);
    const double lambda_min = eig.eigenvalues()(0);
    if (!(lambda_min > 0.0))
      throw SpecError("", "must be positive-definite, but its smallest eigenvalue is " +
                              number_text(lambda_min) + " kg m² (eigenvalues " +
                              vector_text(eig.eigenvalues()) + ")");
    const double lambda_max = eig.eigenvalues()(2);
    if (!(lambda_min >= min_inertia && lambda_max <= max_inertia))
      throw SpecError("", "must have its eigenvalues from 1e-15 to 1e15 kg m² (the physical "
                          "range, docs/hardening.md), but they are " +
                              vector_text(eig.eigenvalues()));
    // A body's principal moments J_1 = ∫(y² + z²) dm, ...: any one is at most the sum of
    // the other two, with equality for a flat body. Beyond rounding, no mass makes it.
    const double others = eig.eigenvalues()(0) + eig.eigenvalues()(1);
    if (!(lambda_max <= others * (1.0 + 1e-9)))
      throw SpecError("", "is no body's inertia: its largest principal moment, " +
                              number_text(lambda_max) +
                              " kg m², exceeds the sum of the other two, " + number_text(others) +
                              " kg m² (eigenvalues " + vector_text(eig.eigenvalues()) +
                              "; a flat body has equality)");
  };
  return r;
}

MatrixRule rotation() {
  MatrixRule r;
  r.kind = "rotation";
  r.check = [](Mat3& R) {
    const double orth = orthogonality_error(R);
    if (!(orth <= unit_tolerance))
      throw SpecError(
          "", "must be a rotation matrix, but its rows are not orthonormal: ||RᵀR - I|| = " +
                  sci_text(orth));
    if (!(R.determinant() > 0.0))
      throw SpecError("", "must be a rotation matrix, but det R = " + number_text(R.determinant()) +
                              " (a reflection, not a rotation)");
    R = reorthonormalize(R);
  };
  return r;
}

}  // namespace rule

SectionList timed_directions_list(std::vector<TimedDirections>& timed, std::size_t n,
                                  const char* symbol) {
  SectionList list = section_list(timed, [n, symbol](TimedDirections& e, Archive& a) {
    a.number({.key = "time", .doc = "when the formation is reached", .unit = "s", .required = true},
             e.time, Bound::non_negative);
    a.vectors({.key = "directions",
               .doc = "the formation then, one direction per vehicle",
               .required = true},
              e.directions, per_vehicle(n), rule::direction(symbol));
  });
  list.entries = "formations {time, directions}";
  list.entry_doc = "a map {time: S, directions: [...]}";
  list.min_size = 1;
  list.too_few = "needs at least one formation";
  return list;
}

void timed_directions(Archive& a, const Field& f, std::vector<Vec3>& v,
                      std::vector<TimedDirections>& timed, std::size_t n, const char* symbol) {
  bool listed = !timed.empty();
  a.plain_or_sections(
      f, [&](Archive& plain) { plain.vectors(f, v, per_vehicle(n), rule::direction(symbol)); },
      timed_directions_list(timed, n, symbol), "time", listed);
  // What was read: the directions alone, or the formations and the first of them.
  a.defaults([&] {
    if (!listed)
      timed.clear();
    else if (!timed.empty())
      v = timed.front().directions;
  });
}

}  // namespace multilift
