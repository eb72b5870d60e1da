#include <algorithm>
#include <cstring>

#include "odilab/controller/qp/result.hpp"

namespace odilab::controller::qp {

std::string_view to_string(Status status) {
  switch (status) {
    case Status::Optimal:
      return "Optimal";
    case Status::Infeasible:
      return "Infeasible";
    case Status::MaxIterations:
      return "MaxIterations";
    case Status::NumericalFailure:
      return "NumericalFailure";
    case Status::InvalidInput:
      return "InvalidInput";
  }
  return "Unknown";
}

void Result::set_message(std::string_view text) {
  const std::size_t len = std::min(text.size(), message_.size() - 1);
  std::memcpy(message_.data(), text.data(), len);
  message_[len] = '\0';
}

}  // namespace odilab::controller::qp
