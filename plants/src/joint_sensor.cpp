#include "odilab/plants/joint_sensor.hpp"

#include <string>

#include "odilab/core/error.hpp"

namespace odilab::plants {

namespace {

// One output of SplitMix64 (Steele, Lea and Flood 2014) for the state `x`.
std::uint64_t splitmix64(std::uint64_t x) {
  std::uint64_t z = x + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::vector<Sensor> make_sensors(int joints, const SensorParameters& parameters) {
  if (joints < 1) {
    throw core::InvalidInput("joints", std::to_string(joints), "at least 1 joint");
  }
  require_valid(parameters);
  std::vector<Sensor> sensors;
  sensors.reserve(static_cast<std::size_t>(joints));
  for (int i = 0; i < joints; ++i) {
    SensorParameters p = parameters;
    p.seed = joint_seed(parameters.seed, i);
    sensors.emplace_back(p);
  }
  return sensors;
}

void require_size(const char* parameter, Eigen::Index size, int joints) {
  if (size != joints) {
    throw core::InvalidInput(parameter, "a vector of size " + std::to_string(size),
                             "size " + std::to_string(joints) + " (one entry per joint)");
  }
}

}  // namespace

std::uint64_t joint_seed(std::uint64_t seed, int joint) {
  // The state of SplitMix64 advances by its increment at every output.
  return splitmix64(seed + static_cast<std::uint64_t>(joint) * 0x9e3779b97f4a7c15ULL);
}

JointSensor::JointSensor(int joints, const SensorParameters& parameters)
    : parameters_(parameters), sensors_(make_sensors(joints, parameters)) {
  out_.q.setZero(joints);
  out_.v.setZero(joints);
}

void JointSensor::reset() {
  for (Sensor& s : sensors_) {
    s.reset();
  }
}

const JointMeasurement& JointSensor::measure(const Eigen::Ref<const Eigen::VectorXd>& q,
                                             const Eigen::Ref<const Eigen::VectorXd>& v) {
  require_size("q", q.size(), joints());
  require_size("v", v.size(), joints());
  for (int i = 0; i < joints(); ++i) {
    const Measurement m = sensors_[static_cast<std::size_t>(i)].measure(q(i), v(i));
    out_.q(i) = m.x_m;
    out_.v(i) = m.xd_mps;
  }
  return out_;
}

}  // namespace odilab::plants
