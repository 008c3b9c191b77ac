#pragma once
// The state space as a product of factors (docs/model.md, "State space"). A factor is
// a manifold with a Lie group acting on it: it knows the group action, the bracket of
// its algebra, how the model's vector field becomes an algebra element or a time
// derivative of its coordinates, its finiteness check and its projection. The
// integrators are written once over the product, so a new kind of state (a payload
// attitude, rotor speeds, a slack cable) is a new factor and leaves them untouched.
//
// The paper's system is R⁶ (load: y, ẏ) × (TS²)ⁿ (links: q_i, ω_i) × SO(3)ⁿ (R_i) ×
// (R³)ⁿ (Ω_i), stored in that order; further blocks may follow.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace multilift {

class Factor {
 public:
  virtual ~Factor() = default;
  virtual std::string name() const = 0;  // "R^6", "TS^2", "SO(3)"
  // Numbers per element: its coordinates (an embedding) and its algebra element.
  virtual std::size_t coordinates() const = 0;
  virtual std::size_t algebra() const = 0;
  virtual bool abelian() const = 0;
  // The model's vector field is written into a buffer laid out as the algebra: for each
  // element, field() numbers at field_offset() within its slot (the link's ω̇, the
  // attitude's Ω). complete_algebra() then turns the slot into the algebra element ξ
  // of the field at x, in place; factors whose field is already ξ need nothing.
  virtual std::size_t field() const = 0;
  virtual std::size_t field_offset() const { return 0; }
  virtual bool completes_algebra() const { return false; }
  virtual void complete_algebra(std::size_t count, const double* x, double* xi) const {
    (void)count, (void)x, (void)xi;
  }

  // Each method works on `count` consecutive elements, so that an integrator makes one
  // call per factor block and stage.
  // The default point: zeros, q = e3, R = I.
  virtual void initial(std::size_t count, double* x) const = 0;
  // x = exp(ξ)·x0. x and x0 must not overlap.
  virtual void act(std::size_t count, const double* xi, const double* x0, double* x) const = 0;
  // u += s [a, b]; nothing for an abelian group.
  virtual void add_bracket(std::size_t count, double s, const double* a, const double* b,
                           double* u) const = 0;
  // The time derivative of the coordinates, from the field values (in their slots of an
  // algebra-laid-out buffer `f`).
  virtual void to_derivative(std::size_t count, const double* x, const double* f,
                             double* dx) const = 0;
  // Back onto the manifold after a step in the embedding coordinates.
  virtual void project(std::size_t count, double* x) const = 0;
  // True if every coordinate is finite. A non-finite number survives a sum, so one
  // sum per block flags it without a branch per coordinate.
  virtual bool finite(std::size_t count, const double* x) const;
};

// Rⁿ translated by its own elements (the load's position and velocity, body rates).
std::shared_ptr<const Factor> euclidean_factor(std::size_t dimension);
// TS² acted on by SE(3): (q, ω) ↦ (A q, A ω + a × A q) keeps |q| = 1 and q·ω = 0; the
// field is ω̇ (in the second half of the slot) and the algebra element (ω, q × ω̇).
std::shared_ptr<const Factor> sphere_tangent_factor();
// SO(3) acted on from the right, R ↦ R exp(θ̂); the field is the body rate Ω.
std::shared_ptr<const Factor> rotation_factor();

// A named part of an element, as users see it ("q": 3 numbers at offset 0 of a link).
// A 3×3 part is stored column by column.
struct Part {
  std::string name;
  std::size_t rows, cols, offset;
};

// `count` elements of one factor, at offsets into the coordinates and the algebra.
struct FactorBlock {
  std::string name;  // "load", "links", "attitudes", "body rates"
  std::shared_ptr<const Factor> factor;
  std::size_t count = 1;
  bool per_vehicle = false;  // one element per vehicle, in vehicle order
  std::vector<Part> parts;
  std::size_t x = 0, a = 0;  // offsets of the first element
};

class StateSpace {
 public:
  // The paper's state space for n ≥ 0 vehicles.
  static std::shared_ptr<const StateSpace> standard(std::size_t n);

  std::size_t n() const { return n_; }
  const std::vector<FactorBlock>& blocks() const { return blocks_; }
  std::size_t coordinates() const { return nx_; }
  std::size_t algebra() const { return na_; }

  // Appends a block after those present (offsets are filled in).
  void add(FactorBlock b);

  // Offsets of the paper's blocks in the coordinates and the algebra.
  static constexpr std::size_t load_x = 0;
  std::size_t links_x() const { return 6; }
  std::size_t attitudes_x() const { return 6 + 6 * n_; }
  std::size_t body_rates_x() const { return 6 + 15 * n_; }
  static constexpr std::size_t load_a = 0;
  std::size_t links_a() const { return 6; }
  std::size_t attitudes_a() const { return 6 + 6 * n_; }
  std::size_t body_rates_a() const { return 6 + 9 * n_; }

 private:
  explicit StateSpace(std::size_t n) : n_(n) {}
  std::size_t n_;
  std::vector<FactorBlock> blocks_;
  std::size_t nx_ = 0, na_ = 0;
};

}  // namespace multilift
