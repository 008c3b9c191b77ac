#pragma once
// The step of a model whose links switch mode (cables, elastic cables; docs/model.md
// §13–14): one generic hybrid step over what the links declare (model/link.hpp). It
// integrates, asks every link's guard, locates the first crossing inside the step with
// the root finder (crossing_root.hpp), switches the links that cross there (with the
// impulse of those snapping taut and the tension problem of those held,
// model/link_problems.hpp), and goes on to the end of the step. A ground contact or any
// other event is one more guard here.
#include <vector>

#include "multilift/integrate/integrator.hpp"
#include "multilift/model/model.hpp"
#include "multilift/sim/closed_loop.hpp"

namespace multilift {

// A cable going slack or snapping taut (docs/model.md §13).
struct CableEvent {
  double t = 0.0;
  std::size_t link = 0;  // the vehicle, from 0
  bool taut = false;     // false: went slack; true: snapped taut
  double impulse = 0.0;  // Λ_i [N s] when taut
};

class HybridStep {
 public:
  HybridStep(const Model& model, Integrator& integrator, ClosedLoop& loop);

  // At t with the state x a run starts from: the events of links given free, and the
  // cables whose taut tension would be negative let go.
  void start(double t, State& x);
  // Advances x from t to t + h, switching the links at every crossing inside the step.
  // Throws std::runtime_error when links chatter (a Zeno sequence, or more than 1024
  // events in one step).
  void step(double t, double h, State& x);

  // The events of unilateral links (cables) so far, in time order; every switch of a mode,
  // of any kind, is counted in switches().
  std::vector<CableEvent>& events() { return events_; }
  const std::vector<CableEvent>& events() const { return events_; }
  std::size_t switches() const { return switches_; }
  void set_switches(std::size_t s) { switches_ = s; }

  // A ground plane z = z (e3 down) as one more guard of the load and every vehicle; with
  // `stop`, a step that reaches it ends there. Before the first step.
  // A rigid-body load touches it with the lowest of `load_points` (body frame,
  // payload_points()); with none, with its centre y.
  void set_ground(double z, bool stop, std::vector<Vec3> load_points = {});
  // The first contact with the ground: when, and who (0: the load; i: vehicle i, from 1).
  struct GroundContact {
    bool reached = false;
    double t = 0.0;
    std::size_t body = 0;
  };
  const GroundContact& ground_contact() const { return contact_; }
  void set_ground_contact(const GroundContact& c) { contact_ = c; }
  // The last step ended at the ground contact (stop), at ground_contact().t.
  bool stopped() const { return stopped_; }

 private:
  // Every link's crossing margin at (t, x) into margin_ (> 0: it switches; -inf for a
  // link that cannot), its flag into crossing_, then the ground's margin of the load and
  // of each vehicle (z - z_ground, while the ground is a guard); returns the largest.
  double guards(double t, const State& x);
  // The step length, within 1e-13 s, at which some link first crosses, in a step from
  // start_ at t0 of length rem at whose end some has (its margins in margin_); leaves
  // the state there in trial_ and the links that cross in crossing_ (at least one).
  double first_crossing(double t0, double rem);
  // Switches the links flagged in crossing_ in x at t.
  void switch_links(double t, State& x);
  // The held unilateral links (and those let go at this instant) take the tensions of
  // the acceleration-level problem; those without tension are let go, those free at
  // their length with tension taken up.
  void settle(double t, State& x, const std::vector<char>& let_go_now);

  const Model& model_;
  Integrator& integrator_;
  ClosedLoop& loop_;
  std::vector<CableEvent> events_;
  std::size_t switches_ = 0;
  Accelerations a_;                    // scratch of the tension problem
  std::vector<char> crossing_;         // per vehicle: the link crosses
  std::vector<double> margin_, g_[3];  // crossing margins; the root finder's
  bool ground_ = false, ground_stop_ = true;  // the ground is a guard; it ends the run
  double ground_z_ = 0.0;
  std::vector<Vec3> load_points_;
  GroundContact contact_;
  bool stopped_ = false;
  State start_, trial_;
};

}  // namespace multilift
