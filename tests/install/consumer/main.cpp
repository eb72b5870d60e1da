// Uses the installed headers and library: the critically damped poles of Kp = 4 are -2, -2.
#include <odilab/analysis/saturated_ode.hpp>

#include <cmath>
#include <cstdio>

int main() {
  const auto p = odilab::analysis::poles({4.0, 4.0});
  const bool ok =
      std::abs(p.lambda_1.real() + 2.0) < 1e-12 && std::abs(p.lambda_2.real() + 2.0) < 1e-12;
  std::printf("lambda = %g, %g\n", p.lambda_1.real(), p.lambda_2.real());
  return ok ? 0 : 1;
}
