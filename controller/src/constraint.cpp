#include "odilab/controller/constraint.hpp"

namespace odilab::controller {

BoundFunction constant_bound(double value) {
  return [value](double /*t_s*/) { return BoundSignal{value, 0.0, 0.0}; };
}

}  // namespace odilab::controller
