// The keys of `vehicles[i].rotors` (docs/scenarios.md is generated from them).
#include <cmath>

#include "multilift/model/rotors.hpp"
#include "multilift/spec/format.hpp"

namespace multilift {

void RotorParameters::describe(Archive& a) {
  a.enumeration({.key = "layout",
                 .doc = "x: rotors at 45°, 135°, 225°, 315° from b1 toward b2; plus: at 0°, 90°, "
                        "180°, 270°; rotor 1 first, spinning so that its reaction torque is "
                        "+c_τ T about b3 (docs/model.md §8)"},
                layout, {{"x", Layout::x}, {"plus", Layout::plus}}, "rotor layout");
  a.number(
      {.key = "arm_length", .doc = "the distance d of each rotor from the centre", .unit = "m"},
      arm_length, Bound::positive);
  a.number({.key = "thrust_min", .doc = "the least thrust of one rotor", .unit = "N"}, thrust_min,
           Bound::non_negative);
  a.number({.key = "thrust_max",
            .doc = "the largest thrust of one rotor; in the simplified model |u_i| <= 4 "
                   "thrust_max",
            .unit = "N",
            .required = true},
           thrust_max, Bound::positive);
  a.check([&] {
    if (!(thrust_max > thrust_min))
      throw SpecError("thrust_max", "must be above thrust_min = " + number_text(thrust_min) +
                                        " N, found " + number_text(thrust_max) +
                                        ": raise thrust_max or lower thrust_min");
  });
  a.number({.key = "torque_coefficient",
            .doc = "c_τ, the yaw torque per newton of rotor thrust; 0: yaw cannot be commanded",
            .unit = "m"},
           torque_coefficient, Bound::non_negative);
  a.number({.key = "time_constant",
            .doc = "τ of the first-order motor lag Ṫ = (T_c - T)/τ, 0 for none; the rotors "
                   "start at the thrusts of the first command",
            .unit = "s"},
           time_constant, Bound::non_negative);
}

}  // namespace multilift
