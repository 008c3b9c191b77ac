#pragma once
// The state space as a product of factors (docs/model.md, "State space"). A factor is
// a manifold with a Lie group acting on it: it knows the group action, the bracket of
// its algebra, how the model's vector field becomes an algebra element or a time
// derivative of its coordinates, its finiteness check and its projection. The
// integrators are written once over the product, so a new kind of state (a payload
// attitude, rotor speeds, a slack cable) is a new factor and leaves them untouched.
//
// The paper's system is R⁶ (the load: y, ẏ) × (TS² × SO(3) × R³)ⁿ (each vehicle: its link
// q_i, ω_i, its attitude R_i and its body rate Ω_i, side by side), stored in that order;
// further blocks may follow.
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
  // The model's vector field is written into a buffer laid out as the algebra, each
  // element's slot holding what its factor documents (Rⁿ: the time derivative; TS²: ω̇
  // in the second half; SO(3): the body rate Ω). complete_algebra() then turns the slot
  // into the algebra element ξ of the field at x, in place; factors whose field is
  // already ξ need nothing.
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
  // How far element i of the block at x is from the manifold (| |q| - 1 |, the largest
  // entry of RᵀR - I; 0 for Rⁿ): a state set by hand is judged by it (Simulator).
  virtual double off_manifold(std::size_t i, const double* x) const {
    (void)i, (void)x;
    return 0.0;
  }
  // True if every coordinate is finite (without a branch per coordinate).
  virtual bool finite(std::size_t count, const double* x) const;
};

// Rⁿ translated by its own elements (the load's position and velocity, body rates).
std::shared_ptr<const Factor> euclidean_factor(std::size_t dimension);
// TS² acted on by SE(3): (q, ω) ↦ (A q, A ω + a × A q) keeps |q| = 1 and q·ω = 0; the
// field is ω̇ (in the second half of the slot) and the algebra element (ω, q × ω̇).
std::shared_ptr<const Factor> sphere_tangent_factor();
// SO(3) acted on from the right, R ↦ R exp(θ̂); the field is the body rate Ω.
std::shared_ptr<const Factor> rotation_factor();
// A vehicle: TS² × SO(3) × R³ side by side in one element, coordinates (q, ω, R, Ω) and
// algebra (w, r, θ, Ω̇ slot), the three factors above in one loop.
std::shared_ptr<const Factor> vehicle_factor();
// A rigid-body load's rotation: SO(3) × R³ in one element, coordinates (R_0, Ω_0) and
// algebra (θ, Ω̇_0 slot); the field is (Ω_0, Ω̇_0) (docs/model.md §15).
std::shared_ptr<const Factor> rigid_body_factor();

// A named part of an element, as users see it ("q": 3 numbers at offset 0 of a link).
// A 3×3 part is stored column by column.
struct Part {
  std::string name;
  std::size_t rows, cols, offset;
};

// `count` elements of one factor, at offsets into the coordinates and the algebra.
struct FactorBlock {
  std::string name;  // "load", "vehicles", "rotors"
  std::shared_ptr<const Factor> factor;
  std::size_t count = 1;
  // One element per vehicle (all of them, or some: `vehicles`), or one for the whole
  // system (the load).
  bool per_vehicle = false;
  std::vector<std::size_t> vehicles;  // per vehicle: the vehicle (from 0) of each element
  std::vector<Part> parts;
  std::size_t x = 0, a = 0;  // offsets of the first element
  // Discrete modes of each element (a cable's "slack"), kept apart from the coordinates
  // (State::modes()): integrators never change them, the hybrid step switches them
  // (docs/architecture.md, "Links"). Their first is at `m` in State::modes().
  std::vector<std::string> modes;
  std::size_t m = 0;
  // A block of the controller's own states (a law's integral terms, docs/model.md §17),
  // not of the model: the model's field leaves its slots to the closed loop, which
  // integrates them with the plant (ClosedLoop). Such blocks come last, after the model's.
  bool controller = false;
};

class StateSpace {
 public:
  // The paper's state space for n ≥ 0 vehicles (more blocks may be added to it).
  static std::shared_ptr<StateSpace> standard(std::size_t n);

  std::size_t n() const { return n_; }
  const std::vector<FactorBlock>& blocks() const { return blocks_; }
  std::size_t coordinates() const { return nx_; }
  std::size_t algebra() const { return na_; }
  std::size_t modes() const { return nm_; }

  // Appends a block after those present (offsets are filled in).
  void add(FactorBlock b);

  // Where a rigid-body load's attitude R_0 and body rate Ω_0 are (the block named
  // "payload", docs/model.md §15): in the coordinates (R_0 at payload_x(), column by
  // column, Ω_0 9 after it) and in the algebra (θ at payload_a(), Ω̇_0 3 after it); npos
  // for a point load.
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
  bool rigid_body() const { return payload_x_ != npos; }
  std::size_t payload_x() const { return payload_x_; }
  std::size_t payload_a() const { return payload_a_; }

  // Where the controller's states begin (the first block with `controller`, the rest of
  // the state after it) in the coordinates and in the algebra, which for these Euclidean
  // blocks have the same size; npos when the controller has none.
  bool has_controller_states() const { return controller_x_ != npos; }
  std::size_t controller_x() const { return controller_x_; }
  std::size_t controller_a() const { return controller_a_; }
  // The block of this name, or null.
  const FactorBlock* find(const std::string& name) const;

  // Where the paper's blocks are: the load first, then vehicle i at vehicles + stride·i,
  // in the coordinates (q, ω, R, Ω at 0, 3, 6, 15) and in the algebra (the link's slot
  // at 0, the attitude's at 6, the body rate's at 9).
  static constexpr std::size_t load_x = 0, vehicles_x = 6, vehicle_x_stride = 18;
  static constexpr std::size_t load_a = 0, vehicles_a = 6, vehicle_a_stride = 12;

 private:
  explicit StateSpace(std::size_t n) : n_(n) {}
  std::size_t n_;
  std::vector<FactorBlock> blocks_;
  std::size_t nx_ = 0, na_ = 0, nm_ = 0;
  std::size_t payload_x_ = npos, payload_a_ = npos;
  std::size_t controller_x_ = npos, controller_a_ = npos;
};

}  // namespace multilift
