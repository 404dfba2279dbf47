// model_info: a URDF model's kinematics and dynamics at one configuration, as one JSON object.

#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Core>

#include "common/model/dynamics.hpp"
#include "common/model/kinematics.hpp"
#include "common/model/robot_data.hpp"
#include "common/model/robot_model.hpp"

namespace {

using namespace tether;

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

Eigen::VectorXd parseVector(const std::string& option, const std::string& text, int expected_size,
                            const char* size_name) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const char* first = item.data();
    const char* last = item.data() + item.size();
    while (first < last && *first == ' ') ++first;
    while (last > first && last[-1] == ' ') --last;
    double value = 0.0;
    const auto [end, error] = std::from_chars(first, last, value);
    if (first == last || error != std::errc() || end != last || !std::isfinite(value)) {
      throw UsageError(option + ": '" + item + "' is not a finite number");
    }
    values.push_back(value);
  }
  if (!text.empty() && text.back() == ',') throw UsageError(option + ": trailing comma");
  if (static_cast<int>(values.size()) != expected_size) {
    throw UsageError(option + " has " + std::to_string(values.size()) + " values, the model has " +
                     size_name + " = " + std::to_string(expected_size));
  }
  return Eigen::Map<const Eigen::VectorXd>(values.data(), expected_size);
}

/// A minimal JSON writer: numbers in shortest round-trip form, non-finite ones as null.
class Json {
 public:
  std::string str() const { return out_.str(); }
  void number(double x) {
    if (!std::isfinite(x)) {
      out_ << "null";
      return;
    }
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), x);
    out_.write(buffer, result.ptr - buffer);
  }
  void string(const std::string& s) {
    out_ << '"';
    for (const char c : s) {
      if (c == '"' || c == '\\') {
        out_ << '\\' << c;
      } else if (static_cast<unsigned char>(c) < 0x20) {
        char escaped[8];
        std::snprintf(escaped, sizeof(escaped), "\\u%04x", c);
        out_ << escaped;
      } else {
        out_ << c;
      }
    }
    out_ << '"';
  }
  template <typename Derived>
  void vector(const Eigen::MatrixBase<Derived>& v) {
    out_ << '[';
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      if (i > 0) out_ << ',';
      number(v(i));
    }
    out_ << ']';
  }
  template <typename Derived>
  void matrix(const Eigen::MatrixBase<Derived>& m) {
    out_ << '[';
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      if (r > 0) out_ << ',';
      vector(m.row(r));
    }
    out_ << ']';
  }
  void key(const std::string& k) {
    separator();
    string(k);
    out_ << ':';
  }
  void open() {
    out_ << '{';
    first_.push_back(true);
  }
  void close() {
    out_ << '}';
    first_.pop_back();
  }
  std::ostringstream& raw() { return out_; }

 private:
  void separator() {
    if (!first_.back()) out_ << ',';
    if (first_.size() == 1) out_ << "\n  ";
    first_.back() = false;
  }
  std::ostringstream out_;
  std::vector<bool> first_;
};

std::string modelInfo(const RobotModel& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  RobotData data(model);
  const Eigen::MatrixXd M = crba(model, data, q);
  const Eigen::VectorXd h = nonLinearEffects(model, data, q, v);
  ccrba(model, data, q, v);
  computeFrameJacobians(model, data, q);

  Json json;
  json.open();
  json.key("robot");
  json.string(model.name);
  json.key("base");
  json.string(model.base_type == BaseType::kFloating ? "floating" : "fixed");
  json.key("joint_names");
  json.raw() << '[';
  for (std::size_t i = 0; i < model.joint_names.size(); ++i) {
    if (i > 0) json.raw() << ',';
    json.string(model.joint_names[i]);
  }
  json.raw() << ']';
  json.key("nq");
  json.raw() << model.nq;
  json.key("nv");
  json.raw() << model.nv;
  json.key("q");
  json.vector(q);
  json.key("v");
  json.vector(v);
  json.key("total_mass");
  json.number(data.total_mass);
  json.key("com");
  json.vector(data.com);
  json.key("mass_matrix");
  json.matrix(M);
  json.key("bias_forces");
  json.vector(h);
  json.key("centroidal_momentum");
  json.vector(data.centroidal_momentum);
  json.key("centroidal_momentum_matrix");
  json.matrix(data.centroidal_momentum_matrix);
  json.key("frames");
  json.open();
  for (int k = 0; k < model.numFrames(); ++k) {
    json.key(model.frames[k].name);
    json.open();
    json.key("position");
    json.vector(data.frame_placement[k].translation);
    json.key("rotation");
    json.matrix(data.frame_placement[k].rotation);
    json.key("jacobian");
    json.matrix(data.frame_jacobian[k]);
    json.close();
  }
  json.close();
  json.raw() << '\n';
  json.close();
  return json.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Prints a URDF model's kinematics and dynamics at one configuration as JSON.",
               "model_info"};
  std::string urdf_path, base, q_text, v_text;
  app.add_option("--urdf", urdf_path, "robot description (URDF)")->required();
  app.add_option("--base", base, "fixed or floating")
      ->required()
      ->check(CLI::IsMember({"fixed", "floating"}));
  app.add_option("--q", q_text,
                 "configuration a,b,...: floating base (x, y, z, yaw, pitch, roll) then the "
                 "joints (default: the nominal configuration)");
  app.add_option("--v", v_text, "velocity dq/dt a,b,... (default: zero)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "model_info: " << e.what() << '\n';
    return 2;
  }
  try {
    const RobotModel model = RobotModel::fromUrdf(
        urdf_path, base == "floating" ? BaseType::kFloating : BaseType::kFixed);
    const Eigen::VectorXd q =
        q_text.empty() ? model.nominal_configuration : parseVector("--q", q_text, model.nq, "nq");
    const Eigen::VectorXd v = v_text.empty() ? Eigen::VectorXd::Zero(model.nv)
                                             : parseVector("--v", v_text, model.nv, "nv");
    std::cout << modelInfo(model, q, v);
  } catch (const UrdfError& e) {
    std::cerr << "model_info: " << e.what() << '\n';
    return 2;
  } catch (const UsageError& e) {
    std::cerr << "model_info: " << e.what() << '\n';
    return 2;
  }
  return 0;
}
